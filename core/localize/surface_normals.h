// Surface normals of an occupancy map by the paper's SVD plane fit (An et al.,
// ICRA 2018, Sec. IV-A, Eq. 6, "min_formula_SVD"): the occupied voxels in a
// cube of (2h+1)^3 voxels around the hit voxel, centred at their mean; the
// normal is the singular vector of the smallest singular value.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "core/localize/voxel_grid.h"
#include "core/voxel_map.h"

namespace rassl {

struct SurfaceFit {
  Eigen::Vector3d normal;    // unit; its sign is arbitrary (see OrientAgainst)
  Eigen::Vector3d centroid;  // world: the mean of the occupied voxel centres
  int count = 0;             // occupied voxels in the cube
  // Smallest over middle eigenvalue of the scatter: 0 for voxels on one
  // plane, near 1 where no plane fits (a corner, a blob).
  double planarity = 0.0;
};

// The plane fitted to the occupied voxels of the cube of half-width
// half_width (>= 1) around `center`, or nullopt if fewer than 3 voxels are
// occupied or they lie on one line (no unique plane). The caller falls back
// to another normal then (the inverse tracer uses the hit face's axis).
//
// Eq. 6 minimises |A^T n| over unit n, A holding the centred voxel positions
// as columns; with A = U S V^T that is U's column of the smallest singular
// value. The same vector is the eigenvector of the smallest eigenvalue of
// the 3x3 scatter A A^T = U S^2 U^T, computed here with Eigen's
// SelfAdjointEigenSolver (iterative, not the closed-form computeDirect, which
// loses accuracy for nearly equal eigenvalues).
std::optional<SurfaceFit> FitSurface(const VoxelGrid& grid, const VoxelKey& center, int half_width);

// The fit over the largest cube, h = max_half_width down to 1, whose voxels
// are planar (planarity <= max_planarity); the h = 1 fit if none is. Near an
// edge or corner a large cube takes in the other wall, a smaller one less.
std::optional<SurfaceFit> FitSurfaceAdaptive(const VoxelGrid& grid, const VoxelKey& center,
                                             int max_half_width, double max_planarity);

// The normal flipped, if needed, to point against `direction` (n . d <= 0).
Eigen::Vector3d OrientAgainst(const Eigen::Vector3d& normal, const Eigen::Vector3d& direction);

}  // namespace rassl
