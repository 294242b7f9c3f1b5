// Direction finding by SRP-PHAT (steered response power with the phase
// transform; DiBiase, Silverman and Brandstein, "Robust localization in
// reverberant rooms", in Brandstein and Ward, "Microphone Arrays", 2001, ch. 8),
// searched coarse to fine over a sphere grid with iterative peak removal as in
// ManyEars and its successor ODAS (Valin, Michaud and Rouat, "Robust
// localization and tracking of simultaneous moving sound sources using
// beamforming and particle filtering", RAS 2007; Grondin and Michaud, "Lightweight
// and optimized sound source localization and tracking methods for open and
// closed microphone array configurations", RAS 2019). The paper (An et al.,
// ICRA 2018, Sec. IV-A) takes its directions, energies and representative
// frequencies from such a TDOA front end without describing it; the choices
// below are ours, each with its reason.
//
// Frames. Frame k starts at sample round(k fs / frame_rate) and analyses
// W = round(window fs) samples (zeros past the recording's end). Inside them,
// STFT frames of N = fft_size samples, periodic Hann window, hop N/2 (the Hann
// window's constant-overlap hop), as many as fit (at least one; with W < N
// the one frame holds the W samples and zeros).
//
// Cross-spectra. R_ij(k) = sum over STFT frames of conj(X_i(k)) X_j(k), for
// the bins k with min_frequency <= f_k <= max_frequency (0: Nyquist), DC and
// the Nyquist bin excluded (their phase carries no delay). With this order,
// a far-field source in direction d (unit, array centre toward the source)
// gives R_ij ~ exp(-i w tau_ij), tau_ij = (p_i - p_j).d / c, so the pair's
// correlation peaks at lag tau_ij. PHAT (the default weighting): P_ij =
// R_ij / max(|R_ij|, floor), floor = 1e-8 of the pair's largest |R_ij|
// (keeps empty bins from dividing by zero without weighting any real bin
// differently).
//
// Why a second weighting. PHAT divides a pair by |X_i||X_j|; with a source
// and a coherent copy (a reflection, gain g, delay D) X_m = S (e_m + g e'_m),
// and the division leaves the copy's own term exp(-i w tau'_ij) only at
// second order: a 0.5-amplitude reflection scores ~0.05 of the direct SRP
// (measured, tests/core/doa/doa_property_test.cpp), under any useful peak ratio.
// That is PHAT's known robustness to reverberation, and the opposite of what
// a reflection-aware localizer needs. DoaWeighting::kWhitened divides every
// pair by one spectrum, the microphones' mean auto-spectrum (1e-8 floor as
// above): it still whitens the source spectrum (one source: the same result
// as PHAT), but it is linear in the sources, so the copy keeps its power
// ratio g^2 (0.25 at g = 0.5, less what the direct peak's removal takes).
//
// Correlations in the time domain. Each P_ij is zero-padded to an inverse FFT
// of 4 N (interpolation factor 4: lag steps of 1/(4 fs), 15.6 us at 16 kHz)
// and only the lags within the array's largest delay (+3 lag steps) are
// kept. Factor 8 gave a noise-free error of 0.007 instead of 0.03 degrees at
// 1.45 times the run time; both are far inside the accuracy needed. We chose
// this over summing in the frequency domain because one inverse FFT per
// pair and frame (28 of 2048 points for the cube) makes every later SRP
// evaluation 28 table look-ups instead of 28 x (bins) complex products, and
// because ODAS-style peak removal (below) is a simple zeroing there. Between
// samples the correlation is read by Catmull-Rom cubic interpolation: the
// correlation holds no frequency above a quarter of its sampling rate, so
// the cubic error is far below what linear interpolation gives near a
// peak, and the refined direction is not biased toward grid lags. The scale is such that
// one coherent source gives 1 per pair, so SRP <= the number of pairs.
//
// Search. SRP(d) = sum over pairs of r_ij(tau_ij(d)). Coarse: the level-3
// icosphere (642 points, neighbours <= 9.5 degrees apart). Each coarse point
// stands for the spherical cap of radius 0.6 x the largest neighbour angle
// (which covers its grid cell: the circumradius of a grid triangle is
// edge / sqrt 3) and scores the sum over pairs of the correlation's maximum
// over the lags that cap's directions give (an upper bound of SRP over the
// cap, as in ODAS's hierarchical search), so a narrow peak between grid
// points is not missed; the maxima come from a per-pair sparse max table
// (two look-ups per cap and pair). Up to three coarse local maxima, highest
// bound first, are then refined while their bound can still beat the best
// refined peak (and reach the peak ratio below: branch and bound, so most
// searches refine one candidate) on the exact (interpolated) SRP: first a
// climb at the cap's scale (eight steps of the cap radius in the tangent
// plane, moving while one improves), then a trust-region Newton ascent from
// there (the SRP's gradient and Hessian from the cubic's derivatives, the
// trust radius the cap's, halved when a step does not improve) until its
// step is below 1e-4 rad (0.006 degrees). Before (2026-12-24), a pattern
// search halved its step from the cap radius to 0.01 rad and ended at the
// vertex of the quadratic fitted to its ring's nine values: 9.0 rounds of
// eight evaluations a search on the hidden benchmark's 30 s recording,
// where the climb now takes 2.1 rounds and Newton 5.5 evaluations (with
// derivatives); `rassl doa` there 0.89 -> 0.76 s, with the same positions
// and direction errors within noise on the nine audio scenes (3 seeds).
// Newton from the cap's centre without the climb (its trust radius twice
// the cap's) was no faster over the whole run and takes the nearest
// maximum, a side lobe at times: hidden 0.32 -> 2.76 m, the L-room's
// spurious directions 17 -> 23%.
// The refined direction is accurate to the correlation's noise, far below
// one degree without noise (0.024 degrees measured; 0.022 with the pattern
// search's quadratic finish, whose fit smoothed the cubic's own bias).
//
// Peaks. Up to max_directions per frame. After a peak is accepted it is
// taken out of every pair's correlation and the search repeats. The default,
// DoaPeakRemoval::kSubtract: subtract a unit source's correlation (the kernel
// (1/bins) sum over the used bins of cos(w_b u), tabulated at 1/16 lag) at
// the peak's lag, scaled by the pair's correlation there, so the peak goes
// with all its side lobes. DoaPeakRemoval::kZero, as ODAS does: zero each
// pair within +-1 / (f_lo + f_hi) of the peak's lag (twice the first zero of
// a flat band's main lobe). A clap rings at its band's centre, with side
// lobes beyond that width which zeroing leaves and the next search takes for
// directions: on the classroom benchmarks (3 seeds each) the share of
// reported directions within 10 degrees of a true path rose from 44% to 75%
// with kSubtract, and the audio chain's order-4 position error fell from
// 0.29-3.0 m to 0.22-0.33 m (stationary) and from 0.35-2.9 m to 0.25-0.40 m
// (intermittent); tests/core/doa/doa_property_test.cpp measures it on a
// synthetic clap with three reflections (22 phantoms of 96 directions
// against 31). The kernel assumes a flat spectrum over the used band, so a
// narrower sound keeps part of its side lobes. A new peak
// is refused if closer than min_separation_deg to an accepted one (the next of
// the three refined candidates is tried); the search stops when no candidate
// is left, when the peak's SRP is below min_peak_ratio x the first peak's, or
// at max_directions.
//
// Energy and frequency. energy = the delay-and-sum beamformer's output power
// toward d, Y(k) = (1/M) sum_m X_m(k) exp(i w_k tau_m), tau_m = -p_m.d / c,
// summed over the used bins and scaled (2 / (N sum w^2) per STFT frame,
// averaged over frames) so that it is the mean square, in sample units^2, of
// the beamformed signal within the band: linear, > 0, relative to the
// recording's scale. It is computed from the unweighted cross-spectra, so no
// second pass over the audio is needed. frequency = the nominal centre
// (1000 x 2^(n/3) Hz) of the third-octave band, clipped to the used band,
// where the beamformed band power (its sum over the band's bins, the usual
// band level) is largest. The directions of a frame are reported strongest
// (by energy) first in the whole-window mode; the time-resolved mode ranks
// its own by a score (below).
//
// Activity. The noise floor is the 10th percentile of the mean power (over
// channels) of the recording's consecutive N-sample blocks: the quietest tenth
// of a recording is its noise even when claps fill most frames' windows, as
// long as they leave a tenth of the blocks silent. A frame whose window power
// (its loudest N-sample block, hop N/2: the mean over channels of the mean
// square of the block's samples inside the recording) is below floor x
// 10^(activity_db / 10), or zero, is silent and
// has no signals; so is a frame where no peak with positive SRP is found.
// The loudest block, not the window's mean: a 10 ms clap is diluted six
// times in a 64 ms window's mean, and at 20 dB SNR one rendered clap in 40
// then fell under the 10 dB threshold (tests/tools/audio_doa_integration_test).
// The rule's limit: a sound that never pauses for a tenth of the recording
// raises the floor to its own level, and its frames are called silent
// (speech: 17-20 of the benchmark's 120 frames, near the talker's mean
// level). The 2nd percentile instead hears them, but their directions are
// weak: `rassl evaluate`, audio, the speech benchmark, direct path found /
// mean position, 74 -> 81% / 0.369 -> 0.470 m (2026-12-23); with the
// continuous mode's onset weighting (core/doa/continuous_directions.cpp;
// 2026-12-24) 78 -> 86% / 0.243 -> 0.268 m, 8 seeds 0.272 -> 0.285 m, held
// out (seeds 151-158) 0.265 -> 0.319 m, the talker behind the partition
// 1.17 -> 2.01 m, four obstacles' claps 0.091 -> 0.097 m; so the tenth.
// A room whose reverberation never falls away raises the floor too: in 37
// of the standard suite's 216 worlds (static and moving sources clapping 4
// times a second, T60 up to 1.9 s) every frame came out silent, the
// quietest tenth being the reverberation, 4-8 dB under the claps. With
// activity_rise_db > 0 a frame under the threshold is also heard if its sound
// rises by that much: its loudest block over the quietest at or before it,
// from one block before the frame's start (a clap early in the frame rises
// from the background before it); its hops are then searched down to the floor
// itself. Measured 2026-12-23 (`rassl evaluate --front-end audio --orders 4
// [--doa-activity-rise-db 2.5]`, off -> 2.5 dB): the standard suite's
// estimates 7056 -> 8618 of 8640 frames, median 0.145 -> 0.139 m, p90 3.36 ->
// 2.81 m; the seed-4242 suite's 7275 -> 8617, 0.126 -> 0.124 m, 1.50 -> 1.20 m
// (around the corner's static and moving p90 1.1-1.4 -> 5-6 m); the nine audio
// scenes of the README's issue-10 tables unchanged but speech, 0.369 -> 0.433
// m (8 seeds: 0.397 -> 0.474 m; its quiet frames, near the talker's mean
// level, are then heard, and their directions are weak). Off by default: it
// was measured on simulated recordings only, whose background is white and
// stationary (it rises by at most 0.5 dB in these blocks); a background that
// is not would be heard as sound. `rassl doa` names the option when most
// frames are silent. Counted only within the frame, the rise of a clap that
// starts in its first block was lost (1.6-2.5x in
// tests/core/doa/doa_test.cpp's claps over a bed, 4.7-7.4x from the block
// before).
//
// Time-resolved mode (DoaMode::kHops, the default; issue 10). One window's
// sum of cross-spectra lets a clap's direct sound and its reflections, 1-20
// ms apart, interfere in one steered response: two coherent waves put a
// peak between them, and a strong reflection 1 ms after the direct takes
// its place (on the classroom benchmarks 25-36% of the window's directions
// were more than 10 degrees from every path of order <= 4). So each frame's
// whole period (k / frame_rate to (k + 1) / frame_rate, not `window`) is cut
// into hops of H = hop s, each searched on its own 2H samples
// (core/doa/hop_peaks.h: the hop's peaks, phantoms dropped by
// core/doa/phantom_rejection.h), and the frame's hop peaks are clustered into
// directions (core/doa/direction_clusters.h: greedy from the best-scored, 5
// degrees). A direction's energy is the sum over its hops of the steered
// cross-power toward it (the pairs' steered cross-spectra without the
// microphones' own powers, so a hop full of other sound does not lend it
// the beam's 1/M leakage); directions whose energy is more than
// kMinClusterShareDb below the strongest energy are dropped, and at most
// max_directions kept, ranked by their score, the sum over their hops of the
// hop's power times the peak's trimmed pair coherence
// (core/doa/hop_peaks.cpp: the cross-power is inflated between coherent
// arrivals, and ranking by it put phantoms first in 12-22% of the
// benchmarks' frames). The kept ones are reported most trusted first (their
// trust: the score over the pairs' spread, fading with the time since the
// frame's first peak; core/doa/hop_peaks.cpp), which put a phantom first in
// 0-3% of the benchmarks' frames where the score had 0-15%. The cut stays on
// the energy: on the score (whose coherence^3 variant was tried) it dropped
// a reflection 6 dB below its direct sound in every geometry of
// tests/core/doa/hop_directions_test.cpp. The cap can drop the frame's first
// arrival (on the hidden benchmark the ceiling's reflection, alone and 8 ms
// before louder mirror pairs, ranks sixth); keeping the earliest direction
// in the last place made the delays right (within 0.2 ms 51 -> 66%) but lost
// the ray it displaced, and the benchmark's position went from 0.32 to 3.76
// m (README, issue 10). Each direction's arrival time comes from the samples
// (core/doa/arrival_times.h), its delay is that time after the earliest
// reported, and its direction_std_deg the energy-weighted RMS angle of its
// hop peaks about it, floored at kMinDirectionStdDeg. The hop: 4, 8 and 16
// ms were measured on the classroom's stationary, moving and hidden
// benchmarks (3 seeds, random onsets): 4 ms gave the fewest
// strongest-direction phantoms (9% / 1% / 23% of frames against 24% / 2% /
// 33% at 8 ms and 32% / 4% / 56% at 16 ms) and the lowest position errors; shorter than 4 ms the
// 64-point block holds too few cycles of the band's lower half. The
// whole-window mode stays (--mode window) and is measured beside it in
// README.md.
//
// Continuous sound in kHops. The hops need an onset (a clap after quiet);
// speech, music and machines sound on, and every hop of theirs holds the
// direct sound and its reflections at once. A frame whose sound was already
// on before its first loud hop, and a frame among many such (at least
// kContinuousShare of the active frames within kContinuityReach: a
// syllable after a pause is still speech), goes to the continuous mode
// (core/doa/continuous_directions.h: one whitened steered response over the
// frame's period, delays from the beams' cross-correlation). A clap
// recording has next to no such frames (0 of 120 on the classroom's
// stationary and hidden benchmarks, 6 of 120 and never a third of those
// within a second on the four-obstacle one, whose claps' tails sometimes
// reach into the next clap), speech about half (55 and 50 of the 100 and 93
// active frames of the classroom's speech benchmark and of the hidden
// benchmark with the same talker, seed 101); with their neighbours, 93 and
// 85 of them go to the continuous mode (`rassl doa` prints the count).
//
// Run is single-threaded and deterministic: FFTW plans are made with
// FFTW_ESTIMATE (core/fft.h) and every loop has a fixed order.
//
// Files: this one holds the options, the frame loop and the two modes'
// assembly; one block's steered response (cross-spectra, correlations, the
// bounded grid search, refinement, peak subtraction, energy) is
// core/doa/srp_search.cpp, the activity rule's measurements
// core/doa/activity.cpp, the hops' stages hop_peaks, phantom_rejection,
// direction_clusters and arrival_times.
#include "core/doa/doa.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/check.h"
#include "core/doa/activity.h"
#include "core/doa/arrival_times.h"
#include "core/doa/continuous_directions.h"
#include "core/doa/direction_clusters.h"
#include "core/doa/hop_peaks.h"
#include "core/doa/srp_search.h"

namespace rassl {
namespace {

constexpr double kClusterAngleDeg = 5.0;  // hop peaks within this of a seed are one direction
constexpr double kMinClusterShareDb =
    15.0;  // a direction this far below the strongest energy is dropped
constexpr double kMinDirectionStdDeg = 1.0;  // the reported spread's floor
// A frame goes to the continuous mode when at least kContinuousShare of the
// active frames within kContinuityReach of it (itself included) had sound on
// before their first loud hop (HopPeakFinder::StartsInSound).
constexpr double kContinuityReach = 1.0;  // s, each side
constexpr double kContinuousShare = 1.0 / 3.0;

}  // namespace

bool DoaOptions::IsValid() const {
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  auto in_open = [](double v, double lo, double hi) {
    return std::isfinite(v) && v > lo && v <= hi;
  };
  const bool power_of_two =
      fft_size >= kMinDoaFftSize && fft_size <= kMaxDoaFftSize && (fft_size & (fft_size - 1)) == 0;
  return in_open(frame_rate, 0.0, kMaxDoaFrameRate) && in_open(window, 0.0, kMaxDoaWindow) &&
         power_of_two && max_directions >= 1 && max_directions <= kMaxDoaDirections &&
         in(min_frequency, 0.0, kMaxDoaFrequency) && in(max_frequency, 0.0, kMaxDoaFrequency) &&
         (max_frequency == 0.0 || max_frequency > min_frequency) &&
         in(activity_db, -kMaxDoaActivityDb, kMaxDoaActivityDb) &&
         in(activity_rise_db, 0.0, kMaxDoaActivityDb) && in(min_peak_ratio, 0.0, 1.0) &&
         in(min_separation_deg, 0.0, 180.0) && min_separation_deg < 180.0 &&
         in(speed_of_sound, kMinDoaSpeedOfSound, kMaxDoaSpeedOfSound) &&
         in(hop, kMinDoaHop, kMaxDoaHop) && (mode == DoaMode::kWindow || mode == DoaMode::kHops) &&
         (weighting == DoaWeighting::kPhat || weighting == DoaWeighting::kWhitened) &&
         (peak_removal == DoaPeakRemoval::kSubtract || peak_removal == DoaPeakRemoval::kZero);
}

struct DirectionFinder::Impl {
  DoaOptions options;
  int channels = 0;
  double fs = 0.0;
  int window_samples = 0;
  SrpSearch window;  // the whole window's steered response
  HopPeakFinder hops;
  ArrivalTimes arrivals;
  ContinuousDirectionFinder continuous;

  Impl(const MicrophoneArray& array, const DoaOptions& o)
      : options(o),
        channels(array.size()),
        fs(array.sample_rate),
        window_samples(std::max(1, static_cast<int>(std::lround(o.window * array.sample_rate)))),
        window(array, o),
        hops(array, o),
        arrivals(array, o),
        continuous(array, o) {}

  // One frame's span and what the pass before the directions measures of it.
  struct FramePlan {
    int64_t start = 0;
    int64_t span = 1;    // kHops: the frame's whole period; kWindow: its window
    double power = 0.0;  // the span's loudest fft_size block, mean over the channels
    bool active = false;
    HopPeakFinder::Loudness loudness;  // kHops, active frames: its hops' powers
    bool continuous = false;           // kHops: to the continuous mode
  };
  std::vector<FramePlan> Plan(const AudioBuffer& recording, double floor, double threshold) const;

  std::vector<Signal> Directions(const AudioBuffer& recording, int64_t start) const;
  std::vector<Signal> HopDirections(const AudioBuffer& recording, const FramePlan& frame) const;
};

std::vector<DirectionFinder::Impl::FramePlan> DirectionFinder::Impl::Plan(
    const AudioBuffer& recording, double floor, double threshold) const {
  // Every frame whose start is inside the recording: its span and power,
  // and in kHops its hops' powers and whether its sound was on before its
  // first loud hop.
  const bool time_resolved = options.mode == DoaMode::kHops;
  std::vector<FramePlan> plan;
  std::vector<int64_t> active(1, 0), in_sound(1, 0);  // counts of the frames before k
  // A period that runs past the recording's end stops there: past it there
  // is nothing to hear, and a frame rate of 1e-9 Hz would otherwise ask for
  // 10^13 samples (an int overflow in the span, a silent frame).
  const auto samples = static_cast<double>(recording.FrameCount());
  for (int64_t k = 0; k / options.frame_rate < recording.Duration(); ++k) {
    FramePlan f;
    f.start = std::llround(k / options.frame_rate * fs);
    const double end = std::min((k + 1) / options.frame_rate * fs, samples);
    f.span = time_resolved ? std::max<int64_t>(1, std::llround(end) - f.start) : window_samples;
    f.power = LoudestBlockPower(recording, f.start, static_cast<int>(f.span), options.fft_size);
    const bool loud = f.power > 0.0 && f.power >= threshold;
    // A frame under the threshold whose sound rises holds a new sound over a
    // background that never fell to the noise (activity_rise_db); the rise is
    // counted from a block before the frame's start, so that a sound starting
    // in the frame's first block rises from the background before it.
    const int64_t before = std::min<int64_t>(f.start, options.fft_size);
    const bool rising =
        !loud && f.power > 0.0 && options.activity_rise_db > 0.0 &&
        LargestRise(recording, f.start - before, static_cast<int>(f.span + before),
                    options.fft_size) >= std::pow(10.0, options.activity_rise_db / 10.0);
    f.active = loud || rising;
    bool on = false;
    if (time_resolved && f.active) {
      f.loudness = hops.Measure(recording, f.start, f.span, loud ? threshold : floor);
      on = loud && hops.StartsInSound(recording, f.start, f.loudness);
    }
    active.push_back(active.back() + f.active);
    in_sound.push_back(in_sound.back() + on);
    plan.push_back(std::move(f));
  }
  if (!time_resolved) return plan;

  // The continuous mode where such frames are kContinuousShare of the
  // active ones around.
  const auto count = static_cast<int64_t>(plan.size());
  const auto reach = static_cast<int64_t>(std::lround(kContinuityReach * options.frame_rate));
  for (int64_t k = 0; k < count; ++k) {
    const int64_t lo = std::max<int64_t>(0, k - reach), hi = std::min(count, k + reach + 1);
    const int64_t n = active[hi] - active[lo];
    plan[k].continuous =
        n > 0 && static_cast<double>(in_sound[hi] - in_sound[lo]) >= kContinuousShare * n;
  }
  return plan;
}

std::vector<Signal> DirectionFinder::Impl::HopDirections(const AudioBuffer& recording,
                                                         const FramePlan& frame) const {
  // The hops' peaks gathered into directions, the best-scored few kept of
  // those within kMinClusterShareDb of the strongest energy, reported most
  // trusted first.
  const int64_t start = frame.start, span = frame.span;
  std::vector<DirectionCluster> clusters =
      ClusterHopPeaks(hops.Find(recording, start, frame.loudness), kClusterAngleDeg);
  std::stable_sort(
      clusters.begin(), clusters.end(),
      [](const DirectionCluster& a, const DirectionCluster& b) { return a.score > b.score; });
  if (clusters.empty()) return {};
  double strongest = 0.0;
  for (const DirectionCluster& c : clusters) strongest = std::max(strongest, c.energy);
  const double min_energy = strongest * std::pow(10.0, -kMinClusterShareDb / 10.0);
  std::erase_if(clusters, [&](const DirectionCluster& c) { return c.energy < min_energy; });
  if (static_cast<int>(clusters.size()) > options.max_directions) {
    clusters.resize(options.max_directions);
  }
  std::stable_sort(
      clusters.begin(), clusters.end(),
      [](const DirectionCluster& a, const DirectionCluster& b) { return a.trust > b.trust; });

  // Their arrival times, searched from each one's first hop.
  const int h = hops.hop_samples();
  std::vector<OnsetQuery> queries;
  for (const DirectionCluster& c : clusters) {
    queries.push_back({c.direction, static_cast<int64_t>(c.first_hop) * h, 2 * h});
  }
  const std::vector<double> delays = arrivals.Delays(recording, start, span, queries);

  std::vector<Signal> signals;
  for (size_t i = 0; i < clusters.size(); ++i) {
    Signal s{clusters[i].direction, clusters[i].energy, clusters[i].frequency};
    s.delay = delays[i];
    s.direction_std_deg = std::max(kMinDirectionStdDeg, clusters[i].spread_deg);
    signals.push_back(s);
  }
  return signals;
}

std::vector<Signal> DirectionFinder::Impl::Directions(const AudioBuffer& recording,
                                                      int64_t start) const {
  // The window's peaks, then energy and frequency per direction, strongest first.
  SrpBlock block = window.Analyse(recording, start);
  const std::vector<SrpPeak> peaks = window.Peaks(&block, options.max_directions);
  std::vector<Signal> signals;
  for (const SrpPeak& peak : peaks) {
    Signal signal = window.Describe(block, peak.direction);
    if (std::isfinite(signal.energy) && signal.energy > 0.0) signals.push_back(signal);
  }
  std::stable_sort(signals.begin(), signals.end(),
                   [](const Signal& a, const Signal& b) { return a.energy > b.energy; });
  return signals;
}

DirectionFinder::DirectionFinder(const MicrophoneArray& array, const DoaOptions& options) {
  impl_ = std::make_unique<Impl>(array, options);
}

DirectionFinder::~DirectionFinder() = default;

std::vector<DoaFrame> DirectionFinder::Run(const AudioBuffer& recording,
                                           DoaSummary* summary) const {
  const auto clock_start = std::chrono::steady_clock::now();
  RASSL_CHECK_EQ(recording.ChannelCount(), impl_->channels);
  RASSL_CHECK_EQ(recording.sample_rate, impl_->fs);
  for (const auto& channel : recording.channels) {
    RASSL_CHECK_EQ(static_cast<int64_t>(channel.size()), recording.FrameCount());
  }

  // The activity threshold from the recording's own noise floor.
  const double floor = NoiseFloor(recording, impl_->options.fft_size);
  const double threshold = floor * std::pow(10.0, impl_->options.activity_db / 10.0);

  std::vector<DoaFrame> frames;
  DoaSummary s;
  s.noise_floor = floor;
  const std::vector<Impl::FramePlan> plan = impl_->Plan(recording, floor, threshold);
  for (size_t k = 0; k < plan.size(); ++k) {
    // One frame: directions if active.
    const Impl::FramePlan& p = plan[k];
    DoaFrame frame;
    frame.frame = static_cast<int64_t>(k);
    frame.time = static_cast<double>(k) / impl_->options.frame_rate;
    frame.power = p.power;
    if (p.active) {
      if (impl_->options.mode == DoaMode::kWindow) {
        frame.signals = impl_->Directions(recording, p.start);
      } else if (p.continuous) {
        frame.signals = impl_->continuous.Find(recording, p.start);
        s.continuous_frames += !frame.signals.empty();
      } else {
        frame.signals = impl_->HopDirections(recording, p);
      }
    }
    s.silent_frames += frame.signals.empty();
    s.directions += static_cast<int64_t>(frame.signals.size());
    frames.push_back(std::move(frame));
  }
  s.frames = static_cast<int64_t>(frames.size());
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  if (summary) *summary = s;
  return frames;
}

}  // namespace rassl
