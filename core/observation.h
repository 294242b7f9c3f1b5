// What a direction-of-arrival front end reports for one frame
// (rassl.observation/1 in shared/spec/interfaces.md).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/pose.h"

namespace rassl {

struct Signal {
  Eigen::Vector3d direction_array;  // unit, from the array centre toward the sound
  double energy = 0.0;              // linear, relative units, > 0
  double frequency = 0.0;           // representative frequency, Hz, > 0
};

struct Observation {
  int64_t frame = 0;
  double time = 0.0;  // s
  Pose world_T_array;
  std::vector<Signal> signals;  // empty: a silent frame
};

}  // namespace rassl
