// What a direction-of-arrival front end reports for one frame
// (rassl.observation/1 in shared/spec/interfaces.md).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/pose.h"

namespace rassl {

struct Signal {
  Eigen::Vector3d direction_array;  // unit, from the array centre toward the sound
  double energy = 0.0;              // linear, relative units, > 0
  double frequency = 0.0;           // representative frequency, Hz, > 0
  // Optional (interfaces.md): the arrival time after the frame's earliest
  // reported arrival, s (>= 0), and the front end's angular standard
  // deviation for this direction, degrees (> 0).
  std::optional<double> delay = std::nullopt;
  std::optional<double> direction_std_deg = std::nullopt;
};

struct Observation {
  int64_t frame = 0;
  double time = 0.0;  // s
  Pose world_T_array;
  std::vector<Signal> signals;  // empty: a silent frame
};

}  // namespace rassl
