// SVD plane fit over a cube of occupied voxels (An et al., ICRA 2018,
// Sec. IV-A, Eq. 6), as the smallest eigenvector of the 3x3 scatter matrix.
#include "core/localize/surface_normals.h"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "core/check.h"

namespace rassl {

std::optional<SurfaceFit> FitSurface(const VoxelGrid& grid, const VoxelKey& center,
                                     int half_width) {
  RASSL_CHECK_GE(half_width, 1);

  // Sums over the occupied voxels, in voxel units relative to the centre
  // voxel (small integers: the scatter is exact before the division).
  int count = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (int dz = -half_width; dz <= half_width; ++dz)
    for (int dy = -half_width; dy <= half_width; ++dy)
      for (int dx = -half_width; dx <= half_width; ++dx) {
        if (!grid.Occupied({center.x + dx, center.y + dy, center.z + dz})) continue;
        const Eigen::Vector3d q(dx, dy, dz);
        ++count;
        sum += q;
        second += q * q.transpose();
      }
  if (count < 3) return std::nullopt;

  // The scatter about the mean: A A^T of Eq. 6.
  const Eigen::Vector3d mean = sum / count;
  const Eigen::Matrix3d scatter = second - count * mean * mean.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter);
  if (solver.info() != Eigen::Success) return std::nullopt;
  const Eigen::Vector3d lambda = solver.eigenvalues();  // ascending

  // Collinear voxels (middle eigenvalue ~ 0) span no plane.
  constexpr double kCollinear = 1e-9;  // voxel^2; exact integers make true zeros tiny
  if (!(lambda[1] > kCollinear)) return std::nullopt;

  SurfaceFit fit;
  fit.normal = solver.eigenvectors().col(0).normalized();
  fit.centroid = grid.CenterOf(center) + mean * grid.resolution();
  fit.count = count;
  fit.planarity = std::max(lambda[0], 0.0) / lambda[1];
  return fit;
}

std::optional<SurfaceFit> FitSurfaceAdaptive(const VoxelGrid& grid, const VoxelKey& center,
                                             int max_half_width, double max_planarity) {
  RASSL_CHECK_GE(max_half_width, 1);
  std::optional<SurfaceFit> fit;
  for (int h = max_half_width; h >= 1; --h) {
    fit = FitSurface(grid, center, h);
    if (fit && fit->planarity <= max_planarity) break;
  }
  return fit;
}

Eigen::Vector3d OrientAgainst(const Eigen::Vector3d& normal, const Eigen::Vector3d& direction) {
  return normal.dot(direction) > 0.0 ? Eigen::Vector3d(-normal) : normal;
}

}  // namespace rassl
