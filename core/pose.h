// A rigid pose world_T_array: the microphone array's frame expressed in the
// world (map) frame. A point p_array maps to R(q) p_array + position.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rassl {

struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // normalised

  Eigen::Vector3d PointToWorld(const Eigen::Vector3d& p_array) const {
    return orientation * p_array + position;
  }
  Eigen::Vector3d PointToArray(const Eigen::Vector3d& p_world) const {
    return orientation.conjugate() * (p_world - position);
  }
  Eigen::Vector3d DirectionToWorld(const Eigen::Vector3d& d_array) const {
    return orientation * d_array;
  }
  Eigen::Vector3d DirectionToArray(const Eigen::Vector3d& d_world) const {
    return orientation.conjugate() * d_world;
  }
};

}  // namespace rassl
