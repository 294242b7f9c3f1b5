// The direction table's scores (tools/evaluate/evaluation.h: ScoreDirections):
// the direction-only spurious share, and the one that asks the aligned
// delay to agree too, on hand-made frames.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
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

}  // namespace
}  // namespace rassl
