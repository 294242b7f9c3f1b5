// The direction table's scores (tools/evaluate/evaluation.h: ScoreDirections):
// the direction-only spurious share, and the one that asks the aligned
// delay to agree too, on hand-made frames.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "tools/evaluate/evaluation.h"

namespace rassl {
namespace {

PathTruth Path(int order, const Eigen::Vector3d& direction, double delay) {
  PathTruth p;
  p.order = order;
  p.direction_array = direction.normalized();
  p.delay = delay;
  p.energy = 1.0;
  return p;
}

Signal Reported(const Eigen::Vector3d& direction, double delay) {
  Signal s;
  s.direction_array = direction.normalized();
  s.energy = 1.0;
  s.frequency = 1000.0;
  s.delay = delay;
  return s;
}

TruthFrame Frame(std::vector<PathTruth> paths) {
  TruthFrame t;
  t.sources.push_back({});
  t.sources.front().active = true;
  t.paths = std::move(paths);
  return t;
}

TEST(DirectionScores, APhantomNearAWeakPathIsSpuriousInTimeNotInDirection) {
  // Three paths; the frame reports two of them at their times after the
  // first (delays relative to it) and a phantom reported first, at the
  // third path's direction but at the first path's time (as the hidden
  // benchmark's was: at the wall pair's time, near an order-3 path).
  const Eigen::Vector3d a(1, 0, 0), b(0, 1, 0), weak(0, 0, 1);
  const TruthFrame t = Frame({Path(1, a, 0.010), Path(1, b, 0.013), Path(3, weak, 0.030)});
  Observation o;
  o.signals = {Reported(weak, 0.0), Reported(a, 0.0), Reported(b, 0.003)};
  const tools::DirectionScoreRow row = tools::ScoreDirections("hand", {{o}}, {{t}});
  EXPECT_EQ(row.directions, 3);
  EXPECT_DOUBLE_EQ(row.spurious, 0.0);  // every direction is near a path
  EXPECT_EQ(row.timed, 3);
  EXPECT_DOUBLE_EQ(row.spurious_timed, 1.0 / 3.0);      // the phantom's time is 20 ms off
  EXPECT_DOUBLE_EQ(row.strongest_spurious_timed, 1.0);  // and it came first

  // The same frame with the phantom at its path's time: nothing spurious;
  // the alignment follows the majority, not the first report.
  o.signals = {Reported(weak, 0.020), Reported(a, 0.0), Reported(b, 0.003)};
  const tools::DirectionScoreRow right = tools::ScoreDirections("hand", {{o}}, {{t}});
  EXPECT_DOUBLE_EQ(right.spurious_timed, 0.0);
  EXPECT_DOUBLE_EQ(right.strongest_spurious_timed, 0.0);

  // Within tools::kMatchDelay is on time; signals without a delay are not judged.
  o.signals = {Reported(a, 0.0), Reported(b, 0.003 + 0.9 * tools::kMatchDelay),
               Reported(weak, 0.0)};
  o.signals[2].delay.reset();
  const tools::DirectionScoreRow loose = tools::ScoreDirections("hand", {{o}}, {{t}});
  EXPECT_EQ(loose.timed, 2);
  EXPECT_DOUBLE_EQ(loose.spurious_timed, 0.0);
  // Far in direction is spurious either way.
  o.signals = {Reported(a, 0.0), Reported(Eigen::Vector3d(-1, -1, 0), 0.003)};
  const tools::DirectionScoreRow far = tools::ScoreDirections("hand", {{o}}, {{t}});
  EXPECT_DOUBLE_EQ(far.spurious, 0.5);
  EXPECT_DOUBLE_EQ(far.spurious_timed, 0.5);
}

TEST(DirectionScores, DelaysAboveTheNoiseFloorCountOnlyArrivalsAtLeast6dBAboveIt) {
  // The first path at 10 dB above a floor of 1e-4, the second at 8 dB, the
  // third at 3 dB; each reported delay is off by a known error.
  const double floor = 1e-4;
  const Eigen::Vector3d a(1, 0, 0), b(0, 1, 0), c(0, 0, 1);
  std::vector<PathTruth> paths = {Path(0, a, 0.010), Path(1, b, 0.013), Path(1, c, 0.016)};
  paths[0].energy = floor * std::pow(10.0, 1.0);
  paths[1].energy = floor * std::pow(10.0, 0.8);
  paths[2].energy = floor * std::pow(10.0, 0.3);
  const TruthFrame t = Frame(paths);
  Observation o;
  o.signals = {Reported(a, 0.0), Reported(b, 0.003 + 1e-4), Reported(c, 0.006 + 1e-3)};
  const tools::DirectionScoreRow row = tools::ScoreDirections("hand", {{o}}, {{t}}, {floor});
  EXPECT_EQ(row.delays, 3);
  EXPECT_NEAR(row.delay_within_0_2ms, 2.0 / 3.0, 1e-12);
  EXPECT_EQ(row.delays_above_floor, 2);  // the 3 dB arrival is left out
  EXPECT_NEAR(row.delay_above_floor_error_median, 0.5e-4, 1e-12);
  EXPECT_NEAR(row.delay_above_floor_error_p90, 0.9e-4, 1e-12);
  EXPECT_DOUBLE_EQ(row.delay_above_floor_within_0_2ms, 1.0);

  // A reference (the first-reported arrival) below the margin leaves none.
  paths[0].energy = floor * std::pow(10.0, 0.5);
  const tools::DirectionScoreRow weak =
      tools::ScoreDirections("hand", {{o}}, {{Frame(paths)}}, {floor});
  EXPECT_EQ(weak.delays, 3);
  EXPECT_EQ(weak.delays_above_floor, 0);
  EXPECT_DOUBLE_EQ(weak.delay_above_floor_within_0_2ms, 0.0);

  // Without a floor (no sensor noise, or none given) every delay counts.
  for (const std::vector<double>& none : {std::vector<double>{}, std::vector<double>{0.0}}) {
    const tools::DirectionScoreRow all = tools::ScoreDirections("hand", {{o}}, {{t}}, none);
    EXPECT_EQ(all.delays_above_floor, 3);
    EXPECT_DOUBLE_EQ(all.delay_above_floor_within_0_2ms, all.delay_within_0_2ms);
  }
}

}  // namespace
}  // namespace rassl
