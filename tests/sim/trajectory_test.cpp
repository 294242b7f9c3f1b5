// Trajectories and signal schedules: linear interpolation with hold before
// and after, slerped orientations of unit norm, and schedule edges.
#include "sim/scenario/trajectory.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

namespace rassl::sim {
namespace {

// Interpolation is a few flops on values of order 10: rounding only.
constexpr double kTolerance = 1e-12;

Eigen::Vector3d RandomPoint(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  return {u(rng), u(rng), u(rng)};
}

Eigen::Quaterniond RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
}

TEST(Trajectory, PositionIsLinearBetweenWaypointsAndHeldOutside) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> step(0.1, 3.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    // A random trajectory of 1..6 waypoints with increasing times.
    std::vector<Waypoint> trajectory;
    double t = step(rng) - 1.0;
    const int n = 1 + trial % 6;
    for (int i = 0; i < n; ++i, t += step(rng)) trajectory.push_back({t, RandomPoint(rng)});
    // Exactly at every waypoint.
    for (const Waypoint& w : trajectory) {
      EXPECT_LT((PositionAt(trajectory, w.time) - w.position).norm(), kTolerance) << trial;
    }
    // Held before the first and after the last.
    EXPECT_EQ(PositionAt(trajectory, trajectory.front().time - 5.0), trajectory.front().position);
    EXPECT_EQ(PositionAt(trajectory, trajectory.back().time + 5.0), trajectory.back().position);
    // Inside a segment: the affine combination of its ends.
    for (int i = 0; i + 1 < n; ++i) {
      const double s = unit(rng);
      const Waypoint& a = trajectory[i];
      const Waypoint& b = trajectory[i + 1];
      const double ts = a.time + s * (b.time - a.time);
      const Eigen::Vector3d expected = a.position + s * (b.position - a.position);
      EXPECT_LT((PositionAt(trajectory, ts) - expected).norm(), 1e-9)
          << "trial " << trial << " segment " << i << " s " << s;
    }
  }
}

TEST(Trajectory, PoseSlerpHasUnitNormAndEndsAtTheWaypoints) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<PoseWaypoint> trajectory(2);
    trajectory[0].time = 1.0;
    trajectory[1].time = 3.0;
    for (PoseWaypoint& w : trajectory) {
      w.pose.position = RandomPoint(rng);
      w.pose.orientation = RandomRotation(rng);
    }
    const Eigen::Quaterniond& qa = trajectory[0].pose.orientation;
    const Eigen::Quaterniond& qb = trajectory[1].pose.orientation;
    const double s = unit(rng);
    const Pose pose = PoseAt(trajectory, 1.0 + 2.0 * s);
    EXPECT_NEAR(pose.orientation.norm(), 1.0, kTolerance) << trial;
    // Slerp moves at constant angular rate along the shorter arc.
    const double total = qa.angularDistance(qb);
    EXPECT_NEAR(qa.angularDistance(pose.orientation), s * total, 1e-9) << trial << " s " << s;
    EXPECT_NEAR(pose.orientation.angularDistance(qb), (1.0 - s) * total, 1e-9) << trial;
    EXPECT_LT(
        (pose.position - (1.0 - s) * trajectory[0].pose.position - s * trajectory[1].pose.position)
            .norm(),
        1e-9);
    // The ends and the holds.
    EXPECT_LT(PoseAt(trajectory, 0.0).orientation.angularDistance(qa), kTolerance);
    EXPECT_LT(PoseAt(trajectory, 3.0).orientation.angularDistance(qb), 1e-7);
    EXPECT_EQ(PoseAt(trajectory, 9.0).position, trajectory[1].pose.position);
  }
}

TEST(Trajectory, APauseBetweenTwoEqualWaypointsIsExactlyStill) {
  // Frames at one position share their image sources and paths
  // (sim/simulator.cpp), so a pause must not move by an ulp; the position
  // 1/3 of the way, (2/3) a + (1/3) a, is not a in floating point.
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d p = RandomPoint(rng);
    const std::vector<Waypoint> still = {{0.0, p}, {2.0, p}, {3.0, RandomPoint(rng)}};
    std::vector<PoseWaypoint> turning(2);
    turning[1].time = 2.0;
    turning[0].pose.position = turning[1].pose.position = p;
    turning[1].pose.orientation = RandomRotation(rng);
    const double t = 2.0 * unit(rng);
    EXPECT_EQ(PositionAt(still, t), p) << trial << " t " << t;
    EXPECT_EQ(PoseAt(turning, t).position, p) << trial << " t " << t;
  }
}

TEST(Schedule, ContinuousIsAlwaysActive) {
  const SignalSchedule schedule;
  EXPECT_TRUE(IsActive(schedule, 0.0));
  EXPECT_TRUE(IsActive(schedule, 123.4));
  const auto spans = ActiveIntervals(schedule, 7.5);
  ASSERT_EQ(spans.size(), 1u);
  EXPECT_EQ(spans[0], std::pair(0.0, 7.5));
}

TEST(Schedule, PeriodicEdgesAreOnAtOnsetAndOffAtOffset) {
  SignalSchedule schedule;
  schedule.kind = SignalSchedule::Kind::kPeriodic;
  schedule.on_duration = 5.0;
  schedule.off_duration = 5.0;
  schedule.start = 0.0;
  // [0, 5) on, [5, 10) off, [10, 15) on ...
  EXPECT_TRUE(IsActive(schedule, 0.0));
  EXPECT_TRUE(IsActive(schedule, 4.999));
  EXPECT_FALSE(IsActive(schedule, 5.0));
  EXPECT_FALSE(IsActive(schedule, 9.999));
  EXPECT_TRUE(IsActive(schedule, 10.0));
  EXPECT_FALSE(IsActive(schedule, -0.5));
  const auto spans = ActiveIntervals(schedule, 30.0);
  ASSERT_EQ(spans.size(), 3u);
  EXPECT_EQ(spans[0], std::pair(0.0, 5.0));
  EXPECT_EQ(spans[1], std::pair(10.0, 15.0));
  EXPECT_EQ(spans[2], std::pair(20.0, 25.0));
  // Clipped at the end of the run.
  const auto clipped = ActiveIntervals(schedule, 12.0);
  ASSERT_EQ(clipped.size(), 2u);
  EXPECT_EQ(clipped[1], std::pair(10.0, 12.0));
}

TEST(Schedule, PeriodicWithOffsetStartIsSilentBeforeIt) {
  SignalSchedule schedule;
  schedule.kind = SignalSchedule::Kind::kPeriodic;
  schedule.on_duration = 1.0;
  schedule.off_duration = 2.0;
  schedule.start = 0.5;
  EXPECT_FALSE(IsActive(schedule, 0.25));
  EXPECT_TRUE(IsActive(schedule, 0.5));
  EXPECT_FALSE(IsActive(schedule, 1.5));
  EXPECT_TRUE(IsActive(schedule, 3.5));
  const auto spans = ActiveIntervals(schedule, 7.0);
  ASSERT_EQ(spans.size(), 3u);
  EXPECT_EQ(spans[0], std::pair(0.5, 1.5));
  EXPECT_EQ(spans[2], std::pair(6.5, 7.0));
  // A cycle already under way at t = 0 (start < 0) is clipped to begin at 0.
  schedule.start = -0.5;
  const auto early = ActiveIntervals(schedule, 3.0);
  ASSERT_EQ(early.size(), 2u);
  EXPECT_EQ(early[0], std::pair(0.0, 0.5));
  EXPECT_EQ(early[1], std::pair(2.5, 3.0));
  // A start far in the past keeps its phase: -3e9 s is a whole number of
  // 3 s cycles before 0, so onsets fall at 0 and 3.
  schedule.start = -3e9;
  const auto ancient = ActiveIntervals(schedule, 4.0);
  ASSERT_EQ(ancient.size(), 2u);
  EXPECT_EQ(ancient[0], std::pair(0.0, 1.0));
  EXPECT_EQ(ancient[1], std::pair(3.0, 4.0));
  EXPECT_TRUE(IsActive(schedule, 0.5));
  EXPECT_FALSE(IsActive(schedule, 1.5));
}

TEST(Schedule, ActiveIntervalsAgreeWithIsActive) {
  // Sampling IsActive finely must find the same spans (up to the step).
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> len(0.3, 4.0);
  std::uniform_real_distribution<double> shift(-3.0, 3.0);
  constexpr double kStep = 1e-3;
  for (int trial = 0; trial < 30; ++trial) {
    SignalSchedule schedule;
    if (trial % 2 == 0) {
      schedule.kind = SignalSchedule::Kind::kPeriodic;
      schedule.on_duration = len(rng);
      schedule.off_duration = len(rng);
      schedule.start = shift(rng);
    } else {
      schedule.kind = SignalSchedule::Kind::kIntervals;
      double t = shift(rng);
      for (int i = 0; i < 4; ++i) {
        const double b = t + len(rng);
        const double e = b + len(rng);
        schedule.intervals.emplace_back(b, e);
        t = e;
      }
    }
    const double duration = 12.0;
    const auto spans = ActiveIntervals(schedule, duration);
    for (double t = kStep / 2; t < duration; t += kStep) {
      bool inside = false;
      for (const auto& [b, e] : spans) inside = inside || (t >= b && t < e);
      EXPECT_EQ(inside, IsActive(schedule, t)) << "trial " << trial << " t " << t;
      if (inside != IsActive(schedule, t)) break;
    }
  }
}

TEST(Schedule, IntervalsAreHalfOpenAndClipped) {
  SignalSchedule schedule;
  schedule.kind = SignalSchedule::Kind::kIntervals;
  schedule.intervals = {{-1.0, 2.0}, {4.0, 6.0}, {6.0, 8.0}, {20.0, 25.0}};
  EXPECT_TRUE(IsActive(schedule, 0.0));
  EXPECT_FALSE(IsActive(schedule, 2.0));
  EXPECT_TRUE(IsActive(schedule, 4.0));
  EXPECT_TRUE(IsActive(schedule, 6.0));
  EXPECT_FALSE(IsActive(schedule, 8.0));
  const auto spans = ActiveIntervals(schedule, 10.0);
  // [-1, 2) clipped to [0, 2); [4, 6) and [6, 8) touch and merge; [20, 25)
  // lies after the run.
  ASSERT_EQ(spans.size(), 2u);
  EXPECT_EQ(spans[0], std::pair(0.0, 2.0));
  EXPECT_EQ(spans[1], std::pair(4.0, 8.0));
  schedule.intervals.clear();
  EXPECT_FALSE(IsActive(schedule, 1.0));
  EXPECT_TRUE(ActiveIntervals(schedule, 10.0).empty());
}

}  // namespace
}  // namespace rassl::sim
