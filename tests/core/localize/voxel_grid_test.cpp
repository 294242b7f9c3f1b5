// Tests of core/voxel_grid: the DDA against OctoMap's castRay on seeded
// random rays in a voxelized box with an occluder, the start-run skipping,
// max_length, leaving the box, and the sparse fallback.
#include "core/localize/voxel_grid.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <iostream>
#include <optional>
#include <random>

#include "core/voxel_map.h"
#include "tests/core/random_geometry.h"

namespace rassl {

// Printed by failing expectations (found by argument-dependent lookup).
inline std::ostream& operator<<(std::ostream& out, const VoxelKey& k) {
  return out << "(" << k.x << ", " << k.y << ", " << k.z << ")";
}

namespace {

constexpr double kRes = 0.1;
// The box's wall layers are the keys 0 and kNx (x), 0 and kNy (y), 0 and kNz (z).
constexpr int kNx = 50, kNy = 40, kNz = 25;

// Two entry parameters this close are a tie on a voxel boundary (the two
// implementations may break it differently).
constexpr double kTieTolerance = 1e-9;

// The six wall planes of a box, filled voxel by voxel, plus an optional
// solid occluder block, and an optional open ceiling.
VoxelMap BoxMap(bool occluder, bool ceiling = true) {
  VoxelMap map(kRes);
  for (int x = 0; x <= kNx; ++x)
    for (int y = 0; y <= kNy; ++y)
      for (int z = 0; z <= kNz; ++z) {
        const bool wall =
            x == 0 || x == kNx || y == 0 || y == kNy || z == 0 || (ceiling && z == kNz);
        const bool block = occluder && x >= 20 && x <= 27 && y >= 15 && y <= 22 && z <= 10;
        if (wall || block) map.Insert({x, y, z});
      }
  return map;
}

octomap::OcTree ToOctree(const VoxelMap& map) {
  octomap::OcTree tree(map.resolution());
  for (const VoxelKey& k : map.occupied())
    tree.updateNode(octomap::OcTreeKey(k.x + 32768, k.y + 32768, k.z + 32768), true);
  return tree;
}

using testing::RandomUnit;

// OctoMap works in float: round the ray to float so that both see the same ray.
struct FloatRay {
  octomap::point3d origin, direction;
  Eigen::Vector3d origin_d, direction_d;
};
FloatRay ToFloat(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  FloatRay ray;
  ray.origin = octomap::point3d(static_cast<float>(o.x()), static_cast<float>(o.y()),
                                static_cast<float>(o.z()));
  ray.direction = octomap::point3d(static_cast<float>(d.x()), static_cast<float>(d.y()),
                                   static_cast<float>(d.z()))
                      .normalized();
  ray.origin_d = Eigen::Vector3d(ray.origin.x(), ray.origin.y(), ray.origin.z());
  ray.direction_d =
      Eigen::Vector3d(ray.direction.x(), ray.direction.y(), ray.direction.z()).normalized();
  return ray;
}

// castRay's answer as a rassl key, or nullopt.
std::optional<VoxelKey> CastRay(const octomap::OcTree& tree, const FloatRay& ray,
                                double max_range) {
  octomap::point3d end;
  if (!tree.castRay(ray.origin, ray.direction, end, /*ignoreUnknownCells=*/true, max_range))
    return std::nullopt;
  const octomap::OcTreeKey k = tree.coordToKey(end);
  return VoxelKey{k[0] - 32768, k[1] - 32768, k[2] - 32768};
}

// The parameter where the ray enters voxel `key` (slab test).
double EntryParameter(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const VoxelKey& key) {
  const Eigen::Vector3d lo = Eigen::Vector3d(key.x, key.y, key.z) * kRes;
  double t_near = -1e300;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) continue;
    const double t1 = (lo[i] - o[i]) / d[i], t2 = (lo[i] + kRes - o[i]) / d[i];
    t_near = std::max(t_near, std::min(t1, t2));
  }
  return t_near;
}

TEST(VoxelGrid, AgreesWithOctomapCastRayFromInside) {
  const VoxelMap map = BoxMap(/*occluder=*/true);
  const VoxelGrid grid(map);
  const octomap::OcTree tree = ToOctree(map);
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> ux(0.1, kNx * kRes), uy(0.1, kNy * kRes),
      uz(0.1, kNz * kRes);
  int rays = 0, ties = 0;  // ties: disagreements, each checked to be a tie
  while (rays < 2000) {
    // A random origin in free space inside the box, a random direction.
    const FloatRay ray = ToFloat({ux(rng), uy(rng), uz(rng)}, RandomUnit(rng));
    if (map.ContainsPoint(ray.origin_d)) continue;
    ++rays;
    const std::optional<VoxelKey> expected = CastRay(tree, ray, -1.0);
    const std::optional<VoxelHit> hit = grid.FirstOccupied(ray.origin_d, ray.direction_d, 100.0);
    // The box is closed: both must hit.
    ASSERT_TRUE(expected.has_value()) << "castRay missed from " << ray.origin_d.transpose();
    ASSERT_TRUE(hit.has_value()) << "DDA missed from " << ray.origin_d.transpose() << " along "
                                 << ray.direction_d.transpose();
    EXPECT_TRUE(map.Contains(hit->key));
    EXPECT_NEAR(hit->t, EntryParameter(ray.origin_d, ray.direction_d, hit->key), 1e-9);
    EXPECT_LT((hit->point - (ray.origin_d + hit->t * ray.direction_d)).norm(), 1e-12);
    if (hit->key == *expected) continue;
    // A disagreement must be a tie: both voxels entered at the same parameter.
    const double t_octomap = EntryParameter(ray.origin_d, ray.direction_d, *expected);
    EXPECT_NEAR(hit->t, t_octomap, kTieTolerance)
        << "ray " << rays << " from " << ray.origin_d.transpose() << " along "
        << ray.direction_d.transpose() << ": DDA " << hit->key << " castRay " << *expected;
    ++ties;
  }
  std::cout << "castRay agreement: " << rays - ties << " of " << rays << " rays, " << ties
            << " disagreements (each must be a tie on a voxel boundary)\n";
}

TEST(VoxelGrid, AgreesWithOctomapCastRayFromOutside) {
  // Rays from outside the box, aimed near its centre or at random: the same
  // entry voxel, or both miss.
  const VoxelMap map = BoxMap(/*occluder=*/false);
  const VoxelGrid grid(map);
  const octomap::OcTree tree = ToOctree(map);
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> jitter(-3.0, 3.0);
  const Eigen::Vector3d centre = grid.bounds().center();
  int hits = 0, misses = 0;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d origin = centre + 8.0 * RandomUnit(rng);
    const Eigen::Vector3d target = centre + Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng));
    const FloatRay ray = ToFloat(origin, (target - origin).normalized());
    const std::optional<VoxelKey> expected = CastRay(tree, ray, 30.0);
    const std::optional<VoxelHit> hit = grid.FirstOccupied(ray.origin_d, ray.direction_d, 30.0);
    ASSERT_EQ(hit.has_value(), expected.has_value()) << "ray " << i;
    if (!hit) {
      ++misses;
      continue;
    }
    ++hits;
    if (hit->key == *expected) continue;
    EXPECT_NEAR(hit->t, EntryParameter(ray.origin_d, ray.direction_d, *expected), kTieTolerance)
        << "ray " << i << ": DDA " << hit->key << " castRay " << *expected;
  }
  EXPECT_GT(hits, 100);
  EXPECT_GT(misses, 10);
}

TEST(VoxelGrid, RayStartingInAWallSkipsItsOwnRun) {
  // From inside the x = 0 wall layer toward +x: the hit is what castRay finds
  // from the first free point, never the wall the ray starts in.
  const VoxelMap map = BoxMap(/*occluder=*/true);
  const VoxelGrid grid(map);
  const octomap::OcTree tree = ToOctree(map);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u01(0.0, 1.0), uy(1.0, 3.0), uz(0.5, 2.0);
  for (int i = 0; i < 300; ++i) {
    Eigen::Vector3d d = RandomUnit(rng);
    d.x() = std::max(std::abs(d.x()), 0.5);
    const FloatRay ray = ToFloat({kRes * u01(rng), uy(rng), uz(rng)}, d.normalized());
    ASSERT_TRUE(map.ContainsPoint(ray.origin_d));
    const std::optional<VoxelHit> hit = grid.FirstOccupied(ray.origin_d, ray.direction_d, 100.0);
    ASSERT_TRUE(hit.has_value());
    EXPECT_GT(hit->key.x, 0) << "ray " << i << " hit its own wall";
    // castRay from just past the wall layer (x = kRes).
    const double s = (kRes - ray.origin_d.x()) / ray.direction_d.x() + 1e-7;
    const FloatRay outside = ToFloat(ray.origin_d + s * ray.direction_d, ray.direction_d);
    const std::optional<VoxelKey> expected = CastRay(tree, outside, -1.0);
    ASSERT_TRUE(expected.has_value());
    if (hit->key != *expected) {
      EXPECT_NEAR(hit->t, EntryParameter(ray.origin_d, ray.direction_d, *expected), 1e-6)
          << "ray " << i << ": DDA " << hit->key << " castRay " << *expected;
    }
  }
}

TEST(VoxelGrid, MaxLengthEndsTheRay) {
  const VoxelGrid grid(BoxMap(/*occluder=*/false));
  std::mt19937_64 rng(8);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d o(2.5, 2.0, 1.25);
    const Eigen::Vector3d d = RandomUnit(rng);
    const std::optional<VoxelHit> hit = grid.FirstOccupied(o, d, 100.0);
    ASSERT_TRUE(hit.has_value());
    EXPECT_FALSE(grid.FirstOccupied(o, d, hit->t - 1e-6).has_value()) << "ray " << i;
    const std::optional<VoxelHit> again = grid.FirstOccupied(o, d, hit->t + 1e-6);
    ASSERT_TRUE(again.has_value());
    EXPECT_EQ(again->key, hit->key);
  }
}

TEST(VoxelGrid, RayLeavingTheBoxEnds) {
  // No ceiling: rays going up leave the map's box and end there.
  const VoxelGrid grid(BoxMap(/*occluder=*/false, /*ceiling=*/false));
  std::mt19937_64 rng(4);
  const Eigen::Vector3d o(2.5, 2.0, 1.25);
  int left = 0;
  for (int i = 0; i < 200; ++i) {
    Eigen::Vector3d d = RandomUnit(rng);
    d.z() = std::abs(d.z()) + 2.0;  // steep enough to pass through the open top
    d.normalize();
    const double top = grid.bounds().max().z();
    const double t_top = (top - o.z()) / d.z();
    const Eigen::Vector3d exit = o + t_top * d;
    if (exit.x() <= kRes || exit.x() >= kNx * kRes || exit.y() <= kRes || exit.y() >= kNy * kRes)
      continue;
    ++left;
    EXPECT_FALSE(grid.FirstOccupied(o, d, 100.0).has_value()) << d.transpose();
    const std::optional<double> t_exit = grid.ExitDistance(o, d);
    ASSERT_TRUE(t_exit.has_value());
    EXPECT_NEAR(*t_exit, t_top, 1e-12);
  }
  EXPECT_GT(left, 100);
  // A ray from outside pointing away never meets the box.
  EXPECT_FALSE(grid.ExitDistance({-1.0, -1.0, -1.0}, Eigen::Vector3d(-1, 0, 0)).has_value());
  EXPECT_FALSE(grid.FirstOccupied({-1.0, -1.0, -1.0}, Eigen::Vector3d(-1, 0, 0), 50.0));
}

TEST(VoxelGrid, SparseFallbackAgreesWithDenseGrid) {
  // One far voxel makes the grid too large for bits: the hash fallback must
  // give the same hits on the same rays.
  const VoxelMap box = BoxMap(/*occluder=*/true);
  VoxelMap far = box;
  far.Insert({3000, 3000, 3000});
  const VoxelGrid dense(box), sparse(far);
  ASSERT_TRUE(dense.dense());
  ASSERT_FALSE(sparse.dense());
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> ux(0.1, kNx * kRes), uy(0.1, kNy * kRes),
      uz(0.1, kNz * kRes);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d o(ux(rng), uy(rng), uz(rng));
    const Eigen::Vector3d d = RandomUnit(rng);
    const std::optional<VoxelHit> a = dense.FirstOccupied(o, d, 100.0);
    const std::optional<VoxelHit> b = sparse.FirstOccupied(o, d, 100.0);
    ASSERT_EQ(a.has_value(), b.has_value());
    if (!a) continue;
    EXPECT_EQ(a->key, b->key) << "ray " << i;
    EXPECT_DOUBLE_EQ(a->t, b->t);
  }
  // And the far voxel is found along an axis ray.
  const std::optional<VoxelHit> hit = sparse.FirstOccupied(
      Eigen::Vector3d(3000.05, 3000.05, 2990.05) * kRes, Eigen::Vector3d::UnitZ(), 10.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->key, (VoxelKey{3000, 3000, 3000}));
}

TEST(VoxelGrid, FaceNormalPointsBackAlongTheRay) {
  const VoxelGrid grid(BoxMap(/*occluder=*/false));
  std::mt19937_64 rng(21);
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d d = RandomUnit(rng);
    const std::optional<VoxelHit> hit = grid.FirstOccupied({2.5, 2.0, 1.25}, d, 100.0);
    ASSERT_TRUE(hit.has_value());
    EXPECT_LT(hit->face_normal.dot(d), 0.0);
    EXPECT_DOUBLE_EQ(std::abs(hit->face_normal[hit->axis]), 1.0);
    // The entry point lies on the voxel's face normal to that axis.
    const double face = (hit->face_normal[hit->axis] > 0 ? 1.0 : 0.0);
    const int k[3] = {hit->key.x, hit->key.y, hit->key.z};
    EXPECT_NEAR(hit->point[hit->axis], (k[hit->axis] + face) * kRes, 1e-9);
  }
}

TEST(VoxelGrid, ReflectedRaySkipsOnlyItsOwnSurface) {
  // A ray reflected off the floor right next to the x = kNx wall, heading
  // into it: with the floor as its surface it hits the wall's voxels instead
  // of tunnelling through the corner and leaving the map.
  const VoxelGrid grid(BoxMap(/*occluder=*/false));
  VoxelGrid::Surface floor;
  floor.point = Eigen::Vector3d(0.0, 0.0, 0.5 * kRes);
  floor.normal = Eigen::Vector3d::UnitZ();
  floor.half_thickness = kRes;
  const Eigen::Vector3d o(kNx * kRes - 0.03, 2.0, 0.5 * kRes);  // in a floor voxel
  const Eigen::Vector3d d = Eigen::Vector3d(1.0, 0.0, 0.6).normalized();
  const std::optional<VoxelHit> hit = grid.FirstOccupied(o, d, 100.0, &floor);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->key.x, kNx) << "expected the x wall, got z " << hit->key.z;
  EXPECT_GE(hit->key.z, 1);
  // Without the surface the whole run (floor corner voxel and wall) is skipped;
  // the run reaches the box's edge, so its last voxel is reported, not nullopt.
  const std::optional<VoxelHit> any = grid.FirstOccupied(o, d, 100.0);
  ASSERT_TRUE(any.has_value());
  EXPECT_EQ(any->key.x, kNx);
}

TEST(VoxelGrid, FreeRayFromAWallIntoTheRoomSkipsTheWall) {
  // A ray leaving a floor voxel straight up skips the floor and hits the ceiling.
  const VoxelGrid grid(BoxMap(/*occluder=*/false));
  const std::optional<VoxelHit> hit =
      grid.FirstOccupied({2.0, 2.0, 0.05}, Eigen::Vector3d::UnitZ(), 100.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->key.z, kNz);
  EXPECT_NEAR(hit->t, kNz * kRes - 0.05, 1e-12);
}

}  // namespace
}  // namespace rassl
