// Arrival times (core/doa/arrival_times.h) where a louder arrival leaks into
// a weaker one's steered cross-power: a mirrored pair of reflections that
// arrive together, and a weaker wave in their mirror plane after them.
#include "core/doa/arrival_times.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "core/doa/doa.h"
#include "tests/core/doa/doa_signals.h"
#include "tests/core/random_geometry.h"

namespace rassl {
namespace {

using testing::AddNoise;
using testing::AddSource;
using testing::Clap;
using testing::RandomUnit;
using testing::SilentRecording;

constexpr double kRate = 16000.0;
constexpr double kRms = 0.1;
constexpr double kNoisePower = 1e-3 * kRms * kRms;  // 30 dB below the clap
constexpr int64_t kSpan = 4000;                     // 250 ms, a frame at 4 frames/s
constexpr double kOnset = 0.030;                    // s into the span
constexpr int kHop = 64;                            // 4 ms, the hops' default

TEST(ArrivalTimes, AWeakArrivalAfterALoudMirroredPairKeepsItsOwnDelay) {
  // Two reflections mirrored across the cube's y = 0 plane arrive together
  // (a symmetric room), each twice the amplitude of a third arrival in that
  // plane 2.5 ms later. The pairs that are mirror images of each other hear
  // the pair's cross terms at lag 0, as they hear the third wave, so the
  // pair leaks into the third's steered cross-power (README, "Where the
  // large errors come from"). Held as a floor over 20 geometries: measured
  // 18 (the two others 1.5 ms late and 2.1 ms early). The lower quartile of
  // the pairs' smoothed products instead of their sum, for the onsets, gave
  // 15 here (and 1-5 points more delays within 0.2 ms on four of the nine
  // audio scenes, one point less on one, 3 seeds): not adopted.
  constexpr int kTrials = 20;
  constexpr int kMinWithin = 17;
  constexpr double kDelay = 0.0025;  // s
  constexpr double kTolerance = 1e-4;
  const MicrophoneArray array = CubeArray(kDefaultCubeEdge, kRate);
  const ArrivalTimes arrivals(array, DoaOptions{});
  std::mt19937_64 rng(311);
  int within = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    SCOPED_TRACE(trial);
    Eigen::Vector3d a = RandomUnit(rng);
    a.y() = 0.5 + 0.4 * std::abs(a.y());  // well off the plane
    a.normalize();
    const Eigen::Vector3d mirror(a.x(), -a.y(), a.z());
    Eigen::Vector3d in_plane = RandomUnit(rng);
    in_plane.y() = 0.0;
    in_plane.normalize();
    AudioBuffer recording = SilentRecording(array, kSpan);
    const std::vector<double> clap = Clap(0.01, 0.003, kRms, kRate, rng);
    AddSource(array, {a, clap, kOnset}, &recording);
    AddSource(array, {mirror, clap, kOnset}, &recording);
    AddSource(array, {in_plane, clap, kOnset + kDelay, 0.5}, &recording);
    AddNoise(kNoisePower, rng, &recording);
    const int64_t hop_a = static_cast<int64_t>(kOnset * kRate) / kHop * kHop;
    const int64_t hop_c = static_cast<int64_t>((kOnset + kDelay) * kRate) / kHop * kHop;
    const std::vector<double> delays =
        arrivals.Delays(recording, 0, kSpan, {{a, hop_a, 2 * kHop}, {in_plane, hop_c, 2 * kHop}});
    ASSERT_EQ(delays.size(), 2u);
    within += std::abs(delays[1] - delays[0] - kDelay) <= kTolerance;
  }
  RecordProperty("delay_within_0_1ms", within);
  std::printf("delay within 0.1 ms: %d / %d\n", within, kTrials);
  EXPECT_GE(within, kMinWithin);
}

}  // namespace
}  // namespace rassl
