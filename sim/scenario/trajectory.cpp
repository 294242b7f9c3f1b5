// Piecewise-linear trajectories, slerped orientations and signal schedules
// (the scenario's timing, issue 2 section 2).
#include "sim/scenario/trajectory.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/check.h"

namespace rassl::sim {
namespace {

// The index i of the segment [i, i + 1] that holds t, and the fraction of
// the way along it, for a sequence of n >= 2 increasing times.
template <typename TimeOf>
std::pair<size_t, double> Locate(size_t n, const TimeOf& time_of, double t) {
  size_t hi = 1;
  while (hi + 1 < n && time_of(hi) < t) ++hi;
  const double t0 = time_of(hi - 1);
  const double t1 = time_of(hi);
  RASSL_CHECK_MSG(t1 > t0, "waypoint times not increasing: " << t0 << ", " << t1);
  return {hi - 1, std::clamp((t - t0) / (t1 - t0), 0.0, 1.0)};
}

// (1 - s) a + s b, exactly a where a == b: rounding would otherwise move a
// position held still between two waypoints by an ulp, and frames at one
// position share their image sources and paths (sim/simulator.cpp).
Eigen::Vector3d Lerp(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double s) {
  return a == b ? a : Eigen::Vector3d((1.0 - s) * a + s * b);
}

}  // namespace

Eigen::Vector3d PositionAt(const std::vector<Waypoint>& trajectory, double t) {
  RASSL_CHECK(!trajectory.empty());
  RASSL_CHECK_MSG(std::isfinite(t), "t = " << t);
  // Held constant outside the waypoints' time span.
  if (trajectory.size() == 1 || t <= trajectory.front().time) return trajectory.front().position;
  if (t >= trajectory.back().time) return trajectory.back().position;
  const auto [i, s] = Locate(
      trajectory.size(), [&](size_t k) { return trajectory[k].time; }, t);
  return Lerp(trajectory[i].position, trajectory[i + 1].position, s);
}

Pose PoseAt(const std::vector<PoseWaypoint>& trajectory, double t) {
  RASSL_CHECK(!trajectory.empty());
  RASSL_CHECK_MSG(std::isfinite(t), "t = " << t);
  // Held constant outside the waypoints' time span.
  if (trajectory.size() == 1 || t <= trajectory.front().time) return trajectory.front().pose;
  if (t >= trajectory.back().time) return trajectory.back().pose;
  const auto [i, s] = Locate(
      trajectory.size(), [&](size_t k) { return trajectory[k].time; }, t);
  const Pose& a = trajectory[i].pose;
  const Pose& b = trajectory[i + 1].pose;
  // Eigen's slerp takes the shorter arc (it flips the sign of b when the
  // dot product is negative); renormalise against rounding.
  Pose pose;
  pose.position = Lerp(a.position, b.position, s);
  pose.orientation = a.orientation.slerp(s, b.orientation).normalized();
  return pose;
}

bool IsActive(const SignalSchedule& schedule, double t) {
  switch (schedule.kind) {
    case SignalSchedule::Kind::kContinuous:
      return true;
    case SignalSchedule::Kind::kPeriodic: {
      RASSL_CHECK_GT(schedule.on_duration, 0.0);
      RASSL_CHECK_GE(schedule.off_duration, 0.0);
      if (t < schedule.start) return false;
      // Phase within the current on/off cycle.
      const double period = schedule.on_duration + schedule.off_duration;
      const double phase = std::fmod(t - schedule.start, period);
      return phase < schedule.on_duration;
    }
    case SignalSchedule::Kind::kIntervals:
      return std::any_of(schedule.intervals.begin(), schedule.intervals.end(),
                         [t](const auto& span) { return t >= span.first && t < span.second; });
  }
  return false;
}

std::vector<std::pair<double, double>> ActiveIntervals(const SignalSchedule& schedule,
                                                       double duration) {
  RASSL_CHECK_MSG(std::isfinite(duration) && duration > 0.0, "duration = " << duration);
  // The raw sounding spans, unclipped.
  std::vector<std::pair<double, double>> spans;
  switch (schedule.kind) {
    case SignalSchedule::Kind::kContinuous:
      spans.emplace_back(0.0, duration);
      break;
    case SignalSchedule::Kind::kPeriodic: {
      RASSL_CHECK_GT(schedule.on_duration, 0.0);
      RASSL_CHECK_GE(schedule.off_duration, 0.0);
      const double period = schedule.on_duration + schedule.off_duration;
      // The first onset to look at: START itself, or for a start before 0 the
      // last onset at or before 0 (fmod is exact, so even a start far in the
      // past lands on the right phase), so a cycle under way at 0 counts.
      const double first =
          schedule.start >= 0.0 ? schedule.start : -std::fmod(-schedule.start, period);
      for (double k = 0.0;; k += 1.0) {
        const double begin = first + k * period;
        if (begin >= duration) break;
        spans.emplace_back(begin, begin + schedule.on_duration);
      }
      break;
    }
    case SignalSchedule::Kind::kIntervals:
      spans = schedule.intervals;
      std::sort(spans.begin(), spans.end());
      break;
  }
  // Clip to [0, duration) and merge spans that touch or overlap.
  std::vector<std::pair<double, double>> merged;
  for (auto [begin, end] : spans) {
    begin = std::max(begin, 0.0);
    end = std::min(end, duration);
    if (end <= begin) continue;
    if (!merged.empty() && begin <= merged.back().second) {
      merged.back().second = std::max(merged.back().second, end);
    } else {
      merged.emplace_back(begin, end);
    }
  }
  return merged;
}

}  // namespace rassl::sim
