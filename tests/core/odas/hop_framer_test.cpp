// ODAS hops into rassl frames (core/odas/hop_framer.h): the time of a hop,
// frames that hold a non-integer number of hops, weak and silent slots
// dropped, repeats merged, the cap, the rotation and the pose.
#include "core/odas/hop_framer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/error.h"

namespace rassl::odas {
namespace {

using ::testing::HasSubstr;

OdasHop Hop(uint64_t stamp, std::vector<OdasSource> sources) {
  OdasHop hop;
  hop.time_stamp = stamp;
  hop.sources = std::move(sources);
  hop.line = static_cast<long>(stamp);
  return hop;
}

OdasSource Source(double x, double y, double z, double value) {
  return {Eigen::Vector3d(x, y, z), value, -1};
}

Pose FixedPose(double) {
  Pose p;
  p.position = Eigen::Vector3d(1.0, 2.0, 0.5);
  return p;
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

TEST(HopFramer, AHopIsAtItsWindowsCentre) {
  HopFramer framer(HopFraming{}, FixedPose);
  // 128-sample hops, 256-sample windows at 16 kHz: hop 1 is samples [0, 256).
  EXPECT_DOUBLE_EQ(framer.HopTime(1), 128.0 / 16000.0);
  EXPECT_DOUBLE_EQ(framer.HopTime(3), (256.0 + 128.0) / 16000.0);
}

TEST(HopFramer, FramesHoldTheHopsWhoseCentresFallInThem) {
  HopFraming framing;
  framing.frame_rate = 4.0;  // 0.25 s: 31.25 hops of 8 ms
  HopFramer framer(framing, FixedPose);
  std::vector<Observation> frames;
  // Hop k's centre is 0.008 (k - 1) + 0.008 s: hops 1..31 are in frame 0
  // (the centre of hop 31 is 0.248 s), hop 32 (0.256 s) opens frame 1.
  for (uint64_t k = 1; k <= 31; ++k) {
    const auto done = framer.Add(Hop(k, {Source(1, 0, 0, 0.5)}), "ssl.json");
    EXPECT_TRUE(done.empty()) << k;
  }
  const auto done = framer.Add(Hop(32, {Source(0, 1, 0, 0.5)}), "ssl.json");
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].frame, 0);
  EXPECT_DOUBLE_EQ(done[0].time, 0.0);
  ASSERT_EQ(done[0].signals.size(), 1u);  // 31 hops of one direction: one signal
  EXPECT_LT(AngleDeg(done[0].signals[0].direction_array, Eigen::Vector3d::UnitX()), 1e-9);
  const auto last = framer.Finish();
  ASSERT_EQ(last.size(), 1u);
  EXPECT_EQ(last[0].frame, 1);
  EXPECT_DOUBLE_EQ(last[0].time, 0.25);
  EXPECT_LT(AngleDeg(last[0].signals[0].direction_array, Eigen::Vector3d::UnitY()), 1e-9);
  EXPECT_TRUE(framer.Finish().empty());
}

TEST(HopFramer, SilentFramesBetweenHopsAreWrittenEmpty) {
  HopFramer framer(HopFraming{}, FixedPose);
  EXPECT_TRUE(framer.Add(Hop(1, {Source(1, 0, 0, 0.5)}), "ssl.json").empty());
  // Hop 126's centre is 1.008 s: frame 4. Frames 0..3 are done, 1..3 silent.
  const auto done = framer.Add(Hop(126, {Source(0, 0, 0, 0.0)}), "ssl.json");
  ASSERT_EQ(done.size(), 4u);
  for (int f = 0; f < 4; ++f) EXPECT_EQ(done[f].frame, f);
  EXPECT_EQ(done[0].signals.size(), 1u);
  for (int f = 1; f < 4; ++f) EXPECT_TRUE(done[f].signals.empty());
  // Frame 4 had only a zero slot at E 0.000: silent, not an error.
  const auto last = framer.Finish();
  ASSERT_EQ(last.size(), 1u);
  EXPECT_TRUE(last[0].signals.empty());
  EXPECT_EQ(last[0].world_T_array.position, Eigen::Vector3d(1.0, 2.0, 0.5));
}

TEST(HopFramer, WeakSourcesAreDroppedAndRepeatsMergeKeepingTheStrongest) {
  HopFraming framing;
  framing.min_energy = 0.1;
  framing.merge_deg = 10.0;
  framing.max_signals = 2;
  HopFramer framer(framing, FixedPose);
  const Eigen::Vector3d a(1, 0, 0);
  const Eigen::Vector3d a_near = Eigen::Vector3d(1, std::tan(4.0 * M_PI / 180.0), 0);
  framer.Add(
      Hop(1, {Source(a.x(), a.y(), a.z(), 0.3), Source(0, 0, 1, 0.05), Source(0, 1, 0, 0.2)}),
      "ssl.json");
  framer.Add(Hop(2, {Source(a_near.x(), a_near.y(), a_near.z(), 0.6), Source(0, -1, 0, 0.15)}),
             "ssl.json");
  const auto frames = framer.Finish();
  ASSERT_EQ(frames.size(), 1u);
  const auto& s = frames[0].signals;
  // Three arrivals above 0.1 (a merged with a_near, +y, -y), the 2 strongest kept.
  ASSERT_EQ(s.size(), 2u);
  EXPECT_DOUBLE_EQ(s[0].energy, 0.6);
  // The merged direction is the value-weighted mean: between a and a_near, nearer a_near.
  EXPECT_GT(AngleDeg(s[0].direction_array, a), 2.0);
  EXPECT_LT(AngleDeg(s[0].direction_array, a_near), 2.0);
  EXPECT_NEAR(s[0].direction_array.norm(), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(s[1].energy, 0.2);
  EXPECT_LT(AngleDeg(s[1].direction_array, Eigen::Vector3d::UnitY()), 1e-9);
  EXPECT_DOUBLE_EQ(s[1].frequency, framing.frequency);
}

TEST(HopFramer, DirectionsAreRotatedIntoTheArrayFrameAndThePoseIsTheFramesTime) {
  HopFraming framing;
  framing.array_R_odas = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  std::vector<double> asked;
  HopFramer framer(framing, [&](double t) {
    asked.push_back(t);
    return FixedPose(t);
  });
  framer.Add(Hop(40, {Source(1, 0, 0, 0.5)}), "ssl.json");  // centre 0.32 s: frame 1
  const auto frames = framer.Finish();
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].frame, 1);
  EXPECT_LT(AngleDeg(frames[0].signals[0].direction_array, Eigen::Vector3d::UnitY()), 1e-9);
  ASSERT_EQ(asked.size(), 1u);
  EXPECT_DOUBLE_EQ(asked[0], 0.25);
}

TEST(HopFramer, BadHopsAndOptionsAreRefused) {
  HopFramer framer(HopFraming{}, FixedPose);
  try {
    framer.Add(Hop(3, {Source(0, 0, 0, 0.5)}), "ssl.json");
    FAIL() << "a strong source with no direction was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("ssl.json:3: src[0] has a value of 0.5 but no direction"));
  }
  // A huge or a tiny finite component is still a direction (its norm
  // overflowed into (0, 0, 0) once, and the writer aborted: found by fuzzing,
  // tests/fuzz/corpus/odas_reader/crash_direction_norm_overflow.json).
  HopFramer extreme(HopFraming{}, FixedPose);
  extreme.Add(Hop(1, {Source(0.414, 4e206, 0.07, 0.5), Source(1e-320, 0, 0, 0.5)}), "ssl.json");
  const auto extremes = extreme.Finish();
  ASSERT_EQ(extremes.size(), 1u);
  ASSERT_EQ(extremes[0].signals.size(), 2u);
  EXPECT_LT(AngleDeg(extremes[0].signals[0].direction_array, Eigen::Vector3d::UnitY()), 1e-9);
  EXPECT_LT(AngleDeg(extremes[0].signals[1].direction_array, Eigen::Vector3d::UnitX()), 1e-9);
  HopFramer jumpy(HopFraming{}, FixedPose);
  jumpy.Add(Hop(1, {}), "ssl.json");
  EXPECT_THROW(jumpy.Add(Hop(uint64_t{1} << 40, {}), "ssl.json"), Error);  // 10^10 frames ahead
  // Jumps each under the cap, but adding up to more frames than an
  // observations file may have (a hostile sweep: 2.8 million frames from
  // four hops): the third hop is refused, with its line.
  const HopFraming framing;
  const auto step =
      static_cast<uint64_t>(900000.0 / framing.frame_rate * framing.sample_rate / framing.hop_size);
  HopFramer growing(framing, FixedPose);
  size_t frames = growing.Add(Hop(1, {}), "ssl.json").size();
  frames += growing.Add(Hop(1 + step, {}), "ssl.json").size();
  EXPECT_EQ(frames, 900000u);
  try {
    growing.Add(Hop(1 + 2 * step, {}), "ssl.json");
    FAIL() << "1.8 million frames were made";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("more than the 1000000 frames an observations file may have"));
  }
  HopFramer late(HopFraming{}, FixedPose);
  EXPECT_THROW(late.Add(Hop(~uint64_t{0}, {}), "ssl.json"), Error);  // beyond 10^12 s

  HopFraming bad;
  bad.min_energy = 0.0;
  EXPECT_THROW(CheckHopFraming(bad), Error);
  bad = HopFraming{};
  bad.frame_size = 64;  // smaller than the hop
  EXPECT_THROW(CheckHopFraming(bad), Error);
  bad = HopFraming{};
  bad.merge_deg = 181.0;
  EXPECT_THROW(CheckHopFraming(bad), Error);
  bad = HopFraming{};
  bad.frame_rate = std::nan("");
  EXPECT_THROW(CheckHopFraming(bad), Error);
}

}  // namespace
}  // namespace rassl::odas
