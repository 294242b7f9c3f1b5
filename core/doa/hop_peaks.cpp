// The peaks of each hop. A hop of H samples analyses 2H (one periodic sine
// window: consecutive hops overlap by half and the squared windows sum to
// one, so the hops' powers of a sound sum to its energy wherever it falls), searched as the whole
// window is (core/doa/srp_search.h) for up to kPeaksPerHop peaks: the first is the hop's dominant
// arrival, and three leave room for a phantom and the two arrivals that make it, which
// core/doa/phantom_rejection.h then drops. Hops more than kHopRangeDb below the span's loudest are
// not searched, nor those more than kEarlySpan after the first loud one: a clap's reverberant tail
// there holds no specular arrival the 4-direction cap would keep, and it is most of the cost. Where
// the sound was already on before the first loud hop (continuous sound: speech, music, machines),
// that hop is no onset, and kOnsetSpan from the loud hop with the strongest onset is searched
// instead (HopPeakFinder::StrongestOnset). A peak heard by one plane of pairs only is a phantom
// too, and dropped before the bisector rule (kPlanarShare).
//
// Each peak's score, which ranks a frame's directions (core/doa/doa.cpp):
// the hop's power times the peak's coherence, the mean of the pairs'
// whitened correlations at its lags (on the hop's correlations before any
// peak was removed) with the highest kTrimmedShare of the pairs left out.
// The steered cross-power (the energy) ranked them before, and it is
// inflated between coherent arrivals of one hop, which it collects the
// cross terms of: on the classroom's hidden benchmark a phantom between a
// south-wall reflection and its mirror partner had 1.8e-3 cross-power
// against the reflection's 1.7e-3 (SRP 3.6 against 4.3). A pair's whitened
// correlation at a lone plane wave's lag is its share of the hop's power
// (1 for one wave), whatever the pair; an interference peak draws on the
// few pairs in which the arrivals add up (seen: 4 of 28 pairs at 0.8-1.3
// for a phantom in the mirror plane, the rest 0.1-0.3), which the trimmed
// mean leaves out. Measured with `rassl doa` on 3 seeds each of the
// classroom's stationary / hidden / moving benchmarks, l_room around_corner
// and hidden behind_partition (the last two with the classroom's [audio]
// table added), as spurious directions / strongest spurious (issue 10's
// definitions; tools/evaluate):
//   cross-power (before):       18/12%, 25/20%, 9/2%, 30/22%, 41/13%
//   power x SRP, untrimmed:      11/0%, 19/23%, 3/0%, 23/11%, 35/15% (cut on the score)
//   power x coherence (this):    3/0%, 17/8%, 3/0%, 18/6%, 33/14%
//   power x coherence^2:         0/0%, 11/3%, 2/0%, 15/0%, 41/17%
//   power x coherence^3:         0/0%, 8/1%, 2/0%, 14/0%, 45/31%
// The higher powers rank behind_partition's mirror-plane phantoms (their
// pairs without a y offset hear the two reflections as one wave) first,
// and its audio-chain position error went from 1.36 m (before) to 2.76 m
// (squared) and 4.14 m (cubed); with the first power it is 0.62 m.
// Hidden's is 2.69 m (2.67 m before; 2.09 / 2.03 m with the higher powers).
// Later (2026-12-23, the audio chain on nine scenes, README), leaving out
// the highest 50% / 75% of the pairs instead of 25%: hidden 13/9%, 7/3%
// (0.48 / 0.34 m against 0.32 m), stationary 0/0% both, behind_partition
// 46/43%, 68/94% (1.50 / 4.34 m against 1.60 m): a true reflection that
// arrives with its mirror partner has pairs in which the two cancel, and
// the lower quantiles drop it with the phantoms.
#include "core/doa/hop_peaks.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/check.h"
#include "core/doa/activity.h"
#include "core/doa/phantom_rejection.h"
#include "core/fft.h"

namespace rassl {
namespace {

constexpr int kPeaksPerHop = 4;
constexpr double kTrimmedShare = 0.25;  // of the pairs, left out of the coherence
// Inside one hop a reflection is coherent with the sound it copies: PHAT
// leaves a half-amplitude copy ~0.05 of the direct SRP, the whitened
// weighting 0.12 .. 0.22 (core/doa/doa.cpp), so hops use the whitened
// weighting and accept a peak down to this share of the hop's first.
constexpr double kHopPeakRatio = 0.1;
constexpr double kHopRangeDb = 15.0;
// Hops are searched from the first loud one for this long: the direct sound
// and the reflections up to order 4 of a classroom (41 ms after the direct
// on the stationary benchmark); later hops hold the reverberant tail, whose
// peaks are spurious directions, and were three quarters of the run time.
constexpr double kEarlySpan = 0.05;  // s
// Where the sound was already on before the first loud hop (its kOnsetHistory
// hops before, those before the span included, average at least the loud
// hops' floor: continuous sound, speech), the early span starts instead at
// the loud hop with the strongest onset, its power over the mean of the
// kOnsetHistory hops before it: there the new sound's direct path leads its
// reflections, as after a clap. A clap in quiet keeps its first loud hop.
constexpr int kOnsetHistory = 4;  // hops: 16 ms at the default 4 ms
// How long after such an onset is searched: after it the sound goes on, and
// later hops mix its direct path with its reflections. Measured on the
// classroom's speech scenario (audio chain, 3 seeds, order 4, mean / median
// position error): searched from the first loud hop for 50 ms (before) 1.64 /
// 1.31 m; from the strongest onset for 8 / 12 / 16 / 24 / 50 ms: 1.24 / 1.05 /
// 1.03 / 1.10 / 1.21 m mean (16 ms: 0.84 m median). The seven clap
// benchmarks, whose claps start after quiet, moved by at most 0.0012 m.
constexpr double kOnsetSpan = 0.016;  // s
// A peak heard in one plane of pairs (core/doa/phantom_rejection.h:
// PlanarSupport::Ratio below this) is a phantom and dropped. Measured with
// `rassl evaluate SCENARIO... --seeds 3 --orders 4 --front-end audio` on the
// classroom's stationary, intermittent, moving (all frames), hidden,
// l_room/around_corner, hidden/behind_partition (the last two with the
// classroom's [audio] table) and obstacles/hidden_obstacles, mean position
// error (m), no rule / 0.15 / 0.2 / 0.25 / 0.3:
//   stationary    0.055  0.054  0.054  0.053  0.052
//   intermittent  0.060  0.056  0.058  0.057  0.058
//   moving        0.701  0.701  0.704  0.702  0.704
//   hidden        3.039  1.406  0.316  0.342  1.331
//   around corner 0.119  0.118  0.118  0.118  0.118
//   partition     1.424  0.268  0.269  1.605  1.573
//   four obstacles 0.086 0.086  0.086  0.085  0.085
// and on the same seven with their seeds moved by 50 (held out, run after
// the choice), no rule / 0.2 / 0.25: hidden 1.743 / 0.343 / 0.366,
// partition 0.661 / 0.410 / 1.621, the other five within 0.007 m. Hidden
// and partition flip between a right and a wrong fix with a few frames'
// directions, hence the steps; 0.2 is the one that kept both. Ranking by
// the directional minimum itself instead of dropping (the score power x
// that minimum) gave hidden 1.45 m and partition 2.25 m; scaling the score
// by min(1, ratio / 0.25), 2.71 / 0.27 m. (kPlanarShare is defined in
// core/doa/phantom_rejection.h, which the continuous mode shares.)

// The order in which a frame's kept directions are reported (HopPeak::trust;
// the cap still keeps them by score): most trusted first, where trust
// favours a peak that every pair hears alike and one that comes early.
// Every pair hears a lone plane wave at its lags with the wave's share of
// the hop's power, so the pairs' correlations there vary little; an
// interference peak draws on the few pairs in which the arrivals add up
// (above), and they vary more: the score is divided by (1 + their
// coefficient of variation)^2 (SpreadTrust). Arrivals crowd as time goes
// on (the image sources within a radius grow as its cube), and a later peak
// is more often several arrivals' interference than one of them: on
// behind_partition, 93-95% of the kept directions first seen 12 ms or more
// after the frame's first peak were spurious, against 13-28% of those seen
// in its first 12 ms, mostly peaks in a mirror plane of the cube (the scene
// is symmetric about the array's y = 0 plane). So the trust also fades as
// exp(-t / kTrustTime), t after the span's first peak. Measured on 3 seeds
// each of the classroom's stationary, moving and hidden benchmarks,
// l_room/around_corner, hidden/behind_partition and obstacles/hidden_obstacles
// (audio, order 4), as frames whose first direction is spurious (issue 10's
// definition), by score (before) and by trust: 0/0/8.3/5.6/15.3/0.3% and
// 0/0/3.3/0/3.1/0%; over powers 1-3 and times 8-32 ms it stayed within
// 1.7-5.8%. The order moves no direction, but the localizer's particle
// draws follow it, so positions moved as with another seed: 10 seeds of
// hidden 0.328 -> 0.337 m, of behind_partition 0.374 -> 0.303 m, the audio
// suites 0.798 -> 0.803 m (standard) and 0.547 -> 0.542 m (seed 4242).
// (Since then the localizer takes a frame's signals in an order of its own,
// core/localize/localizer.cpp, so this order moves no position either.)
// Kept by trust instead of by score the spurious directions fell
// too (behind_partition 41 -> 26%, around_corner 17 -> 2%), but the hidden
// benchmark's position went from 0.32 to 1.73 m: its late reflections, the
// ones that reach around the wall, lost their place to early floor and
// ceiling bounces.
constexpr double kTrustTime = 0.016;  // s

// The options of one hop's search: one FFT over its 2H samples.
DoaOptions HopOptions(const DoaOptions& options, double sample_rate) {
  const int hop = std::max(1, static_cast<int>(std::lround(options.hop * sample_rate)));
  DoaOptions o = options;
  o.fft_size = std::max(kMinDoaFftSize, NextPowerOfTwo(2 * hop));
  o.window = 2.0 * hop / sample_rate;
  o.weighting = DoaWeighting::kWhitened;
  o.min_peak_ratio = kHopPeakRatio;
  return o;
}

// A peak's coherence: the mean over the pairs of their correlations at its
// lags (on the hop's correlations before any peak was removed), leaving out
// the highest kTrimmedShare of the pairs; at least 0.
double RobustCoherence(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const size_t kept =
      std::max<size_t>(1, static_cast<size_t>(std::lround((1.0 - kTrimmedShare) * values.size())));
  double sum = 0.0;
  for (size_t i = 0; i < kept; ++i) sum += values[i];
  return std::max(0.0, sum / kept);
}

}  // namespace

double HopPeakFinder::HistoryPower(const AudioBuffer& recording, int64_t start,
                                   const std::vector<double>& power, int k) const {
  // The mean power of the kOnsetHistory hops before hop k; those before the
  // span from the recording, 0 before its start.
  const int h = hop_samples_;
  double sum = 0.0;
  for (int i = k - kOnsetHistory; i < k; ++i) {
    if (i >= 0) {
      sum += power[i];
    } else if (const int64_t at = start + static_cast<int64_t>(i) * h; at >= 0) {
      sum += LoudestBlockPower(recording, at, 2 * h, 2 * h);
    }
  }
  return sum / kOnsetHistory;
}

bool HopPeakFinder::AfterQuiet(const AudioBuffer& recording, int64_t start,
                               const std::vector<double>& power, int first, double floor) const {
  return HistoryPower(recording, start, power, first) < floor;
}

int HopPeakFinder::StrongestOnset(const AudioBuffer& recording, int64_t start,
                                  const std::vector<double>& power, int first, double floor) const {
  int best = first;
  double best_ratio = -1.0;
  for (int k = first; k < static_cast<int>(power.size()); ++k) {
    if (!(power[k] > 0.0) || power[k] < floor) continue;
    const double history = HistoryPower(recording, start, power, k);
    const double ratio = power[k] / std::max(history, std::numeric_limits<double>::min());
    if (ratio > best_ratio) {
      best_ratio = ratio;
      best = k;
    }
  }
  return best;
}

HopPeakFinder::HopPeakFinder(const MicrophoneArray& array, const DoaOptions& options)
    : hop_samples_(std::max(1, static_cast<int>(std::lround(options.hop * array.sample_rate)))),
      min_separation_deg_(options.min_separation_deg),
      fs_(array.sample_rate),
      search_(array, HopOptions(options, array.sample_rate), SrpTaper::kSine),
      planar_(search_.PairBaselines()),
      mirror_planes_(ArrayMirrorPlanes(array.positions_array)) {}

HopPeakFinder::Loudness HopPeakFinder::Measure(const AudioBuffer& recording, int64_t start,
                                               int64_t span, double threshold) const {
  // Each hop's power; the loudest sets the range searched.
  const int h = hop_samples_;
  const int hops = static_cast<int>((span + h - 1) / h);
  Loudness loudness;
  std::vector<double>& power = loudness.power;
  power.resize(hops);
  for (int k = 0; k < hops; ++k) {
    power[k] = LoudestBlockPower(recording, start + static_cast<int64_t>(k) * h, 2 * h, 2 * h);
  }
  const double loudest = hops > 0 ? *std::max_element(power.begin(), power.end()) : 0.0;
  loudness.floor = std::max(threshold, loudest * std::pow(10.0, -kHopRangeDb / 10.0));
  int& first = loudness.first;
  while (first < hops && (!(power[first] > 0.0) || power[first] < loudness.floor)) ++first;
  return loudness;
}

bool HopPeakFinder::StartsInSound(const AudioBuffer& recording, int64_t start,
                                  const Loudness& loudness) const {
  return loudness.first < static_cast<int>(loudness.power.size()) &&
         !AfterQuiet(recording, start, loudness.power, loudness.first, loudness.floor);
}

std::vector<HopPeak> HopPeakFinder::Find(const AudioBuffer& recording, int64_t start,
                                         const Loudness& loudness) const {
  const int h = hop_samples_;
  const std::vector<double>& power = loudness.power;
  const double floor = loudness.floor;
  const int hops = static_cast<int>(power.size());
  int first = loudness.first;
  std::vector<HopPeak> peaks;
  double early_span = kEarlySpan;
  if (first < hops && !AfterQuiet(recording, start, power, first, floor)) {
    first = StrongestOnset(recording, start, power, first, floor);
    early_span = kOnsetSpan;
  }
  const int last = std::min(hops, first + static_cast<int>(std::ceil(early_span * fs_ / h)));
  for (int k = first; k < last; ++k) {
    if (!(power[k] > 0.0) || power[k] < floor) continue;
    // The hop's peaks with their beams, then its phantoms dropped.
    SrpBlock block = search_.Analyse(recording, start + static_cast<int64_t>(k) * h);
    SrpBlock unremoved;
    unremoved.correlations = block.correlations;
    const std::vector<SrpPeak> found = search_.Peaks(&block, kPeaksPerHop);
    std::vector<HopPeak> hop_peaks;
    std::vector<PhantomCandidate> candidates;
    for (const SrpPeak& p : found) {
      double coherent = 0.0;
      const Signal beam = search_.Describe(block, p.direction, &coherent);
      if (!std::isfinite(coherent) || !(coherent > 0.0)) continue;
      const std::vector<double> pair_values = search_.PairValues(unremoved, p.direction);
      if (planar_.Ratio(pair_values) < kPlanarShare) continue;
      const double score = power[k] * RobustCoherence(pair_values);
      const double trust = SpreadTrust(score, pair_values);
      hop_peaks.push_back({p.direction, p.srp, coherent, beam.frequency, k, score, trust});
      // The phantom rule compares cross-powers. With the score instead it
      // left 30% / 14% spurious on behind_partition (33% / 14% with this),
      // but that scene's position error rose from 0.62 to 1.47 m (3 seeds).
      candidates.push_back({p.direction, coherent});
    }
    const std::vector<bool> phantom = FindPhantoms(candidates, 2.0 * min_separation_deg_);
    // Mirror ghosts (FindMirrorGhosts), against every peak of the hop.
    // Measured with `rassl evaluate` on the nine audio scenes of the
    // README's issue-10 tables (3 seeds, order 4, audio), without -> with:
    // delays within 0.2 ms stationary 89 -> 92%, intermittent 89 -> 93%,
    // tiny 89 -> 94%, moving 82% both (of those 6 dB above the floor 83 ->
    // 84%), the five scenes without a line of sight the same; the spurious
    // shares the same; positions within 0.003 m (stationary 0.053 -> 0.051
    // m). 10 seeds of the hidden, behind_partition and four-obstacle scenes:
    // 0.381 / 0.275 / 0.109 m both. The audio suites: standard 0.792 ->
    // 0.790 m (median 0.146 -> 0.145 m), seed 4242 0.583 -> 0.585 m (around
    // the corner moving 0.659 -> 0.673 m, the other categories within 0.002
    // m). kGhostStrength 1 (any stronger peak): stationary 93%, tiny's
    // spurious 3 -> 0%, but four obstacles 0.091 -> 0.096 m; 1.5 as 2
    // within a point. kGhostAngleDeg was 4 for all of these; 6 gave the same
    // on the nine scenes and the 10 seeds (within 0.002 m and a point), and
    // on a copy of the stationary benchmark with the array yawed 20 degrees
    // (README, "The array turned against the room"), where the ghost lies
    // about 5 degrees from the image, spurious directions 8 -> 2% (10
    // seeds); the audio suites at 6 against 4: 0.790 -> 0.791 m (median
    // 0.145 -> 0.148 m; around the corner static p90 1.10 -> 1.21 m) and
    // 0.585 m both. The continuous mode's peaks
    // (core/doa/continuous_directions.cpp) against their stronger ones by SRP
    // changed nothing on the speech benchmark (8 seeds: 0.428 -> 0.429 m, the
    // same shares), so it has no such rule.
    std::vector<Eigen::Vector3d> directions;
    std::vector<double> scores;
    for (const HopPeak& p : hop_peaks) {
      directions.push_back(p.direction);
      scores.push_back(p.score);
    }
    const std::vector<bool> ghost = FindMirrorGhosts(directions, scores, mirror_planes_);
    for (size_t i = 0; i < hop_peaks.size(); ++i) {
      if (!phantom[i] && !ghost[i]) peaks.push_back(hop_peaks[i]);
    }
  }
  // The trust's fading, from the span's first peak (they come in hop order).
  for (HopPeak& p : peaks) {
    const double t = static_cast<double>(p.hop - peaks.front().hop) * h / fs_;
    p.trust *= std::exp(-t / kTrustTime);
  }
  return peaks;
}

}  // namespace rassl
