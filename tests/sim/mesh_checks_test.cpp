#include "sim/mesh/mesh_checks.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <sstream>
#include <string>

#include "core/error.h"
#include "sim/mesh/mesh_builders.h"

namespace rassl::sim {
namespace {

// A 7 x 7 x 3 m room with a closed box occluder.
TriangleMesh RoomWithOccluder(const Eigen::Vector3d& occluder_min,
                              const Eigen::Vector3d& occluder_max) {
  TriangleMesh mesh = MakeBox({0, 0, 0}, {7, 7, 3}, kRoomSideNames, Facing::kInward);
  AppendMesh(mesh, MakeBox(occluder_min, occluder_max, "occluder", Facing::kOutward));
  return mesh;
}

// The L room of the shipped scenes: 8 x 8 with the 4 x 4 quadrant x, y > 4 cut out.
TriangleMesh LRoom() {
  return MakeExtrudedPolygon({{0, 0}, {8, 0}, {8, 4}, {4, 4}, {4, 8}, {0, 8}}, 0.0, 3.0, "floor",
                             "ceiling", {"walls"}, Facing::kInward);
}

// The same mesh with every vertex repeated per triangle, as OBJ exporters do.
TriangleMesh Unwelded(const TriangleMesh& mesh) {
  TriangleMesh out;
  out.surface_names = mesh.surface_names;
  out.triangle_surfaces = mesh.triangle_surfaces;
  for (const Eigen::Vector3i& tri : mesh.triangles) {
    const int base = static_cast<int>(out.vertices.size());
    for (int k = 0; k < 3; ++k) out.vertices.push_back(mesh.vertices[tri[k]]);
    out.triangles.emplace_back(base, base + 1, base + 2);
  }
  return out;
}

Eigen::Vector3d Centroid(const TriangleMesh& mesh, int t) {
  const Eigen::Vector3i& tri = mesh.triangles[t];
  return (mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3.0;
}

Eigen::Vector3d UnitNormal(const TriangleMesh& mesh, int t) {
  const Eigen::Vector3i& tri = mesh.triangles[t];
  const Eigen::Vector3d& a = mesh.vertices[tri[0]];
  return (mesh.vertices[tri[1]] - a).cross(mesh.vertices[tri[2]] - a).normalized();
}

// Distance from p to the boundary of box b, signed: negative inside.
double SignedBoxDistance(const Eigen::AlignedBox3d& b, const Eigen::Vector3d& p) {
  const Eigen::Vector3d outside = (b.min() - p).cwiseMax(p - b.max()).cwiseMax(0.0);
  if (outside.norm() > 0.0) return outside.norm();
  const Eigen::Vector3d inside = (p - b.min()).cwiseMin(b.max() - p);
  return -inside.minCoeff();
}

// Flips each triangle with probability 1/2 and shuffles the triangle order.
void ScrambleWindings(TriangleMesh& mesh, std::mt19937_64& rng) {
  std::bernoulli_distribution flip(0.5);
  for (Eigen::Vector3i& tri : mesh.triangles) {
    if (flip(rng)) std::swap(tri[1], tri[2]);
  }
  std::vector<int> order(mesh.triangles.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::shuffle(order.begin(), order.end(), rng);
  TriangleMesh shuffled = mesh;
  for (size_t i = 0; i < order.size(); ++i) {
    shuffled.triangles[i] = mesh.triangles[order[i]];
    shuffled.triangle_surfaces[i] = mesh.triangle_surfaces[order[i]];
  }
  mesh = shuffled;
}

Eigen::Isometry3d RandomRigidMotion(std::mt19937_64& rng) {
  std::normal_distribution<double> gaussian(0.0, 1.0);
  const Eigen::Quaterniond q(gaussian(rng), gaussian(rng), gaussian(rng), gaussian(rng));
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  motion.linear() = q.normalized().toRotationMatrix();
  motion.translation() = Eigen::Vector3d(gaussian(rng), gaussian(rng), gaussian(rng)) * 10.0;
  return motion;
}

std::string FormatPoint(const Eigen::Vector3d& p) {
  std::ostringstream out;
  out.precision(17);
  out << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return out.str();
}

TEST(CheckClosed, ClosedRoomsPass) {
  EXPECT_NO_THROW(CheckClosed(RoomWithOccluder({5.0, 5.6, 0.002}, {5.6, 6.1, 1.1}), "classroom"));
  EXPECT_NO_THROW(CheckClosed(LRoom(), "l_room"));
  EXPECT_NO_THROW(CheckClosed(MakeBox({0, 0, 0}, {1, 2, 3}, "box", Facing::kOutward), "box"));
}

TEST(CheckClosed, VerticesRepeatedPerFaceStillClose) {
  const TriangleMesh mesh = Unwelded(RoomWithOccluder({1, 1, 0.5}, {2, 2, 1.5}));
  EXPECT_NO_THROW(CheckClosed(mesh, "unwelded"));
}

TEST(CheckClosed, RemovedTriangleFailsNamingOneOfItsEdges) {
  const TriangleMesh full = MakeBox({0, 0, 0}, {7, 7, 3}, kRoomSideNames, Facing::kInward);
  for (int removed = 0; removed < static_cast<int>(full.triangles.size()); ++removed) {
    TriangleMesh mesh = full;
    mesh.triangles.erase(mesh.triangles.begin() + removed);
    mesh.triangle_surfaces.erase(mesh.triangle_surfaces.begin() + removed);
    try {
      CheckClosed(mesh, "holed.obj");
      ADD_FAILURE() << "a box without triangle " << removed << " passed";
    } catch (const Error& error) {
      const std::string message = error.what();
      EXPECT_NE(message.find("holed.obj"), std::string::npos) << message;
      EXPECT_NE(message.find("not closed"), std::string::npos) << message;
      // The edge named is one of the removed triangle's edges, in some order.
      const Eigen::Vector3i& tri = full.triangles[removed];
      bool named = false;
      for (int k = 0; k < 3; ++k) {
        const std::string a = FormatPoint(full.vertices[tri[k]]);
        const std::string b = FormatPoint(full.vertices[tri[(k + 1) % 3]]);
        named = named || message.find(a + " - " + b) != std::string::npos ||
                message.find(b + " - " + a) != std::string::npos;
      }
      EXPECT_TRUE(named) << "removed triangle " << removed << ": " << message;
    }
  }
}

TEST(CheckClosed, OpenMeshRefusalSaysWhichEdgesAreOpen) {
  // A box room without its ceiling (two triangles): the four rim edges of
  // the walls are open, the ceiling's diagonal is gone with it.
  TriangleMesh mesh = MakeBox({0, 0, 0}, {7, 7, 3}, kRoomSideNames, Facing::kInward);
  for (int t = static_cast<int>(mesh.triangles.size()) - 1; t >= 0; --t) {
    if (mesh.surface_names[mesh.triangle_surfaces[t]] != "ceiling") continue;
    mesh.triangles.erase(mesh.triangles.begin() + t);
    mesh.triangle_surfaces.erase(mesh.triangle_surfaces.begin() + t);
  }
  try {
    CheckClosed(mesh, "scan.obj");
    ADD_FAILURE() << "a room without a ceiling passed";
  } catch (const Error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("not closed"), std::string::npos) << message;
    EXPECT_NE(message.find("4 such edges in all"), std::string::npos) << message;
    // Every open edge runs at the ceiling's height, and all four are named.
    size_t named = 0;
    for (size_t at = message.find(" - "); at != std::string::npos;
         at = message.find(" - ", at + 1)) {
      ++named;
    }
    EXPECT_EQ(named, 4u) << message;
    EXPECT_EQ(message.find(", 0)"), std::string::npos) << "an edge off the ceiling: " << message;
  }
}

TEST(CheckClosed, EdgeSharedByThreeTrianglesFails) {
  TriangleMesh mesh = MakeBox({0, 0, 0}, {1, 1, 1}, "box", Facing::kOutward);
  // A fin on the edge from corner 0 to corner 1 (x axis): a third user of it.
  mesh.vertices.emplace_back(0.5, -1.0, -1.0);
  mesh.triangles.emplace_back(0, 1, 8);
  mesh.triangle_surfaces.push_back(0);
  EXPECT_THROW(CheckClosed(mesh, "fin"), Error);
}

TEST(CheckClosed, EmptyMeshFails) { EXPECT_THROW(CheckClosed(TriangleMesh{}, "empty"), Error); }

// After OrientTowardAir, a point just off each triangle on its normal side is
// in the air and one just behind it is not: every normal faces the air.
void ExpectNormalsTowardAir(const TriangleMesh& mesh, const std::string& what) {
  // 1 mm off the surface: well clear of rounding, well inside a 20 cm occluder.
  constexpr double kStep = 1e-3;
  constexpr double kClearance = 1e-4;
  for (int t = 0; t < static_cast<int>(mesh.triangles.size()); ++t) {
    const Eigen::Vector3d c = Centroid(mesh, t);
    const Eigen::Vector3d n = UnitNormal(mesh, t);
    EXPECT_TRUE(IsInAir(mesh, c + kStep * n, kClearance))
        << what << " triangle " << t << " centroid " << c.transpose() << " normal "
        << n.transpose();
    EXPECT_FALSE(IsInAir(mesh, c - kStep * n, kClearance))
        << what << " triangle " << t << " centroid " << c.transpose() << " normal "
        << n.transpose();
  }
}

TEST(OrientTowardAir, ScrambledRoomAndOccluderFaceTheAir) {
  std::mt19937_64 rng(20261214);
  std::uniform_real_distribution<double> uniform(0.5, 6.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d lo(uniform(rng), uniform(rng), 0.1 + 0.2 * uniform(rng) / 6.0);
    const Eigen::Vector3d hi = lo + Eigen::Vector3d(0.2, 0.3, 1.0);
    TriangleMesh mesh = RoomWithOccluder(lo, hi);
    ScrambleWindings(mesh, rng);
    OrientTowardAir(mesh);

    // Room triangles face the room's centre, occluder triangles away from its own.
    const Eigen::AlignedBox3d occluder(lo, hi);
    for (int t = 0; t < static_cast<int>(mesh.triangles.size()); ++t) {
      const Eigen::Vector3d c = Centroid(mesh, t);
      const Eigen::Vector3d n = UnitNormal(mesh, t);
      const bool on_occluder = mesh.surface_names[mesh.triangle_surfaces[t]] == "occluder";
      if (on_occluder) {
        EXPECT_GT(n.dot(c - occluder.center()), 0.0) << "trial " << trial << " triangle " << t;
      } else {
        EXPECT_GT(n.dot(Eigen::Vector3d(3.5, 3.5, 1.5) - c), 0.0)
            << "trial " << trial << " triangle " << t;
      }
    }
    ExpectNormalsTowardAir(mesh, "trial " + std::to_string(trial));
  }
}

TEST(OrientTowardAir, ScrambledMovedLRoomFacesTheAir) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 10; ++trial) {
    TriangleMesh mesh = LRoom();
    AppendMesh(mesh, MakeBox({1, 1, 0.002}, {1.5, 2, 1}, "box", Facing::kInward));
    mesh = Transform(mesh, RandomRigidMotion(rng));
    ScrambleWindings(mesh, rng);
    OrientTowardAir(mesh);
    ExpectNormalsTowardAir(mesh, "L room trial " + std::to_string(trial));
  }
}

TEST(OrientTowardAir, KeepsAnAlreadyOrientedMesh) {
  const TriangleMesh oriented = RoomWithOccluder({2.0, 2.6, 0.002}, {2.2, 4.4, 2.0});
  TriangleMesh mesh = oriented;
  OrientTowardAir(mesh);
  EXPECT_EQ(mesh.triangles, oriented.triangles);
}

TEST(IsInAir, RandomPointsMatchTheBoxes) {
  const Eigen::AlignedBox3d room(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(7, 7, 3));
  const Eigen::AlignedBox3d occluder(Eigen::Vector3d(2.0, 2.6, 0.002),
                                     Eigen::Vector3d(2.2, 4.4, 2.0));
  const TriangleMesh mesh = RoomWithOccluder(occluder.min(), occluder.max());
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> x(-1.0, 8.0);
  std::uniform_real_distribution<double> z(-1.0, 4.0);
  constexpr double kClearance = 0.05;
  // Points this close to the clearance shell are skipped: the box distance and
  // the triangle distance differ there by rounding only.
  constexpr double kBand = 1e-9;
  int in_air = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d p(x(rng), x(rng), z(rng));
    const double to_room = -SignedBoxDistance(room, p);  // positive inside
    const double to_occluder = SignedBoxDistance(occluder, p);
    if (std::abs(std::abs(to_room) - kClearance) < kBand) continue;
    if (std::abs(std::abs(to_occluder) - kClearance) < kBand) continue;
    const bool expected = to_room > kClearance && to_occluder > kClearance;
    in_air += expected;
    EXPECT_EQ(IsInAir(mesh, p, kClearance), expected) << "p = " << p.transpose();
  }
  EXPECT_GT(in_air, 1000);  // the sample does test the air, not only the outside
}

TEST(IsInAir, GridPointsAlignedWithTriangleEdges) {
  // Points on lines through box edges and face diagonals, where a ray along an
  // axis or a diagonal would graze edges and break the parity.
  const TriangleMesh mesh = RoomWithOccluder({2, 2, 1}, {3, 3, 2});
  for (double x = -0.5; x <= 7.5; x += 0.5) {
    for (double y = -0.5; y <= 7.5; y += 0.5) {
      for (double zz = -0.5; zz <= 3.5; zz += 0.5) {
        const Eigen::Vector3d p(x, y, zz);
        const bool in_room = x > 0 && x < 7 && y > 0 && y < 7 && zz > 0 && zz < 3;
        const bool in_box = x >= 2 && x <= 3 && y >= 2 && y <= 3 && zz >= 1 && zz <= 2;
        EXPECT_EQ(IsInAir(mesh, p, 0.01), in_room && !in_box) << "p = " << p.transpose();
      }
    }
  }
}

TEST(IsInAir, LRoomNotchIsNotAir) {
  const TriangleMesh mesh = LRoom();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> x(-1.0, 9.0);
  std::uniform_real_distribution<double> z(-1.0, 4.0);
  constexpr double kClearance = 0.02;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d p(x(rng), x(rng), z(rng));
    // Inside the 8 x 8 x 3 block, outside the notch x, y > 4, with clearance.
    const double to_block = -SignedBoxDistance(
        Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(8, 8, 3)), p);
    const double to_notch = SignedBoxDistance(
        Eigen::AlignedBox3d(Eigen::Vector3d(4, 4, -10), Eigen::Vector3d(20, 20, 10)), p);
    if (std::abs(to_block - kClearance) < 1e-9 || std::abs(to_notch - kClearance) < 1e-9) {
      continue;
    }
    const bool expected = to_block > kClearance && to_notch > kClearance;
    EXPECT_EQ(IsInAir(mesh, p, kClearance), expected) << "p = " << p.transpose();
  }
}

TEST(IsInAir, PointsOnOrNearASurfaceAreNotAir) {
  const TriangleMesh mesh = RoomWithOccluder({2, 2, 1}, {3, 3, 2});
  EXPECT_FALSE(IsInAir(mesh, {3.5, 3.5, 0.0}, 0.0));     // on the floor
  EXPECT_FALSE(IsInAir(mesh, {3.5, 3.5, 0.009}, 0.01));  // within the clearance
  EXPECT_TRUE(IsInAir(mesh, {3.5, 3.5, 0.011}, 0.01));
  EXPECT_FALSE(IsInAir(mesh, {2.5, 2.5, 1.5}, 0.0));  // inside the occluder
  EXPECT_FALSE(IsInAir(mesh, {8, 3, 1}, 0.0));        // outside the room
}

}  // namespace
}  // namespace rassl::sim
