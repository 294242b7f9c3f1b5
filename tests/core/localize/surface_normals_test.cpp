// Tests of core/surface_normals: SVD normals of noisy voxelized planes of
// random orientation are within stated angles of the true normal, for cube
// half-widths h = 1, 2, 3 (the numbers printed are the measurement that
// chose InverseTracerOptions::normal_half_width); degenerate neighbourhoods
// give nullopt; orientation against the ray.
#include "core/localize/surface_normals.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <numbers>
#include <random>
#include <vector>

#include "core/localize/inverse_ray_tracer.h"
#include "core/localize/voxel_grid.h"
#include "core/voxel_map.h"
#include "tests/core/random_geometry.h"

namespace rassl {
namespace {

constexpr double kRes = 0.1;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

using testing::RandomUnit;

// The voxels of a plane through `point` with normal `n`: points sampled on a
// disc of `radius` every 0.2 voxel, each moved along n by N(0, jitter) (in
// voxels), then voxelized. The voxel of `point` itself is included.
VoxelMap NoisyPlane(const Eigen::Vector3d& point, const Eigen::Vector3d& n, double radius,
                    double jitter, std::mt19937_64& rng) {
  VoxelMap map(kRes);
  const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
  std::normal_distribution<double> noise(0.0, jitter * kRes);
  const double step = 0.2 * kRes;
  for (double a = -radius; a <= radius; a += step)
    for (double b = -radius; b <= radius; b += step) {
      if (a * a + b * b > radius * radius) continue;
      const double offset = jitter > 0.0 ? noise(rng) : 0.0;
      map.Insert(map.KeyOf(point + a * u + b * v + offset * n));
    }
  map.Insert(map.KeyOf(point));
  return map;
}

struct ErrorStats {
  double mean_deg = 0.0, p95_deg = 0.0, max_deg = 0.0;
  double p95_planarity = 0.0;  // of the fits (InverseTracerOptions::max_planarity)
  int failed = 0;              // nullopt fits
};

// The angle error of FitSurface at the plane's centre voxel over seeded trials.
ErrorStats MeasurePlaneError(int half_width, double jitter, int trials, uint64_t seed,
                             double adaptive_planarity = 0.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<double> errors, planarity;
  ErrorStats stats;
  for (int trial = 0; trial < trials; ++trial) {
    const Eigen::Vector3d n = RandomUnit(rng);
    const Eigen::Vector3d point = Eigen::Vector3d(u(rng), u(rng), u(rng)) * kRes;
    const double radius = (half_width + 3) * kRes;
    const VoxelMap map = NoisyPlane(point, n, radius, jitter, rng);
    const VoxelGrid grid(map);
    const std::optional<SurfaceFit> fit =
        adaptive_planarity > 0.0
            ? FitSurfaceAdaptive(grid, map.KeyOf(point), half_width, adaptive_planarity)
            : FitSurface(grid, map.KeyOf(point), half_width);
    if (!fit) {
      ++stats.failed;
      continue;
    }
    planarity.push_back(fit->planarity);
    errors.push_back(std::acos(std::min(1.0, std::abs(fit->normal.dot(n)))) * kRadToDeg);
  }
  std::sort(errors.begin(), errors.end());
  std::sort(planarity.begin(), planarity.end());
  stats.p95_planarity = planarity[static_cast<size_t>(0.95 * (planarity.size() - 1))];
  for (const double e : errors) stats.mean_deg += e / errors.size();
  stats.p95_deg = errors[static_cast<size_t>(0.95 * (errors.size() - 1))];
  stats.max_deg = errors.back();
  return stats;
}

TEST(SurfaceNormals, NoisyVoxelizedPlaneNormalsWithinStatedAngles) {
  // Bounds on the 95th-percentile error, in degrees, per (h, jitter): the
  // measured values (printed) plus about 30% margin. h = 1 sees only 3x3x3
  // voxels, so voxelization steps alone tilt it by several degrees.
  struct Case {
    int h;
    double jitter;  // voxels, standard deviation along the normal
    double p95_bound_deg;
  };
  // Measured p95 (400 planes, seed 1234): h=1 13.1/25.5, h=2 4.9/7.4,
  // h=3 2.2/3.6 degrees for jitter 0/0.3 voxel.
  const Case cases[] = {{1, 0.0, 17.0}, {2, 0.0, 6.5},  {3, 0.0, 3.0},
                        {1, 0.3, 33.0}, {2, 0.3, 10.0}, {3, 0.3, 5.0}};
  for (const Case& c : cases) {
    const ErrorStats s = MeasurePlaneError(c.h, c.jitter, 400, 1234);
    std::cout << "h = " << c.h << ", jitter " << c.jitter << " voxel: mean " << s.mean_deg
              << " deg, p95 " << s.p95_deg << " deg, max " << s.max_deg << " deg, planarity p95 "
              << s.p95_planarity << ", " << s.failed << " fits failed\n";
    EXPECT_EQ(s.failed, 0) << "h " << c.h;
    EXPECT_LT(s.p95_deg, c.p95_bound_deg) << "h " << c.h << " jitter " << c.jitter;
  }
}

TEST(SurfaceNormals, AdaptiveCubeKeepsItsSizeOnNoisyTiltedPlanes) {
  // With the tracer's default planarity limit, h = 3 shrinks rarely on a
  // tilted noisy plane, so its accuracy stays near the fixed h = 3 (bounds:
  // measured p95, printed, plus ~30%).
  const double limit = InverseTracerOptions{}.max_planarity;
  for (const double jitter : {0.0, 0.15, 0.3}) {
    const ErrorStats s = MeasurePlaneError(3, jitter, 400, 1234, limit);
    std::cout << "adaptive h <= 3 (planarity <= " << limit << "), jitter " << jitter
              << " voxel: mean " << s.mean_deg << " deg, p95 " << s.p95_deg << " deg, max "
              << s.max_deg << " deg\n";
    EXPECT_LT(s.p95_deg, jitter < 0.2 ? 4.0 : 6.0) << "jitter " << jitter;
  }
}

TEST(SurfaceNormals, AxisAlignedPlaneIsExact) {
  // A flat layer of voxels: the normal is the axis, the centroid on the layer.
  VoxelMap map(kRes);
  for (int x = -5; x <= 5; ++x)
    for (int y = -5; y <= 5; ++y) map.Insert({x, y, 7});
  const VoxelGrid grid(map);
  for (int h = 1; h <= 3; ++h) {
    const std::optional<SurfaceFit> fit = FitSurface(grid, {1, -2, 7}, h);
    ASSERT_TRUE(fit.has_value());
    EXPECT_NEAR(std::abs(fit->normal.z()), 1.0, 1e-12);
    EXPECT_NEAR(fit->centroid.z(), 7.5 * kRes, 1e-12);
    EXPECT_EQ(fit->count, (2 * h + 1) * (2 * h + 1));
    EXPECT_NEAR(fit->planarity, 0.0, 1e-12);
  }
}

TEST(SurfaceNormals, DegenerateNeighbourhoodsGiveNoNormal) {
  // Two voxels; a line of voxels; a lone voxel.
  VoxelMap pair(kRes), line(kRes), lone(kRes);
  pair.Insert({0, 0, 0});
  pair.Insert({1, 0, 0});
  for (int i = -4; i <= 4; ++i) line.Insert({i, i, -i});
  lone.Insert({3, 3, 3});
  EXPECT_FALSE(FitSurface(VoxelGrid(pair), {0, 0, 0}, 2).has_value());
  EXPECT_FALSE(FitSurface(VoxelGrid(line), {0, 0, 0}, 2).has_value());
  EXPECT_FALSE(FitSurface(VoxelGrid(lone), {3, 3, 3}, 3).has_value());
}

TEST(SurfaceNormals, CornerIsLessPlanarThanAWall) {
  // Where two walls meet, the planarity measure says the fit is poor.
  VoxelMap map(kRes);
  for (int a = -6; a <= 6; ++a)
    for (int b = 0; b <= 6; ++b) {
      map.Insert({a, b, 0});
      map.Insert({a, 0, b});
    }
  const VoxelGrid grid(map);
  const std::optional<SurfaceFit> corner = FitSurface(grid, {0, 0, 0}, 2);
  const std::optional<SurfaceFit> wall = FitSurface(grid, {0, 4, 0}, 2);
  ASSERT_TRUE(corner && wall);
  std::cout << "planarity: corner " << corner->planarity << ", wall " << wall->planarity << "\n";
  EXPECT_GT(corner->planarity, 0.1);
  EXPECT_LT(wall->planarity, 1e-12);
}

TEST(SurfaceNormals, OrientAgainstPointsTowardTheRay) {
  std::mt19937_64 rng(3);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d n = RandomUnit(rng), d = RandomUnit(rng);
    const Eigen::Vector3d o = OrientAgainst(n, d);
    EXPECT_LE(o.dot(d), 0.0);
    EXPECT_NEAR(std::abs(o.dot(n)), 1.0, 1e-15);
  }
}

}  // namespace
}  // namespace rassl
