#include "core/doa/sphere_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "tests/core/random_geometry.h"

namespace rassl {
namespace {

TEST(Icosphere, HasTenFourToTheLevelPlusTwoUnitPointsWithSymmetricNeighbours) {
  for (int level = 0; level <= 4; ++level) {
    const SphereGrid grid = Icosphere(level);
    ASSERT_EQ(grid.size(), 10 * (1 << (2 * level)) + 2) << "level " << level;
    for (int i = 0; i < grid.size(); ++i) {
      EXPECT_NEAR(grid.points[i].norm(), 1.0, 1e-12);
      // Twelve points of degree 5 (the icosahedron's vertices), the rest 6.
      const size_t degree = grid.neighbours[i].size();
      EXPECT_TRUE(degree == 5 || degree == 6) << "point " << i << " degree " << degree;
      for (int j : grid.neighbours[i]) {
        const auto& back = grid.neighbours[j];
        EXPECT_TRUE(std::find(back.begin(), back.end(), i) != back.end()) << i << ", " << j;
      }
    }
  }
}

TEST(Icosphere, EveryDirectionIsNearAGridPoint) {
  // The coarse search relies on 0.6 x the largest neighbour angle covering
  // every direction's distance to its nearest grid point.
  const SphereGrid grid = Icosphere(3);
  const double cover = 0.6 * grid.MaxNeighbourAngle();
  EXPECT_LT(grid.MaxNeighbourAngle() * 180.0 / M_PI, 9.5);
  std::mt19937_64 rng(1);
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::Vector3d d = testing::RandomUnit(rng);
    double nearest = M_PI;
    for (const auto& p : grid.points) {
      nearest = std::min(nearest, std::acos(std::clamp(p.dot(d), -1.0, 1.0)));
    }
    EXPECT_LE(nearest, cover) << "d " << d.transpose();
  }
}

}  // namespace
}  // namespace rassl
