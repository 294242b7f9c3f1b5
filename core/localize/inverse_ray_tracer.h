// Inverse acoustic ray tracing through an occupancy map (An et al., ICRA
// 2018, Sec. IV-A): a ray from the array along each reported direction,
// reflected specularly at occupied voxels with normals fitted by SVD over the
// local occupied voxels, its energy amplified per Eqs. 2 and 3.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "core/air.h"
#include "core/localize/ray_path.h"
#include "core/localize/surface_segmentation.h"
#include "core/observation.h"
#include "core/voxel_map.h"

namespace rassl {

// Where a reflected ray starts.
enum class ReflectionPoint {
  // Where the ray meets the plane fitted through the neighbourhood's mean
  // (falls back to the voxel entry point if that intersection lies outside
  // the cube the plane was fitted to, or behind the ray's origin). The fitted plane passes through
  // the voxel
  // centres of a one-voxel-thick surface, so it is at most half a voxel off
  // the true surface where the entry face is up to a whole voxel in front of
  // it (measured in tests/core/localize/inverse_ray_tracer_test.cpp, walls at random
  // sub-voxel offsets, 756 first reflections away from edges: mean error
  // 0.36 voxel, max 2.7, against 0.69 and 5.4 for the entry point; both grow
  // as 1 / cos(incidence)).
  kFittedPlane,
  // The DDA's entry point on the hit voxel's face.
  kVoxelEntry,
};

struct InverseTracerOptions {
  int max_order = 4;  // reflections per path (0: direct rays only), 0..kMaxOrderCap
  // Stop before a segment whose start energy i^k would exceed the signal's
  // initial energy i^0 by more than this, i^k > i^0 10^(bound/10). The paper
  // stops at an absolute 900 J, which has no meaning for the normalised,
  // relative energies a front end reports, so the bound is relative: 20 dB
  // is far above what 4 reflections at alpha_s = 0.1 (1.8 dB) plus 50 m of
  // air at 8 kHz (5 dB) amplify, so it ends only paths through strongly
  // absorbing walls.
  double energy_bound_db = 20.0;
  double max_length = 50.0;  // m, total length of a path, > 0
  // The SVD neighbourhood is a cube of 2h+1 voxels per side, 1..8, shrunk
  // near edges (below). h = 3 by measurement: on tilted noisy planes
  // (tests/core/localize/surface_normals_test.cpp, jitter 0 / 0.3 voxel) the p95 normal
  // error is 13 / 26 deg for h = 1, 5 / 7 for h = 2, 2 / 4 for h = 3. In the
  // image-source round trip of a 5 x 4 x 2.5 m box (inverse_ray_tracer_test,
  // all 129 paths of order <= 4 for 6 source/array pairs, edges included)
  // the share of paths reaching their source is, for fixed h = 1, 2, 3:
  // 75.6, 61.6, 50.1% (exact walls) and 46.6, 25.5, 31.1% (walls jittered by
  // 0.15 voxel); with the adaptive shrinking: 75.6, 74.9, 74.9% and 46.6,
  // 30.5, 41.9% (since a reflected ray passes through the voxels of the
  // surface it leaves, 2026-12-22: jittered 49.0, 27.0, 32.4% and adaptive
  // 49.0, 32.4, 43.9%; exact walls unchanged). Axis-aligned walls voxelize exactly at any h, which
  // favours h = 1 there; adaptive h = 3 stays within 5 points of it in the box and is 6x more
  // accurate on tilted walls (p95 2.2 deg against 13).
  int normal_half_width = 3;
  // Shrink the cube (down to h = 1) while the fit is not planar: smallest over
  // middle scatter eigenvalue above max_planarity (0 for a plane). Measured
  // (surface_normals_test): tilted planes at h = 3 reach p95 0.05 clean and
  // 0.11 with 0.3 voxel of jitter, so 0.15 keeps their full cube (their
  // normal error is unchanged); two walls meeting give 0.28 at h = 2.
  bool adaptive_normal_width = true;
  double max_planarity = 0.15;
  double surface_absorption =
      0.1;  // alpha_s in [0, 1) at every reflection (the map has no materials)
  AirConditions air;
  bool air_absorption = true;  // amplify by exp(m(f) l) along the ray (Eq. 2)
  ReflectionPoint reflection_point = ReflectionPoint::kFittedPlane;
  // Reflect off the plane of the segmented surface the hit voxel belongs to
  // (core/localize/surface_segmentation.h, segmented once per map), and off the
  // local SVD fit above only where the voxel is in no surface (small or curved
  // objects, strips the segmentation leaves). The local fit follows the voxel
  // jitter of a SLAM-built map; a wall's plane does not.
  bool planar_surfaces = true;
  SegmentationOptions segmentation;
  // Edges a ray may have passed. A direction off by the front end's error
  // turns a ray that passed an obstacle's corner, a partition's end or a
  // doorway's jamb into one that reflects off it, away from the source;
  // behind a corner the arrivals that carry the source pass such edges. So
  // where a ray hits a surface that a ray within its error would pass,
  // going on beyond the surface's plane, the path also branches there along
  // the least such deviation (core/localize/inverse_ray_tracer.cpp explains
  // the test), at most max_edge_branches times per signal (0: the paper's
  // single path). The error is edge_angle_deg, or a signal's own
  // direction_std_deg where that is larger, as a lateral error over the
  // whole length travelled to the hit: the filter's cone, sigma_theta
  // (ParticleFilterOptions::direction_std_deg; the tools set both from
  // --direction-std). Not smaller, since a front end's own spread can leave
  // out its bias: with the audio finder's (the hops' disagreement, >= 1
  // degree) alone the hidden classroom went from 0.32 to 0.77 m (3 seeds).
  // Measured on the standard suite (216 worlds, `paper` front end, `slam`
  // map, order 4; medians around the corner static / moving / intermittent,
  // then all worlds' median and 90th percentile):
  //   0 branches (before)  1.42 / 2.03 / 1.08 m   0.62 (3.06) m
  //   1                    1.07 / 1.21 / 1.03 m   0.57 (2.52) m
  //   3 (this)             1.06 / 1.04 / 0.94 m   0.57 (2.29) m
  //   6                    1.07 / 1.03 / 0.95 m   0.58 (2.29) m
  // and with 3 branches at 2 / 5 degrees: 1.12 / 1.12 / 0.97 m, 0.58 (2.34)
  // m and 1.09 / 1.06 / 1.00 m, 0.58 (2.52) m. On suites drawn with seeds
  // 2019 and 777, 0 -> 3 branches: 0.99 / 2.02 / 1.38 -> 0.80 / 1.09 / 1.10
  // m (all 0.58 -> 0.53 m) and 1.19 / 1.16 / 1.26 -> 0.78 / 0.82 / 0.80 m
  // (0.58 -> 0.52 m). Line of sight costs up to 0.03 m (intermittent, 0.36
  // -> 0.39 m on the standard suite). The variants were measured before the
  // tilted rays' traversal was cut short at the plane (the same test: at 3
  // branches the medians moved by under 0.01 m). Tracing costs 1.6x
  // (bench/inverse_tracer_benchmark.cpp); a frame's latency in `rassl
  // evaluate` on the shipped scenes rose by 5-17% (0.76 -> 0.89 ms at most).
  int max_edge_branches = 3;
  double edge_angle_deg = 3.0;  // [0, kMaxEdgeAngleDeg]; 0: no branches

  static constexpr int kMaxOrderCap = 64;
  static constexpr int kMaxEdgeBranchesCap = 16;
  static constexpr double kMaxEdgeAngleDeg = 20.0;

  // Empty if valid, else a message naming the first bad option and its value.
  std::string Validate() const;
};

// Why a path ended.
enum class TraceStop {
  kMaxOrder,     // max_order reflections done; the last segment ends at the next hit
  kEnergyBound,  // the next segment's energy would exceed the bound
  kLeftMap,      // no hit before the ray left the map's box; the last segment ends there
  kMaxLength,    // max_length reached; the last segment is cut there
  // The reflected ray could not leave the surface it reflected from (its
  // first hit is its own start voxel, at t = 0): a corner where the fitted
  // normal sends it into the other wall. Without this stop it would bounce
  // in place up to max_order times with zero-length segments.
  kTrapped,
};

struct TraceResult {
  RayPath path;
  TraceStop stop = TraceStop::kLeftMap;  // of the ray as traced (branch 0)
  int fallback_normals = 0;              // reflections that used the hit face's axis (no plane fit)
  int branches = 0;                      // edge branches (InverseTracerOptions::max_edge_branches)
};

// Not thread-safe: Trace() fills a cache of fitted normals per voxel (mutable
// state behind a const method). Use one tracer per thread.
class InverseRayTracer {
 public:
  // The map must not be empty and the options must be valid (checked: a
  // broken invariant aborts; validate user options with Validate() first).
  InverseRayTracer(const VoxelMap& map, const InverseTracerOptions& options);
  ~InverseRayTracer();
  InverseRayTracer(InverseRayTracer&&) noexcept;
  InverseRayTracer& operator=(InverseRayTracer&&) noexcept;

  // One ray path from origin_world along direction_world (unit: toward where
  // the sound came from), with the signal's energy and frequency, and its
  // direction's error in degrees for the edge branches (0: edge_angle_deg).
  //
  // Each segment records its origin, direction, length, energy at its start
  // and order. At each hit the normal is the SVD fit of the hit voxel's cube
  // (core/localize/surface_normals.h) oriented against the ray, or the hit face's axis
  // where no plane fits; the next direction is d - 2 (d.n) n; the energy is
  // i^{k+1} = i^k exp(m(f) l) / (1 - alpha_s) (Eqs. 2-3). A ray starting in
  // occupied voxels (an array next to a wall, a reflected ray) skips them
  // (core/localize/voxel_grid.h), and a reflected ray passes through the
  // voxels of the surface it leaves wherever it meets them (a map's holes
  // and second layers; core/localize/inverse_ray_tracer.cpp). The ray's own
  // segments come first, in order, then those of its edge branches, each
  // branch traced on like the ray.
  RayPath Trace(const Eigen::Vector3d& origin_world, const Eigen::Vector3d& direction_world,
                double energy, double frequency, double direction_std_deg = 0.0) const;
  TraceResult TraceWithSummary(const Eigen::Vector3d& origin_world,
                               const Eigen::Vector3d& direction_world, double energy,
                               double frequency, double direction_std_deg = 0.0) const;

  // A ray path per signal of the observation, from the array's pose
  // (direction_world = R(q) direction_array), with the signal's
  // direction_std_deg where it has one.
  std::vector<RayPath> TraceObservation(const Observation& observation) const;

  const InverseTracerOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rassl
