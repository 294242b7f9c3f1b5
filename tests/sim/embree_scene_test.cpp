// EmbreeScene: watertightness (rays from inside closed rooms always hit), hit
// geometry, segment occlusion, and the ray checks before Embree.
#include "sim/acoustics/embree_scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <string>

#include "sim/mesh/mesh.h"
#include "sim/mesh/mesh_builders.h"

namespace rassl::sim {
namespace {

constexpr int kRaysPerRoom = 10000;
// Embree works in float: hit distances in a room of a few metres are good to
// about 1e-6 relative; 1e-4 m leaves a wide margin and is still far below any
// feature size of the test rooms.
constexpr double kHitTolerance = 1e-4;

using InsideTest = std::function<bool(const Eigen::Vector3d&)>;

// A random unit vector, uniform on the sphere.
Eigen::Vector3d RandomDirection(std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Vector3d d;
  do {
    d = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
  } while (d.norm() < 1e-6);
  return d.normalized();
}

// A uniform point of `box` for which `inside` holds (rejection sampling).
Eigen::Vector3d RandomPointIn(const Eigen::AlignedBox3d& box, const InsideTest& inside,
                              std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (;;) {
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) {
      p[k] = box.min()[k] + unit(rng) * (box.max()[k] - box.min()[k]);
    }
    if (inside(p)) return p;
  }
}

// The distance from p to the plane of the mesh triangle t.
double DistanceToTrianglePlane(const TriangleMesh& mesh, int t, const Eigen::Vector3d& p) {
  const Eigen::Vector3i& tri = mesh.triangles[t];
  const Eigen::Vector3d& a = mesh.vertices[tri[0]];
  const Eigen::Vector3d n =
      (mesh.vertices[tri[1]] - a).cross(mesh.vertices[tri[2]] - a).normalized();
  return std::abs(n.dot(p - a));
}

// Casts kRaysPerRoom random rays from random interior points and returns how
// many escaped; every hit must lie on the plane of the triangle it reports.
int CountEscapes(const TriangleMesh& mesh, const InsideTest& inside, uint64_t seed,
                 const std::string& room) {
  const EmbreeScene scene(mesh);
  std::mt19937_64 rng(seed);
  int misses = 0;
  for (int i = 0; i < kRaysPerRoom; ++i) {
    const Eigen::Vector3d origin = RandomPointIn(mesh.Bounds(), inside, rng);
    const Eigen::Vector3d direction = RandomDirection(rng);
    const std::optional<EmbreeScene::Hit> hit =
        scene.ClosestHit(origin, direction, 0.0, std::numeric_limits<double>::infinity());
    if (!hit) {
      ++misses;
      continue;
    }
    EXPECT_TRUE(hit->triangle >= 0 && hit->triangle < static_cast<int>(mesh.triangles.size()))
        << room << ": triangle " << hit->triangle;
    if (hit->triangle < 0 || hit->triangle >= static_cast<int>(mesh.triangles.size())) continue;
    const Eigen::Vector3d point = origin + hit->t * direction;
    EXPECT_LT(DistanceToTrianglePlane(mesh, hit->triangle, point), kHitTolerance)
        << room << ": ray " << i << " from " << origin.transpose() << " along "
        << direction.transpose() << " hit triangle " << hit->triangle << " at t " << hit->t;
  }
  return misses;
}

TriangleMesh LRoom() {
  const std::vector<Eigen::Vector2d> polygon = {{0, 0}, {8, 0}, {8, 4}, {4, 4}, {4, 8}, {0, 8}};
  return MakeExtrudedPolygon(polygon, 0.0, 3.0, "floor", "ceiling", {"wall"}, Facing::kInward);
}

bool Anywhere(const Eigen::Vector3d&) { return true; }

TEST(EmbreeScene, RaysFromInsideABoxAllHit) {
  const TriangleMesh box = MakeBox({0, 0, 0}, {6, 5, 3}, kRoomSideNames, Facing::kInward);
  EXPECT_EQ(CountEscapes(box, Anywhere, 11, "box"), 0);
}

TEST(EmbreeScene, RaysFromInsideAnLRoomAllHit) {
  const InsideTest in_l = [](const Eigen::Vector3d& p) { return p.x() < 4 || p.y() < 4; };
  EXPECT_EQ(CountEscapes(LRoom(), in_l, 12, "L room"), 0);
}

TEST(EmbreeScene, RaysFromInsideABoxWithAnOccluderAllHit) {
  TriangleMesh room = MakeBox({0, 0, 0}, {6, 5, 3}, kRoomSideNames, Facing::kInward);
  const Eigen::AlignedBox3d occluder(Eigen::Vector3d(2, 2, 0.5), Eigen::Vector3d(3, 3.5, 1.5));
  AppendMesh(room, MakeBox(occluder.min(), occluder.max(), "occluder", Facing::kOutward));
  const InsideTest in_air = [&](const Eigen::Vector3d& p) { return !occluder.contains(p); };
  EXPECT_EQ(CountEscapes(room, in_air, 13, "box with occluder"), 0);
}

TEST(EmbreeScene, ABoxMissingATriangleLeaks) {
  // The watertightness count can fail: half a wall gone lets rays out.
  TriangleMesh box = MakeBox({0, 0, 0}, {6, 5, 3}, kRoomSideNames, Facing::kInward);
  box.triangles.pop_back();
  box.triangle_surfaces.pop_back();
  EXPECT_GT(CountEscapes(box, Anywhere, 16, "leaky box"), 0);
}

TEST(EmbreeScene, ClosestHitIsTheWallAhead) {
  const TriangleMesh box = MakeBox({0, 0, 0}, {6, 5, 3}, kRoomSideNames, Facing::kInward);
  const EmbreeScene scene(box);
  std::mt19937_64 rng(14);
  std::uniform_real_distribution<double> unit(0.1, 0.9);
  for (int i = 0; i < 200; ++i) {
    // Along +x from a random interior point: the east wall at distance 6 - x.
    const Eigen::Vector3d origin(6 * unit(rng), 5 * unit(rng), 3 * unit(rng));
    const std::optional<EmbreeScene::Hit> hit =
        scene.ClosestHit(origin, Eigen::Vector3d::UnitX(), 0.0, 100.0);
    ASSERT_TRUE(hit.has_value()) << origin.transpose();
    EXPECT_EQ(box.surface_names[box.triangle_surfaces[hit->triangle]], "wall_east")
        << origin.transpose();
    EXPECT_NEAR(hit->t, 6.0 - origin.x(), kHitTolerance) << origin.transpose();
    // Direction need not be unit: t is in its units.
    const std::optional<EmbreeScene::Hit> scaled =
        scene.ClosestHit(origin, 2.0 * Eigen::Vector3d::UnitX(), 0.0, 100.0);
    ASSERT_TRUE(scaled.has_value());
    EXPECT_NEAR(scaled->t, (6.0 - origin.x()) / 2.0, kHitTolerance);
    // An interval that stops short of the wall finds nothing.
    EXPECT_FALSE(scene.ClosestHit(origin, Eigen::Vector3d::UnitX(), 0.0, 0.9 * (6 - origin.x())));
  }
}

TEST(EmbreeScene, SegmentsInsideAConvexRoomAreUnoccludedAndLeavingIsOccluded) {
  const TriangleMesh box = MakeBox({0, 0, 0}, {6, 5, 3}, kRoomSideNames, Facing::kInward);
  const EmbreeScene scene(box);
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> unit(0.05, 0.95);
  const auto interior = [&] {
    return Eigen::Vector3d(6 * unit(rng), 5 * unit(rng), 3 * unit(rng));
  };
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d a = interior();
    const Eigen::Vector3d b = interior();
    EXPECT_FALSE(scene.Occluded(a, b, 1e-6)) << a.transpose() << " to " << b.transpose();
    const Eigen::Vector3d outside = a + Eigen::Vector3d(0, 0, 10);
    EXPECT_TRUE(scene.Occluded(a, outside, 1e-6)) << a.transpose();
  }
  // A segment ending on a wall is not occluded by that wall (epsilon at its ends).
  EXPECT_FALSE(scene.Occluded({3, 2.5, 1.5}, {6, 2.5, 1.5}, 1e-4));
}

TEST(EmbreeScene, OccluderBlocksTheSegmentsThroughIt) {
  TriangleMesh room = MakeBox({0, 0, 0}, {6, 5, 3}, kRoomSideNames, Facing::kInward);
  AppendMesh(room, MakeBox({2, 2, 0.5}, {3, 3, 1.5}, "occluder", Facing::kOutward));
  const EmbreeScene scene(room);
  EXPECT_TRUE(scene.Occluded({1, 2.5, 1}, {4, 2.5, 1}, 1e-6));
  EXPECT_FALSE(scene.Occluded({1, 2.5, 2}, {4, 2.5, 2}, 1e-6));
}

TEST(EmbreeSceneDeathTest, NonFiniteOrZeroRaysAbortBeforeEmbree) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const TriangleMesh box = MakeBox({0, 0, 0}, {6, 5, 3}, kRoomSideNames, Facing::kInward);
  const EmbreeScene scene(box);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_DEATH(scene.ClosestHit({nan, 1, 1}, {1, 0, 0}, 0, 10), "ray origin");
  EXPECT_DEATH(scene.ClosestHit({1, 1, 1}, {1, nan, 0}, 0, 10), "ray direction");
  EXPECT_DEATH(scene.ClosestHit({1, 1, 1}, {0, 0, 0}, 0, 10), "zero ray direction");
  EXPECT_DEATH(scene.Occluded({1, 1, 1}, {nan, 1, 1}, 1e-6), "segment");
}

TEST(EmbreeSceneDeathTest, NonFiniteVertexAbortsBeforeEmbree) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  TriangleMesh box = MakeBox({0, 0, 0}, {6, 5, 3}, kRoomSideNames, Facing::kInward);
  box.vertices[3].y() = std::numeric_limits<double>::infinity();
  EXPECT_DEATH(EmbreeScene scene(box), "vertex 3");
}

}  // namespace
}  // namespace rassl::sim
