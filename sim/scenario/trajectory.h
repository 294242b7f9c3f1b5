// Motion and signal timing of a scenario: where a source or the array is at
// time t, and when a source sounds. Positions are piecewise linear between
// timed waypoints and held constant before the first and after the last;
// orientations are slerped between waypoints.
#pragma once

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "core/pose.h"
#include "sim/scenario/scenario.h"

namespace rassl::sim {

// The position at time t (s) on a trajectory with increasing waypoint times.
// Requires at least one waypoint.
Eigen::Vector3d PositionAt(const std::vector<Waypoint>& trajectory, double t);

// The pose at time t: position linear, orientation by spherical linear
// interpolation along the shorter arc; the result's quaternion has unit norm.
Pose PoseAt(const std::vector<PoseWaypoint>& trajectory, double t);

// True when the source sounds at time t. Periodic: sounding on
// [start + k (on + off), start + k (on + off) + on) for k >= 0, silent before
// start. Intervals: sounding on each [begin, end).
bool IsActive(const SignalSchedule& schedule, double t);

// The sounding spans [begin, end) that overlap [0, duration), clipped to it,
// in increasing time, merged where they touch or overlap. Each begin is an
// onset except one at 0 of a source that sounds from the start.
std::vector<std::pair<double, double>> ActiveIntervals(const SignalSchedule& schedule,
                                                       double duration);

}  // namespace rassl::sim
