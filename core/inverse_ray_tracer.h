// Inverse acoustic ray tracing through an occupancy map (An et al., ICRA
// 2018, Sec. IV-A): a ray from the array along each reported direction,
// reflected specularly at occupied voxels with normals fitted by SVD over the
// local occupied voxels, its energy amplified per Eqs. 2 and 3.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "core/air.h"
#include "core/observation.h"
#include "core/ray_path.h"
#include "core/voxel_map.h"

namespace rassl {

struct InverseTracerOptions {
  int max_order = 4;                // reflections per path (0: direct rays only)
  double energy_bound_db = 20.0;    // stop once the energy exceeds the signal's initial energy by this
  double max_length = 50.0;         // m, total length of a path
  int normal_half_width = 2;        // the SVD neighbourhood is a cube of 2*h+1 voxels per side
  double surface_absorption = 0.1;  // alpha_s assumed at every reflection (the map has no materials)
  AirConditions air;
  bool air_absorption = true;       // amplify by exp(m(f) l) along the ray (Eq. 2)

  // Empty if valid, else a message naming the first bad option and its value.
  std::string Validate() const;
};

class InverseRayTracer {
 public:
  InverseRayTracer(const VoxelMap& map, const InverseTracerOptions& options);
  ~InverseRayTracer();
  InverseRayTracer(InverseRayTracer&&) noexcept;
  InverseRayTracer& operator=(InverseRayTracer&&) noexcept;

  // One ray path from origin_world along direction_world (unit: toward where
  // the sound came from), with the signal's energy and frequency.
  RayPath Trace(const Eigen::Vector3d& origin_world, const Eigen::Vector3d& direction_world,
                double energy, double frequency) const;

  // A ray path per signal of the observation, from the array's pose.
  std::vector<RayPath> TraceObservation(const Observation& observation) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rassl
