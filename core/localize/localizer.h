// Reflection-aware sound source localization frame by frame (An et al., ICRA
// 2018, Sec. IV): each frame's signals are traced backward through the map
// (core/localize/inverse_ray_tracer.h) and the resulting ray paths move a particle
// filter (core/localize/particle_filter.h) whose particles persist across frames, so
// a moving source is tracked.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/estimate.h"
#include "core/localize/inverse_ray_tracer.h"
#include "core/localize/particle_filter.h"
#include "core/localize/ray_path.h"
#include "core/observation.h"
#include "core/voxel_map.h"

namespace rassl {

struct LocalizerOptions {
  InverseTracerOptions tracer;  // tracer.max_order = 0 is the direct-only baseline
  ParticleFilterOptions filter;

  // Paths of the last K frames (this one included; a silent frame contributes
  // none, so paths from before a silence never mix with new ones) are pooled
  // into one filter update. Measured on 20-frame shoebox sequences (10 seeds, frames
  // 4..19, 4-10 of the lowest-order arrivals per frame, 1-3 degrees of direction
  // noise), mean error for K = 1 / 2 / 3: static source with 6 signals at 3
  // degrees 0.40 / 0.27 / 0.28 m, 4 signals at 1 degree 0.12 / 0.11 / 0.10 m;
  // a source moving at 0.5 m/s, 6 signals at 3 degrees 0.33 / 0.33 / 0.35 m,
  // 10 signals at 2 degrees 0.20 / 0.23 / 0.25 m. K = 2 gains most where frames
  // are sparse and costs little when the source moves.
  int pool_frames = 2;

  // Process noise of the source between filter updates: a random walk of
  // process_noise^2 m^2 per second per axis. Before an update the particles
  // are diffused by N(0, q^2 dt) per axis (dt since the last update); a silent
  // frame reports the last fix with covariance + q^2 dt I.
  double process_noise = 0.5;  // m / sqrt(s)

  uint64_t seed = 0;  // seeds the filter's random numbers

  // Empty if valid, else a message naming the first bad option and its value.
  std::string Validate() const;
};

class Localizer {
 public:
  // `map` must outlive the localizer. Checks (aborts) that the options are
  // valid and the map is not empty.
  Localizer(const VoxelMap& map, const LocalizerOptions& options);

  // Traces the frame's signals, updates the particles and returns the
  // estimate: converged (a fix this frame), tracking (a fix carried from
  // earlier frames, not converged again), no_signal (nothing to localize from
  // and no earlier fix) or diverged (the filter found no consistent point).
  // latency_ms is the wall time spent here. Throws rassl::Error naming the
  // frame if the array lies outside the map's bounds.
  Estimate ProcessFrame(const Observation& observation);

  // The same with ray paths given instead of traced (for tests and tools that
  // trace elsewhere).
  Estimate ProcessPaths(const Observation& observation, std::vector<RayPath> paths);

  const ParticleFilter& filter() const { return filter_; }
  // The last filter run's summary (empty before the first update).
  const std::optional<FilterSummary>& last_summary() const { return last_summary_; }

 private:
  Estimate Update(const Observation& observation, std::vector<RayPath> paths, double start_ms);
  void CheckArrayInsideMap(const Observation& observation) const;

  LocalizerOptions options_;
  Eigen::AlignedBox3d bounds_;
  InverseRayTracer tracer_;
  ParticleFilter filter_;
  std::mt19937_64 rng_;
  std::deque<std::vector<RayPath>> pool_;
  std::optional<double> last_update_time_;  // s
  std::optional<FilterSummary> last_fix_;   // the last converged run
  std::optional<FilterSummary> last_summary_;
};

}  // namespace rassl
