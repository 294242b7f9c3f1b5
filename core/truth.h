// The simulator's ground truth for one frame (rassl.truth/1): where the
// sources were and every noise-free specular path from them to the array.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/pose.h"

namespace rassl {

struct SourceTruth {
  int id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world
  bool active = false;
};

struct PathTruth {
  int source = 0;
  int order = 0;
  double length = 0.0;                  // m, from image-source positions
  std::vector<Eigen::Vector3d> points;  // world: array centre, reflections..., source
  std::vector<std::string> surfaces;    // one per reflection
  Eigen::Vector3d direction_array;      // unit, array frame, toward the arriving sound
  double energy = 0.0;                  // linear
  double delay = 0.0;                   // s, length / speed of sound
  double frequency = 0.0;               // Hz, the source's representative frequency
};

struct TruthFrame {
  int64_t frame = 0;
  double time = 0.0;
  Pose world_T_array;
  std::vector<SourceTruth> sources;
  std::vector<PathTruth> paths;
};

}  // namespace rassl
