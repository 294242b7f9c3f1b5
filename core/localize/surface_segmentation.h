// Planar surfaces of an occupancy map, segmented once per map by region
// growing on local plane fits (after Rabbani et al., "Segmentation of point
// clouds using smoothness constraint", ISPRS 2006, on voxel centres, with the
// incremental least-squares plane of Poppinga et al., "Fast plane detection
// and polygonalization in noisy 3D range images", IROS 2008). The inverse
// tracer's local (2h+1)^3 fit follows the voxel jitter of a SLAM-like map; a
// ray that reflects off the plane of the whole surface it enters does not.
//
// The method, in order (surface_segmentation.cpp):
//   1. per voxel, the local plane by PCA over its (2h+1)^3 cube (FitSurface of
//      core/localize/surface_normals.h) and its planarity (smallest over
//      middle scatter eigenvalue, 0 on a plane);
//   2. seeds in order of planarity, most planar first, ties by key (x, y, z),
//      so the result does not depend on the map's hash order. A voxel seeds if
//      its planarity is at most max_seed_planarity, or if it falls from h to
//      h + 1 as a thick or noisy wall's does (its spread across the plane is
//      fixed, its spread along it grows with the cube). A voxel near an edge
//      sees two walls at every scale; a region grown from its diagonal normal
//      would be a chamfer along the edge;
//   3. breadth-first growth over 26-neighbours: a voxel joins if its local
//      normal is within max_angle_deg of the region's plane normal and its
//      centre within max_distance_voxels of the plane; the plane is refitted
//      by least squares (SelfAdjointEigenSolver on the scatter) each time the
//      region doubles, and at the end; a region of fewer than min_voxels, or
//      narrower than min_width_voxels, is given up (its voxels may join later
//      regions but seed none);
//   4. passes in key order that give each voxel (members and unassigned
//      voxels alike) the nearest plane, within max_distance_voxels, among its
//      own and its 26-neighbours' regions, until nothing changes: the strips
//      along edges and corners, whose local normals mix two walls, go to the
//      wall they lie on, and walls meeting at an edge split cleanly (a voxel
//      has one surface). Then adjacent regions on one plane are merged (a wall
//      that steps from one voxel layer to the next grows as two), the planes
//      refitted, and the passes run again;
//   5. the planes refitted once more; regions below min_voxels or
//      min_width_voxels dropped.
//
// Measured (bench/surface_segmentation_benchmark.cpp: the classroom with its
// obstacle, 7 x 7 x 3 m at 0.1 m, 19296 voxels; one core of a shared
// machine): 29-50 ms of CPU per segmentation (45-75 ms wall time at a load
// of 3-7 on 2 cores), the local fits about 60% of it; 0.75 MB
// (about 40 bytes per voxel, mostly the voxel-to-surface hash table);
// SurfaceOf 56-95 M lookups/s. The 6 walls and the obstacle's two faces are
// surfaces (98.9% of the voxels); the lectern is not (its faces are 6 and 7
// voxels wide, so no voxel's 5^3 cube sees one face alone, and none seeds).
// Normal error against the mesh, per surface weighted by voxels (mean /
// max): exact map 0.02 / 0.6 deg; slam map model 1.2 / 2.1 deg, which is the
// model's registration error (the map is rotated: without it 0.07 / 0.9
// deg). On the same voxels the tracer's local fits (adaptive h <= 3) err by
// 3.7 deg mean, 18 deg p95 (exact) and 6.7 / 35 deg (slam). Tests
// (tests/core/localize/surface_segmentation_test.cpp): tilted planes and
// rotated rooms within 0.26 deg, noisy rooms within 0.18 deg.
// Not handled: solid walls three voxels thick (h = 2 found 9 surfaces for 6
// walls), and surfaces narrower than min_width_voxels.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/voxel_map.h"

namespace rassl {

struct SegmentationOptions {
  // Local PCA cube of 2h+1 voxels per side, for the per-voxel normals that
  // seed and grow regions, 1..8.
  int normal_half_width = 2;
  // A voxel joins a region if its local normal is within this angle of the
  // region's plane normal, (0, 90) degrees.
  double max_angle_deg = 15.0;
  // ... and its centre lies within this many voxels of the region's plane, > 0.
  double max_distance_voxels = 1.5;
  // Smaller regions are not surfaces (small or curved objects keep the local
  // fit), >= 3.
  int min_voxels = 30;
  // Narrower regions are not surfaces either, >= 0: the width, in voxels, of
  // a strip of voxels with the region's spread along its narrower in-plane
  // axis, sqrt(12 lambda_1 / voxels + 1). Where two walls meet, the local
  // fits see both over about two voxels on each side, and a region grown
  // there is a chamfer a few voxels wide (measured: 50 voxels, 28 deg off
  // both walls, at a convex corner of a noisy rotated L room).
  double min_width_voxels = 5.0;
  // Voxels whose local fit has planarity (smallest over middle scatter
  // eigenvalue, 0 for a plane) at most this seed regions, (0, 1]; so do
  // voxels whose planarity falls from h to h + 1 as a thick wall's does
  // (two layers: 0.125 at h = 2, 0.0625 at h = 3). Measured at h = 2: exact
  // and noisy walls 0 to 0.07, voxels where two walls meet 0.19 to 0.28.
  double max_seed_planarity = 0.1;

  // Empty if valid, else a message naming the first bad option and its value.
  std::string Validate() const;
};

struct PlanarSurface {
  Eigen::Vector3d normal;      // unit, least-squares plane normal (sign: see Segment)
  Eigen::Vector3d centroid;    // world, mean of the inlier voxel centres
  double rms = 0.0;            // m, RMS distance of the inliers' centres to the plane
  int voxels = 0;              // inliers
  Eigen::AlignedBox3d bounds;  // of the inliers' centres, grown by half a voxel
};

struct SegmentationSummary {
  int surfaces = 0;
  int voxels_in_surfaces = 0;
  int voxels = 0;           // occupied voxels of the map
  int unfit_voxels = 0;     // voxels without a local plane (fewer than 3 or collinear neighbours)
  int dropped_regions = 0;  // too small or too narrow (steps 3 and 5)
  int merged_regions = 0;   // regions merged into an adjacent one on the same plane
  int reassign_passes = 0;  // passes of step 4 until no voxel changed surface
  double seconds = 0.0;     // wall time of Segment
  size_t bytes = 0;         // held by the segmentation (estimated for the hash table)

  // One line, e.g. "6 surfaces, 9888 of 9888 voxels (100.0%), 0.034 s, 0.40 MB".
  std::string BriefReport() const;
};

class SurfaceSegmentation {
 public:
  // The planar surfaces of the map's occupied voxels. Deterministic: the same
  // keys give the same surfaces, in any insertion order. Surfaces are sorted
  // by voxels, largest first; each normal's largest component is positive.
  // Options must be valid (checked; validate user options with Validate()).
  // An empty map gives no surfaces.
  static SurfaceSegmentation Segment(const VoxelMap& map, const SegmentationOptions& options = {});

  const std::vector<PlanarSurface>& surfaces() const { return surfaces_; }

  // The surface an occupied voxel belongs to, or nullptr (not in any surface,
  // or not occupied).
  const PlanarSurface* SurfaceOf(const VoxelKey& key) const;

  const SegmentationSummary& summary() const { return summary_; }
  double resolution() const { return resolution_; }

 private:
  explicit SurfaceSegmentation(double resolution) : resolution_(resolution) {}

  double resolution_;
  std::vector<PlanarSurface> surfaces_;
  // Only the voxels in a surface, to their index in surfaces_.
  std::unordered_map<VoxelKey, int32_t, VoxelKeyHash> surface_of_;
  SegmentationSummary summary_;
};

}  // namespace rassl
