// The result of inverse acoustic ray tracing for one signal (the paper's ray
// path R_n = [r_n^0, r_n^1, ...], Sec. IV-A): straight segments from the array
// outward, each with the energy the inverse model assigns at its start. Where
// the ray met an edge that its direction, within the front end's error, may
// have passed, the path branches (core/localize/inverse_ray_tracer.h): its
// segments are then a tree, each knowing the length travelled to its start,
// and the likelihood takes the signal's best segment over all of them.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace rassl {

struct RaySegment {
  Eigen::Vector3d origin;     // world; the first segment starts at the array centre
  Eigen::Vector3d direction;  // unit, world
  double length = 0.0;        // m; the segment is origin + l * direction, 0 <= l <= length
  double energy = 0.0;        // i_n^k, the energy at the segment's start (paper Eq. 3)
  int order = 0;              // k: reflections before this segment
  double start_length = 0.0;  // m travelled from the array to origin
  int branch = 0;             // 0: the ray as traced; b > 0: the path's b-th branch
};

struct RayPath {
  int signal = 0;  // index of the signal in its observation
  std::vector<RaySegment> segments;
  // The signal's energy over the strongest energy of its frame, in (0, 1]: the
  // robust likelihood weights a signal by it (core/localize/particle_filter.h).
  double relative_energy = 1.0;
  // The front end's angular standard deviation for this signal, degrees, where
  // the observation gives one (`direction_std_deg`); 0: the filter's default.
  double direction_std_deg = 0.0;
  // The signal's arrival time after its frame's first arrival, times the
  // speed of sound (m), where the observation gives a `delay` and the path
  // belongs to the frame being localized; negative: none (see
  // ParticleFilterOptions::delay_std_m).
  double delay_length = -1.0;
};

}  // namespace rassl
