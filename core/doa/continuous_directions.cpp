// Continuous sound. The hops (core/doa/hop_peaks.h) rely on an onset: after
// a clap the direct sound leads its reflections by 1-20 ms, and a few hops
// from the first loud one hear them one by one. In running sound (speech,
// music, machines) every hop holds the direct sound and all its reflections
// at once, and a syllable's onset rises over tens of milliseconds; searched
// from its strongest onset, the classroom's speech benchmark had 26% of its
// directions spurious and its direct path found in 45% of its frames.
//
// What running sound offers instead is length. A reflection is a copy of the
// sound D seconds later; in a whitened cross-spectrum summed over the whole
// frame its cross term with the direct sound sits at the pair's lag plus D,
// outside the array's lags (|lag| <= 1.5 ms across the 0.3 m cube's
// diagonal) for every D longer than that, and the sum over many STFT frames averages what is
// not coherent. So the frame's whole period is searched as one window, with
// the whitened weighting (linear in the sources: a reflection keeps its
// share of the power, core/doa/doa.cpp), peaks removed as in the window
// mode; arrivals closer than that still interfere, and peaks
// heard by one plane of pairs only are dropped as the hops drop them
// (kPlanarShare; core/doa/phantom_rejection.h). The delays come from the same
// fact: each direction's whitened beam is a copy of the first one's, and
// their cross-correlation over the frame peaks at the difference of their
// arrivals (ArrivalTimes::CopyDelays), searched within kMaxCopyDelay.
//
// Within the window, what rises counts and what holds or dies away does not
// (SrpEmphasis::kOnsets, core/doa/srp_search.h): each STFT frame's bin enters
// the sums weighted by max(0, 1 - P_before / P), P its microphones' mean power
// and P_before the same half a frame (16 ms) earlier. A syllable's start is
// heard direct before its reflections and the room's tail build up; a held
// vowel and the reverberation of the syllables before are steady or falling,
// and in running speech they are most of the window's power. Found with a
// script over the speech benchmark's recordings (3 seeds; the whitened SRP over
// each frame's period, its 4 strongest peaks 10 degrees apart, no peak
// removal), the direct path was among them in 83 / 79 / 70% of the 120 frames
// unweighted (90 / 87 / 77 of the 100-103 frames `rassl doa` hears) and
// 90 / 88 / 88% weighted so (97 / 96 / 97); with a slower P_before, a running mean
// keeping 0.85 of itself a frame, 72-80%, no better than none; keeping 0.3-0.5,
// or the largest of the 2 or 5 frames before, 86-92%, as the frame before. Then
// `rassl evaluate SCENE --seeds 3 --orders 4 --front-end audio`, unweighted ->
// weighted: speech 0.356 -> 0.243 m (median 0.258 -> 0.186 m), the direct path
// found in 74 -> 78% of frames (1.22 -> 0.97 degrees), the first direction the
// direct path in 55 -> 67%, 22 -> 20% of the directions spurious, delays within
// 0.2 ms 52 -> 61%; the eight clap scenes of the README's issue-10 tables the
// same to the last digit (they have next to no such frames). 8 seeds: speech
// 0.428 -> 0.272 m, held out (seeds 151-158) 0.425 -> 0.265 m; the same talker
// behind the classroom's obstacle 2.65 -> 2.69 m (both wrong), around the
// L-room's corner 0.85 -> 0.71 m, behind the partition 1.24 -> 1.17 m; white
// noise 5 s on, 5 s off (the intermittent benchmark's source playing a WAV, 3
// seeds) 0.547 -> 0.128 m; the talker walking the moving benchmark's legs, its
// directions better (the first the direct path in 77 -> 83% of frames) but its
// positions 0.975 -> 1.158 m, two seeds' first fix after its silence wrong for
// most of the leg (the README, "Onsets in running sound"). The audio suites
// (`rassl evaluate --suite DIR --front-end audio --orders 4`), through their
// intermittent worlds: standard 0.796 -> 0.667 m mean (p90 2.57 -> 1.34 m;
// occluded intermittent 0.83 -> 0.34 m), seed 4242's 0.585 -> 0.480 m
// (p90 1.80 -> 1.01 m; 0.76 -> 0.29 m), the static and moving worlds the same to the last
// digit. The continuous mode's speed (bench/doa_benchmark.cpp,
// BM_ContinuousSound, pinned to one core, median of 3, the builds interleaved
// twice): 109 -> 101x and 159 -> 146x real time, one more STFT frame a window
// and the weights.
//
// Which frames: core/doa/doa.cpp decides (a frame whose sound was already on
// before its first loud hop, and its neighbours). Measured on the classroom's
// speech benchmark (scenes/classroom/speech.toml) and, held out, the same
// talker put into three scenes without a line of sight (the classroom's
// hidden benchmark, l_room/around_corner, hidden/behind_partition, each with
// the speech file as its source's sound and the classroom's [audio] table):
// `rassl evaluate SCENE --seeds 8 --orders 4 --front-end audio`, mean
// position error (m), the hops from the strongest onset (before) / this
// mode without delays / with them (the last column on the final build, the
// middle one on the experiment's, whose delays' FFT was not yet padded):
//   speech (classroom)    0.997 / 0.569 / 0.324
//   hidden (classroom)    3.559 / 3.178 / 3.398
//   around the corner     3.373 / 1.072 / 0.994
//   behind the partition  3.613 / 1.984 / 1.529
// Only speech has its direct path in view; behind the obstacles most of the
// directions are still spurious (39-55%: the reflections of one running
// sound interfere wherever they arrive within 1.5 ms), and the hidden
// classroom's fix flips between seeds. The choices, each against the
// experiment's row with delays (0.352 / 2.928 / 1.089 / 1.643), same
// scenes and seeds: STFT frames of 1024 samples instead of options.fft_size
// (512): 0.358 / 3.351 / 0.983 / 2.248; direction_std_deg 1 or 4 degrees
// instead of kDirectionStdDeg: 0.332 / 2.876 / 1.342 / 1.827 and 0.654 /
// 3.236 / 1.024 / 1.516; no extra peaks: 0.345 / 3.160 / 1.073 / 2.242; no
// planar rule: 0.358 / 3.733 / 1.128 / 3.536; PHAT instead of whitened
// (an earlier stage: 3 seeds, no delays, no planar rule, only the frames
// whose own sound was on): 0.569 / 4.000 / 1.426 / 4.109 against 0.609 /
// 3.684 / 1.542 / 4.150. A delay kept only where the beams' normalised
// cross-correlation peak reached 0.5: 0.359 / 3.287 / 1.057 / 2.309 (0.65,
// 3 seeds: 0.351 / 3.074 / 1.096 / 2.542), so every delay is kept.
#include "core/doa/continuous_directions.h"

#include <algorithm>
#include <cmath>

namespace rassl {
namespace {

constexpr int kExtraPeaks = 2;  // searched beyond max_directions, for what the planar rule drops
constexpr double kPeakRatio = 0.1;  // a later peak's least share of the first's SRP
// How far apart two directions' arrivals may be: the classroom's reflections
// up to order 2 arrive within 25 ms of the direct sound. 15 and 50 ms gave
// 0.301 / 3.536 / 1.225 / 1.635 and 0.304 / 3.298 / 1.130 / 1.666 m (3 seeds;
// 30 ms: 0.328 / 3.251 / 1.187 / 1.608).
constexpr double kMaxCopyDelay = 0.03;  // s
constexpr double kDirectionStdDeg = 2.0;
// The order the directions are reported in, most trusted first: the peak's
// SRP over (1 + the pairs' spread, PairSpread)^2 (SpreadTrust), as the
// hops order theirs (core/doa/hop_peaks.cpp) but without their fading in
// time (here all arrivals share one window). In the search's order (before)
// the first direction of the speech benchmark's active frames was spurious
// in 9.2% and the direct path in 61% (`rassl doa` on 3 seeds, a script over
// its output against truth.jsonl); with the power 1 / 2: 5.3% / 4.3%, 65% /
// 65%. `rassl evaluate` (order 4, audio, 3 seeds; and its seeds moved by 50,
// held out), the frames whose first direction is spurious: 11 -> 5% (11 ->
// 3%); the position 0.354 -> 0.362 m, median 0.259 -> 0.257 m (0.526 ->
// 0.570 m, median 0.331 -> 0.346 m): seeds move both ways, as with another
// seed, since the localizer's particle draws follow the signals' order
// (the audio suites, through their intermittent worlds: 0.803 -> 0.823 m
// standard, 0.542 -> 0.531 m seed 4242). Since then the localizer takes a
// frame's signals in an order of its own (core/localize/localizer.cpp), so
// this order moves no position either.
// The least window analysed, beyond the frame's period where that is
// shorter (above 15 frames per second), as the window mode's default: a
// frame of 1 ms (--frame-rate 1000) has no length to average over. The
// speech benchmark's 30 s at 1000 frames per second, each searched on its
// own 16 samples: 25402 of the 30000 frames came out silent (the hops
// alone: 18258); with 64 ms 16821, in 23 s of CPU (the hops alone: 9 s).
constexpr double kMinWindow = 0.064;  // s

// The samples analysed from a frame's start.
double Window(const DoaOptions& options) {
  return std::clamp(1.0 / options.frame_rate, kMinWindow, kMaxDoaWindow);
}

DoaOptions ContinuousOptions(const DoaOptions& options) {
  DoaOptions o = options;
  o.window = Window(o);
  o.weighting = DoaWeighting::kWhitened;
  o.min_peak_ratio = kPeakRatio;
  return o;
}

}  // namespace

ContinuousDirectionFinder::ContinuousDirectionFinder(const MicrophoneArray& array,
                                                     const DoaOptions& options)
    : max_directions_(options.max_directions),
      window_samples_(std::max<int64_t>(1, std::llround(Window(options) * array.sample_rate))),
      search_(array, ContinuousOptions(options), SrpTaper::kHann, SrpEmphasis::kOnsets),
      planar_(search_.PairBaselines()),
      arrivals_(array, options) {}

std::vector<Signal> ContinuousDirectionFinder::Find(const AudioBuffer& recording,
                                                    int64_t start) const {
  // The frame's peaks, those heard by one plane of pairs dropped.
  SrpBlock block = search_.Analyse(recording, start);
  SrpBlock unremoved;
  unremoved.correlations = block.correlations;
  std::vector<std::pair<double, Signal>> found;  // (trust, signal)
  for (const SrpPeak& peak : search_.Peaks(&block, max_directions_ + kExtraPeaks)) {
    if (static_cast<int>(found.size()) == max_directions_) break;
    Signal signal = search_.Describe(block, peak.direction);
    if (!std::isfinite(signal.energy) || !(signal.energy > 0.0)) continue;
    const std::vector<double> pair_values = search_.PairValues(unremoved, peak.direction);
    if (planar_.Ratio(pair_values) < kPlanarShare) continue;
    signal.direction_std_deg = kDirectionStdDeg;
    found.push_back({SpreadTrust(peak.srp, pair_values), signal});
  }
  // Most trusted first, and the first is the delays' reference: its beam is
  // the one the others are found to be copies of (in the search's order the
  // speech benchmark's delays within 0.2 ms were 51% and 48% held out, with
  // the most trusted 52% and 50%).
  std::stable_sort(found.begin(), found.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<Signal> signals;
  for (const auto& [trust, signal] : found) signals.push_back(signal);

  // Their delays, from the beams' copies of one another.
  std::vector<Eigen::Vector3d> directions;
  for (const Signal& s : signals) directions.push_back(s.direction_array);
  const std::vector<double> delays =
      arrivals_.CopyDelays(recording, start, window_samples_, directions, kMaxCopyDelay);
  for (size_t i = 0; i < signals.size(); ++i) signals[i].delay = delays[i];
  return signals;
}

}  // namespace rassl
