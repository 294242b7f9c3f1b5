// The time-resolved finder on continuous sound (core/doa/continuous_directions.h):
// white noise from one direction and its copy (a reflection) from another,
// sounding for two seconds but 10 ms, then quiet; the copy's delay from the beams'
// cross-correlation (ArrivalTimes::CopyDelays); claps keep the hops; and the
// mode's steered response weighted by each frame's new power
// (SrpEmphasis::kOnsets): what rises against what holds, and a held sound alone.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "core/doa/arrival_times.h"
#include "core/doa/doa.h"
#include "core/doa/srp_search.h"
#include "tests/core/doa/doa_signals.h"
#include "tests/core/random_geometry.h"

namespace rassl {
namespace {

using testing::AddNoise;
using testing::AddSource;
using testing::AngleDeg;
using testing::RandomUnit;
using testing::SilentRecording;
using testing::WhiteNoise;

constexpr double kRate = 16000.0;
constexpr int64_t kSounding = 31840;  // 1.99 s of sound (frames 0-7 at 4 per s) ...
constexpr int64_t kTotal = 40000;     // ... then 0.5 s of quiet, the noise floor's
constexpr double kRms = 0.1;
constexpr double kNoisePower = 1e-3 * kRms * kRms;  // 30 dB below the sound
constexpr double kFoundDeg = 2.0;
constexpr double kDelayTolerance = 1e-4;  // s, issue 10's

Eigen::Vector3d Rotated(const Eigen::Vector3d& d, double angle_deg, std::mt19937_64& rng) {
  const Eigen::Vector3d axis = d.cross(RandomUnit(rng)).normalized();
  return Eigen::AngleAxisd(angle_deg * M_PI / 180.0, axis) * d;
}

// Noise from `a` and its copy from `b`, `gain` and `delay` s later, both
// ending at kSounding.
AudioBuffer SoundAndCopy(const MicrophoneArray& array, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b, double gain, double delay,
                         std::mt19937_64& rng) {
  AudioBuffer recording = SilentRecording(array, kTotal);
  const std::vector<double> sound = WhiteNoise(kSounding, kRms, rng);
  AddSource(array, {a, sound}, &recording);
  const auto copied = sound.end() - static_cast<int64_t>(std::ceil(delay * kRate));
  AddSource(array, {b, std::vector<double>(sound.begin(), copied), delay, gain}, &recording);
  AddNoise(kNoisePower, rng, &recording);
  return recording;
}

// The index of the frame's signal nearest to `truth`, if within kFoundDeg.
int Found(const DoaFrame& frame, const Eigen::Vector3d& truth) {
  for (size_t i = 0; i < frame.signals.size(); ++i) {
    if (AngleDeg(frame.signals[i].direction_array, truth) < kFoundDeg) return static_cast<int>(i);
  }
  return -1;
}

// Both arrivals found in the frame, the copy's delay after the sound's
// within kDelayTolerance of `delay`, the sound's 0 (it arrives first).
void ExpectBothWithDelay(const DoaFrame& frame, const Eigen::Vector3d& sound,
                         const Eigen::Vector3d& copy, double delay) {
  const int i = Found(frame, sound), j = Found(frame, copy);
  ASSERT_GE(i, 0);
  ASSERT_GE(j, 0);
  ASSERT_TRUE(frame.signals[i].delay && frame.signals[j].delay);
  EXPECT_NEAR(*frame.signals[j].delay - *frame.signals[i].delay, delay, kDelayTolerance);
  EXPECT_EQ(*frame.signals[i].delay, 0.0);
}

TEST(ContinuousDirections, SoundAndItsCopyAreBothFoundWithTheirDelay) {
  // A reflection 2-20 ms after the sound it copies, 40-80 degrees away, at
  // 0.7 of its amplitude, 10 random geometries, 4 frames per second: every
  // frame within the sound is of continuous sound (none after quiet but the
  // first, and it is one of the eight), and in each both arrivals are
  // found, the copy's delay after the sound within 0.1 ms.
  constexpr int kTrials = 10;
  const MicrophoneArray array = CubeArray(kDefaultCubeEdge, kRate);
  DoaOptions options;
  options.frame_rate = 4.0;
  const DirectionFinder finder(array, options);
  std::mt19937_64 rng(211);
  std::uniform_real_distribution<double> separation(40.0, 80.0), delay(0.002, 0.02);
  for (int trial = 0; trial < kTrials; ++trial) {
    SCOPED_TRACE(trial);
    const Eigen::Vector3d a = RandomUnit(rng);
    const Eigen::Vector3d b = Rotated(a, separation(rng), rng);
    const double d = delay(rng);
    DoaSummary summary;
    const std::vector<DoaFrame> frames =
        finder.Run(SoundAndCopy(array, a, b, 0.7, d, rng), &summary);
    EXPECT_EQ(summary.continuous_frames, 8);
    for (int k = 0; k < 8; ++k) {
      SCOPED_TRACE(k);
      ExpectBothWithDelay(frames[k], a, b, d);
    }
    for (size_t k = 8; k < frames.size(); ++k) EXPECT_TRUE(frames[k].signals.empty());
  }
}

// Bursts of noise that start at once and die away (time constant 15 ms),
// one every 62.5 ms, as syllables come: `length` samples.
std::vector<double> Bursts(int64_t length, std::mt19937_64& rng) {
  constexpr int64_t kPeriod = 1000;
  std::vector<double> x = WhiteNoise(length, kRms, rng);
  for (int64_t t = 0; t < length; ++t) {
    x[t] *= std::exp(-static_cast<double>(t % kPeriod) / (0.015 * kRate));
  }
  return x;
}

// A held harmonic sound (f0 125 Hz, its harmonics of 375-7875 Hz at equal
// amplitudes and random phases) of the given RMS: every STFT frame of it
// has the same power in every bin, as a held vowel nearly has.
std::vector<double> Held(int64_t length, double rms, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> phase(0.0, 2.0 * M_PI);
  std::vector<double> x(length, 0.0);
  constexpr int kFirst = 3, kLast = 63;
  const double amplitude = rms * std::sqrt(2.0 / (kLast - kFirst + 1));
  for (int h = kFirst; h <= kLast; ++h) {
    const double p = phase(rng), w = 2.0 * M_PI * 125.0 * h / kRate;
    for (int64_t t = 0; t < length; ++t) x[t] += amplitude * std::cos(w * t + p);
  }
  return x;
}

TEST(ContinuousDirections, OnsetEmphasisFavoursWhatRisesOverWhatHolds) {
  // Bursts from `a` and a held sound from `b` with 3 times their mean
  // power: over the window the held sound has more power, so without
  // emphasis its peak comes first; weighted by each STFT frame's new power
  // (SrpEmphasis::kOnsets, the continuous mode's), the frames in which the
  // bursts rise count and what holds does not, and `a` comes first. 10
  // random geometries, 50-80 degrees apart.
  constexpr int kTrials = 10;
  constexpr int64_t kLength = 12000, kWindowStart = 4000;  // 0.75 s; 0.25 s from 0.25 s
  const MicrophoneArray array = CubeArray(kDefaultCubeEdge, kRate);
  DoaOptions options;
  options.window = 0.25;
  options.weighting = DoaWeighting::kWhitened;
  const SrpSearch plain(array, options, SrpTaper::kHann, SrpEmphasis::kNone);
  const SrpSearch onsets(array, options, SrpTaper::kHann, SrpEmphasis::kOnsets);
  // A burst's mean power over its period is (15 ms / 2) / 62.5 ms of its peak's.
  const double held_rms = kRms * std::sqrt(3.0 * 0.0075 / 0.0625);
  std::mt19937_64 rng(215);
  std::uniform_real_distribution<double> separation(50.0, 80.0);
  for (int trial = 0; trial < kTrials; ++trial) {
    SCOPED_TRACE(trial);
    const Eigen::Vector3d a = RandomUnit(rng);
    const Eigen::Vector3d b = Rotated(a, separation(rng), rng);
    AudioBuffer recording = SilentRecording(array, kLength);
    AddSource(array, {a, Bursts(kLength, rng)}, &recording);
    AddSource(array, {b, Held(kLength, held_rms, rng)}, &recording);
    AddNoise(kNoisePower, rng, &recording);
    SrpBlock unweighted = plain.Analyse(recording, kWindowStart);
    SrpBlock weighted = onsets.Analyse(recording, kWindowStart);
    const std::vector<SrpPeak> first = plain.Peaks(&unweighted, 1);
    const std::vector<SrpPeak> first_weighted = onsets.Peaks(&weighted, 1);
    ASSERT_EQ(first.size(), 1u);
    ASSERT_EQ(first_weighted.size(), 1u);
    EXPECT_LT(AngleDeg(first[0].direction, b), kFoundDeg);
    EXPECT_LT(AngleDeg(first_weighted[0].direction, a), kFoundDeg);
    // The energies are the unweighted spectra's either way.
    EXPECT_EQ(plain.Describe(unweighted, a).energy, onsets.Describe(weighted, a).energy);
  }
}

TEST(ContinuousDirections, OnsetEmphasisStillFindsAHeldSoundAlone) {
  // A held sound with nothing rising in the window but the sensor noise's
  // fluctuations: each bin's weights are then small, but the whitening
  // divides them out, so its direction is found as without emphasis (10
  // random directions; and with no noise at all, where the frames' powers
  // differ only by rounding).
  constexpr int64_t kLength = 12000, kWindowStart = 4000;
  const MicrophoneArray array = CubeArray(kDefaultCubeEdge, kRate);
  DoaOptions options;
  options.window = 0.25;
  options.weighting = DoaWeighting::kWhitened;
  const SrpSearch onsets(array, options, SrpTaper::kHann, SrpEmphasis::kOnsets);
  std::mt19937_64 rng(216);
  for (int trial = 0; trial < 10; ++trial) {
    SCOPED_TRACE(trial);
    const Eigen::Vector3d b = RandomUnit(rng);
    AudioBuffer recording = SilentRecording(array, kLength);
    AddSource(array, {b, Held(kLength, kRms, rng)}, &recording);
    AudioBuffer noisy = recording;
    AddNoise(kNoisePower, rng, &noisy);
    for (const AudioBuffer* r : {&noisy, &recording}) {
      SrpBlock block = onsets.Analyse(*r, kWindowStart);
      const std::vector<SrpPeak> first = onsets.Peaks(&block, 1);
      ASSERT_EQ(first.size(), 1u);
      EXPECT_LT(AngleDeg(first[0].direction, b), kFoundDeg);
    }
  }
}

TEST(ContinuousDirections, ShortFramesAreSearchedOverAtLeast64Ms) {
  // At 100 frames per second a frame's period is 10 ms, too short to
  // average a running sound over; each frame inside the sound (all but the
  // last 64 ms, whose windows reach past it) still finds both arrivals and
  // the copy's delay, from the 64 ms after its start.
  const MicrophoneArray array = CubeArray(kDefaultCubeEdge, kRate);
  DoaOptions options;
  options.frame_rate = 100.0;
  const DirectionFinder finder(array, options);
  std::mt19937_64 rng(214);
  const Eigen::Vector3d a = RandomUnit(rng);
  const Eigen::Vector3d b = Rotated(a, 60.0, rng);
  constexpr double kCopyDelay = 0.007;
  DoaSummary summary;
  const std::vector<DoaFrame> frames =
      finder.Run(SoundAndCopy(array, a, b, 0.7, kCopyDelay, rng), &summary);
  EXPECT_GE(summary.continuous_frames, 199);
  for (int k = 0; k < 192; ++k) {
    SCOPED_TRACE(k);
    ExpectBothWithDelay(frames[k], a, b, kCopyDelay);
  }
}

TEST(ContinuousDirections, CopyDelaysCountFromTheEarliestWhicheverComesFirst) {
  // Three directions of one running sound: the first given arrives 6 ms
  // after the second, the third 3 ms after the second. The delays count from
  // the second (0), not from the first given.
  const MicrophoneArray array = CubeArray(kDefaultCubeEdge, kRate);
  const ArrivalTimes arrivals(array, DoaOptions{});
  std::mt19937_64 rng(212);
  const Eigen::Vector3d a = RandomUnit(rng);
  const Eigen::Vector3d b = Rotated(a, 60.0, rng);
  const Eigen::Vector3d c = Rotated(a, 100.0, rng);
  AudioBuffer recording = SilentRecording(array, 8000);
  const std::vector<double> sound = WhiteNoise(8000, kRms, rng);
  AddSource(array, {a, sound, 0.006}, &recording);
  AddSource(array, {b, sound, 0.0, 0.8}, &recording);
  AddSource(array, {c, sound, 0.003, 0.6}, &recording);
  AddNoise(kNoisePower, rng, &recording);
  const std::vector<double> delays = arrivals.CopyDelays(recording, 0, 8000, {a, b, c}, 0.03);
  ASSERT_EQ(delays.size(), 3u);
  EXPECT_NEAR(delays[0], 0.006, kDelayTolerance);
  EXPECT_EQ(delays[1], 0.0);
  EXPECT_NEAR(delays[2], 0.003, kDelayTolerance);
  // One direction, or none: nothing to count from but itself.
  EXPECT_EQ(arrivals.CopyDelays(recording, 0, 8000, {a}, 0.03), std::vector<double>{0.0});
  EXPECT_TRUE(arrivals.CopyDelays(recording, 0, 8000, {}, 0.03).empty());
}

TEST(ContinuousDirections, ClapsAfterQuietKeepTheHops) {
  // A clap every frame, each after quiet: no frame goes to the continuous
  // mode, and every one finds the clap's direction.
  const MicrophoneArray array = CubeArray(kDefaultCubeEdge, kRate);
  DoaOptions options;
  options.frame_rate = 4.0;
  const DirectionFinder finder(array, options);
  std::mt19937_64 rng(213);
  const Eigen::Vector3d a = RandomUnit(rng);
  AudioBuffer recording = SilentRecording(array, kTotal);
  for (int k = 0; k < 8; ++k) {
    AddSource(array, {a, testing::Clap(0.01, 0.003, kRms, kRate, rng), 0.25 * k + 0.05},
              &recording);
  }
  AddNoise(kNoisePower, rng, &recording);
  DoaSummary summary;
  const std::vector<DoaFrame> frames = finder.Run(recording, &summary);
  EXPECT_EQ(summary.continuous_frames, 0);
  for (int k = 0; k < 8; ++k) {
    SCOPED_TRACE(k);
    EXPECT_GE(Found(frames[k], a), 0);
  }
}

}  // namespace
}  // namespace rassl
