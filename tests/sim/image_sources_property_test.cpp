// Properties of ImageSourceSolver's paths on rooms that are not plain boxes:
// reciprocity, scale and rigid-motion invariance, the reflection law, legs in
// the air, occluders only removing paths, and a hand-worked L room.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "sim/acoustics/image_sources.h"
#include "sim/mesh/mesh_builders.h"
#include "sim/mesh/mesh_checks.h"

namespace rassl::sim {
namespace {

// Reflection points are plane cuts in double: in rooms of metres, two
// computations of the same point (forward and reversed, or moved) agree to
// about 1e-12 m; 1e-8 m is far above rounding and far below any real error.
constexpr double kPointTolerance = 1e-8;
// Cosines and vector comparisons of unit vectors, in double.
constexpr double kAngleTolerance = 1e-9;
// Points closer than this to a wall are not used as sources or receivers, so
// that no path grazes a surface within Embree's float precision.
constexpr double kClearance = 0.2;
constexpr int kOrder = 3;

TriangleMesh ClassroomLike() {
  TriangleMesh room = MakeBox({0, 0, 0}, {7, 6, 3}, kRoomSideNames, Facing::kInward);
  AppendMesh(room, MakeBox({2.0, 2.5, 0.0}, {2.4, 4.0, 1.8}, "obstacle", Facing::kOutward));
  AppendMesh(room, MakeBox({5.0, 1.0, 0.5}, {5.6, 1.5, 1.1}, "lectern", Facing::kOutward));
  return room;
}

const std::vector<Eigen::Vector2d> kLPolygon = {{0, 0}, {8, 0}, {8, 4}, {4, 4}, {4, 8}, {0, 8}};
// One name per edge: edge i runs from polygon[i] to polygon[i + 1].
const std::vector<std::string> kLWalls = {"south",      "east",  "notch_south",
                                          "notch_west", "north", "west"};

TriangleMesh LRoom() {
  return MakeExtrudedPolygon(kLPolygon, 0.0, 3.0, "floor", "ceiling", kLWalls, Facing::kInward);
}

// A uniform random point of the mesh's air, at least kClearance from surfaces.
Eigen::Vector3d RandomAirPoint(const TriangleMesh& mesh, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::AlignedBox3d bounds = mesh.Bounds();
  for (;;) {
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) p[k] = bounds.min()[k] + unit(rng) * bounds.sizes()[k];
    if (IsInAir(mesh, p, kClearance)) return p;
  }
}

// The surface names of a path's reflections, receiver end first.
std::vector<std::string> SurfaceNames(const ImageSourceSolver& solver, const SpecularPath& path) {
  std::vector<std::string> names;
  for (int s : path.surfaces) names.push_back(solver.mesh().surface_names[s]);
  return names;
}

bool SamePoints(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b,
                double tolerance) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if ((a[i] - b[i]).norm() > tolerance) return false;
  }
  return true;
}

// (order, length) of every path, sorted: the comparable summary of a path set.
std::vector<std::pair<int, double>> OrdersAndLengths(const std::vector<SpecularPath>& paths) {
  std::vector<std::pair<int, double>> out;
  for (const SpecularPath& path : paths) out.emplace_back(path.order, path.length);
  std::sort(out.begin(), out.end());
  return out;
}

std::string Describe(const Eigen::Vector3d& source, const Eigen::Vector3d& receiver) {
  std::ostringstream out;
  out << "source " << source.transpose() << " receiver " << receiver.transpose();
  return out.str();
}

class RoomProperties : public testing::TestWithParam<std::string> {
 protected:
  TriangleMesh Room() const { return GetParam() == "classroom" ? ClassroomLike() : LRoom(); }
};

TEST_P(RoomProperties, SwappingSourceAndReceiverReversesEveryPath) {
  const ImageSourceSolver solver(Room());
  std::mt19937_64 rng(21);
  for (int trial = 0; trial < 8; ++trial) {
    const Eigen::Vector3d a = RandomAirPoint(solver.mesh(), rng);
    const Eigen::Vector3d b = RandomAirPoint(solver.mesh(), rng);
    const std::vector<SpecularPath> forward = solver.FindPaths(a, b, kOrder);
    const std::vector<SpecularPath> backward = solver.FindPaths(b, a, kOrder);
    ASSERT_EQ(forward.size(), backward.size()) << Describe(a, b);
    std::vector<bool> used(backward.size(), false);
    for (const SpecularPath& path : forward) {
      std::vector<Eigen::Vector3d> reversed_points(path.points.rbegin(), path.points.rend());
      std::vector<int> reversed_surfaces(path.surfaces.rbegin(), path.surfaces.rend());
      bool found = false;
      for (size_t i = 0; i < backward.size() && !found; ++i) {
        const SpecularPath& other = backward[i];
        if (used[i] || other.order != path.order ||
            std::abs(other.length - path.length) > kPointTolerance ||
            other.surfaces != reversed_surfaces ||
            !SamePoints(other.points, reversed_points, kPointTolerance)) {
          continue;
        }
        used[i] = found = true;
      }
      EXPECT_TRUE(found) << Describe(a, b) << ": order " << path.order << " length " << path.length
                         << " has no reversed twin";
    }
  }
}

TEST_P(RoomProperties, ScalingTheRoomScalesEveryLength) {
  const TriangleMesh room = Room();
  const ImageSourceSolver solver(room);
  std::mt19937_64 rng(22);
  for (double s : {0.05, 0.7, 3.0, 40.0}) {
    const ImageSourceSolver scaled(Scale(room, s));
    for (int trial = 0; trial < 3; ++trial) {
      const Eigen::Vector3d a = RandomAirPoint(solver.mesh(), rng);
      const Eigen::Vector3d b = RandomAirPoint(solver.mesh(), rng);
      const auto expected = OrdersAndLengths(solver.FindPaths(a, b, kOrder));
      const auto actual = OrdersAndLengths(scaled.FindPaths(s * a, s * b, kOrder));
      ASSERT_EQ(actual.size(), expected.size()) << "scale " << s << " " << Describe(a, b);
      for (size_t i = 0; i < actual.size(); ++i) {
        EXPECT_EQ(actual[i].first, expected[i].first) << "scale " << s << " " << Describe(a, b);
        EXPECT_NEAR(actual[i].second, s * expected[i].second, s * kPointTolerance)
            << "scale " << s << " " << Describe(a, b);
      }
    }
  }
}

TEST_P(RoomProperties, RigidMotionKeepsEveryLength) {
  const TriangleMesh room = Room();
  const ImageSourceSolver solver(room);
  std::mt19937_64 rng(23);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int motion = 0; motion < 4; ++motion) {
    // A random rotation (uniform quaternion) and a translation of up to ~20 m.
    const Eigen::Quaterniond rotation =
        Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng)).normalized();
    Eigen::Isometry3d world_T_room = Eigen::Isometry3d::Identity();
    world_T_room.linear() = rotation.toRotationMatrix();
    world_T_room.translation() = 10.0 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    const ImageSourceSolver moved(Transform(room, world_T_room));
    for (int trial = 0; trial < 3; ++trial) {
      const Eigen::Vector3d a = RandomAirPoint(solver.mesh(), rng);
      const Eigen::Vector3d b = RandomAirPoint(solver.mesh(), rng);
      const auto expected = OrdersAndLengths(solver.FindPaths(a, b, kOrder));
      const auto actual =
          OrdersAndLengths(moved.FindPaths(world_T_room * a, world_T_room * b, kOrder));
      ASSERT_EQ(actual.size(), expected.size()) << "motion " << motion << " " << Describe(a, b);
      for (size_t i = 0; i < actual.size(); ++i) {
        EXPECT_EQ(actual[i].first, expected[i].first) << "motion " << motion;
        EXPECT_NEAR(actual[i].second, expected[i].second, kPointTolerance) << "motion " << motion;
      }
    }
  }
}

// Whether p (on the triangle's plane) is in the triangle: the three
// sub-triangles' areas add up to the triangle's own.
bool InTriangleByAreas(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                       const Eigen::Vector3d& p) {
  const auto area = [](const Eigen::Vector3d& x, const Eigen::Vector3d& y,
                       const Eigen::Vector3d& z) { return 0.5 * (y - x).cross(z - x).norm(); };
  const double whole = area(a, b, c);
  return area(p, b, c) + area(a, p, c) + area(a, b, p) <= whole * (1.0 + 1e-9);
}

TEST_P(RoomProperties, EveryReflectionObeysTheLawOfReflectionOnItsFace) {
  const ImageSourceSolver solver(Room());
  const TriangleMesh& mesh = solver.mesh();
  std::mt19937_64 rng(24);
  for (int trial = 0; trial < 8; ++trial) {
    const Eigen::Vector3d a = RandomAirPoint(mesh, rng);
    const Eigen::Vector3d b = RandomAirPoint(mesh, rng);
    for (const SpecularPath& path : solver.FindPaths(a, b, kOrder)) {
      for (int i = 0; i < path.order; ++i) {
        const PlanarFace& face = solver.faces()[path.faces[i]];
        const Eigen::Vector3d& q = path.points[i + 1];
        const Eigen::Vector3d to_receiver = (path.points[i] - q).normalized();
        const Eigen::Vector3d to_source = (path.points[i + 2] - q).normalized();
        SCOPED_TRACE(testing::Message() << Describe(a, b) << " order " << path.order
                                        << " reflection " << i << " at " << q.transpose());
        // Both legs on the air side, at equal angles, in the plane of the normal.
        EXPECT_GT(to_receiver.dot(face.normal), 0.0);
        EXPECT_GT(to_source.dot(face.normal), 0.0);
        EXPECT_NEAR(to_receiver.dot(face.normal), to_source.dot(face.normal), kAngleTolerance);
        EXPECT_LT((to_receiver + to_source).cross(face.normal).norm(), kAngleTolerance);
        // The point is on the face: on its plane and in one of its triangles.
        EXPECT_NEAR(face.normal.dot(q), face.offset, kPointTolerance);
        bool inside = false;
        for (int t : face.triangles) {
          const Eigen::Vector3i& tri = mesh.triangles[t];
          inside = inside || InTriangleByAreas(mesh.vertices[tri[0]], mesh.vertices[tri[1]],
                                               mesh.vertices[tri[2]], q);
        }
        EXPECT_TRUE(inside);
      }
    }
  }
}

TEST_P(RoomProperties, EveryLegRunsThroughTheAir) {
  const ImageSourceSolver solver(Room());
  const TriangleMesh& mesh = solver.mesh();
  std::mt19937_64 rng(25);
  constexpr int kSamplesPerLeg = 16;
  for (int trial = 0; trial < 6; ++trial) {
    const Eigen::Vector3d a = RandomAirPoint(mesh, rng);
    const Eigen::Vector3d b = RandomAirPoint(mesh, rng);
    for (const SpecularPath& path : solver.FindPaths(a, b, kOrder)) {
      for (size_t i = 0; i + 1 < path.points.size(); ++i) {
        for (int k = 1; k < kSamplesPerLeg; ++k) {
          const double t = static_cast<double>(k) / kSamplesPerLeg;
          const Eigen::Vector3d p = (1 - t) * path.points[i] + t * path.points[i + 1];
          EXPECT_TRUE(IsInAir(mesh, p, 0.0)) << Describe(a, b) << " order " << path.order << " leg "
                                             << i << " at " << p.transpose();
        }
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Rooms, RoomProperties, testing::Values("classroom", "l_room"));

TEST(ImageSources, AddingAnOccluderNeverAddsAWallPath) {
  const TriangleMesh room = MakeBox({0, 0, 0}, {7, 6, 3}, kRoomSideNames, Facing::kInward);
  const ImageSourceSolver empty(room);
  std::mt19937_64 rng(26);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int blocked = 0;
  for (int trial = 0; trial < 12; ++trial) {
    // A random box occluder 0.3-1.5 m wide, at least 0.3 m from the walls.
    Eigen::Vector3d size, min;
    for (int k = 0; k < 3; ++k) {
      size[k] = std::min(0.3 + 1.2 * unit(rng), room.Bounds().sizes()[k] - 0.9);
      min[k] = 0.3 + unit(rng) * (room.Bounds().sizes()[k] - 0.6 - size[k]);
    }
    TriangleMesh with_occluder = room;
    AppendMesh(with_occluder, MakeBox(min, min + size, "occluder", Facing::kOutward));
    const ImageSourceSolver occluded(with_occluder);
    const Eigen::Vector3d a = RandomAirPoint(occluded.mesh(), rng);
    const Eigen::Vector3d b = RandomAirPoint(occluded.mesh(), rng);
    const std::vector<SpecularPath> before = empty.FindPaths(a, b, kOrder);
    const std::vector<SpecularPath> after = occluded.FindPaths(a, b, kOrder);
    SCOPED_TRACE(testing::Message() << "occluder " << min.transpose() << " to "
                                    << (min + size).transpose() << " " << Describe(a, b));
    // Every path that reflects only off the walls existed without the occluder.
    int wall_paths = 0;
    for (const SpecularPath& path : after) {
      const std::vector<std::string> names = SurfaceNames(occluded, path);
      if (std::find(names.begin(), names.end(), "occluder") != names.end()) continue;
      ++wall_paths;
      const bool existed = std::any_of(before.begin(), before.end(), [&](const SpecularPath& p) {
        return p.order == path.order && SamePoints(p.points, path.points, kPointTolerance);
      });
      EXPECT_TRUE(existed) << "order " << path.order << " length " << path.length;
    }
    EXPECT_LE(wall_paths, static_cast<int>(before.size()));
    blocked += static_cast<int>(before.size()) - wall_paths;
  }
  // The property must not hold vacuously: occluders do block some paths.
  EXPECT_GT(blocked, 0);
}

TEST(ImageSources, ReceiverAroundTheLRoomCornerSeesTheHandWorkedPaths) {
  // Source in the north arm, receiver in the east arm, mirror images of each
  // other across x = y. By hand, in plan view (heights 1.5 and 1.2 m):
  // - direct: the segment crosses x = y at (4.5, 4.5), outside the L: blocked.
  // - floor, ceiling: same plan line as the direct path: blocked.
  // - west (x = 0), image (-2, 7, 1.5): reflection at t = 7/9 of the way,
  //   (0, 53/9, 1.2 + 0.3 * 7/9); the first leg crosses x = 4 at y = 11/3 < 4,
  //   the second leg stays in x < 4: valid, length sqrt(9^2 + 5^2 + 0.3^2).
  // - south (y = 0), image (2, -7, 1.5): the mirror case in plan, but the
  //   reflection is t = 2/9 of the way, at (53/9, 0, 1.2 + 0.3 * 2/9): valid,
  //   same length.
  // - north (y = 8), image (2, 9, 1.5): the first leg meets y = 4 at x = 39/7 > 4,
  //   inside the notch wall: blocked. East (x = 8): the mirror case: blocked.
  // - notch_south (y = 4, air below): the source at y = 7 is behind it: no image.
  // - notch_west (x = 4, air to the west): the receiver at x = 7 is behind it.
  const ImageSourceSolver solver(LRoom());
  const Eigen::Vector3d source(2, 7, 1.5), receiver(7, 2, 1.2);
  const double length = std::sqrt(81.0 + 25.0 + 0.09);
  struct Expected {
    std::string surface;
    Eigen::Vector3d point;
  };
  const std::vector<Expected> expected = {{"west", {0, 53.0 / 9.0, 1.2 + 0.3 * 7.0 / 9.0}},
                                          {"south", {53.0 / 9.0, 0, 1.2 + 0.3 * 2.0 / 9.0}}};

  EXPECT_TRUE(solver.FindPaths(source, receiver, 0).empty()) << "the direct path is blocked";
  const std::vector<SpecularPath> paths = solver.FindPaths(source, receiver, 1);
  ASSERT_EQ(paths.size(), expected.size());
  for (const Expected& e : expected) {
    const auto it = std::find_if(paths.begin(), paths.end(), [&](const SpecularPath& p) {
      return SurfaceNames(solver, p) == std::vector<std::string>{e.surface};
    });
    ASSERT_NE(it, paths.end()) << "no path off " << e.surface;
    EXPECT_EQ(it->order, 1);
    EXPECT_NEAR(it->length, length, kPointTolerance) << e.surface;
    ASSERT_EQ(it->points.size(), 3u);
    EXPECT_LT((it->points[1] - e.point).norm(), kPointTolerance)
        << e.surface << ": " << it->points[1].transpose() << " expected " << e.point.transpose();
  }
}

}  // namespace
}  // namespace rassl::sim
