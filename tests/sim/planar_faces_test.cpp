#include "sim/mesh/planar_faces.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "sim/mesh/mesh_builders.h"
#include "sim/mesh/mesh_checks.h"

namespace rassl::sim {
namespace {

// Rounding of a few operations on metre-scale coordinates.
constexpr double kPlaneTolerance = 1e-9;

TriangleMesh LRoom() {
  return MakeExtrudedPolygon({{0, 0}, {8, 0}, {8, 4}, {4, 4}, {4, 8}, {0, 8}}, 0.0, 3.0, "floor",
                             "ceiling", {"walls"}, Facing::kInward);
}

// Splits every triangle into four at its edge midpoints; (a + b) / 2 is the
// same double from both sides of an edge, so the result stays closed.
TriangleMesh Subdivide(const TriangleMesh& mesh) {
  TriangleMesh out;
  out.surface_names = mesh.surface_names;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector3i& tri = mesh.triangles[t];
    const int base = static_cast<int>(out.vertices.size());
    for (int k = 0; k < 3; ++k) out.vertices.push_back(mesh.vertices[tri[k]]);
    for (int k = 0; k < 3; ++k) {
      out.vertices.push_back((mesh.vertices[tri[k]] + mesh.vertices[tri[(k + 1) % 3]]) / 2.0);
    }
    // Corners base+0..2, midpoints base+3 (0-1), base+4 (1-2), base+5 (2-0).
    const int m01 = base + 3, m12 = base + 4, m20 = base + 5;
    for (const Eigen::Vector3i& sub :
         {Eigen::Vector3i(base, m01, m20), Eigen::Vector3i(m01, base + 1, m12),
          Eigen::Vector3i(m20, m12, base + 2), Eigen::Vector3i(m01, m12, m20)}) {
      out.triangles.push_back(sub);
      out.triangle_surfaces.push_back(mesh.triangle_surfaces[t]);
    }
  }
  return out;
}

Eigen::Vector3d Centroid(const TriangleMesh& mesh, int t) {
  const Eigen::Vector3i& tri = mesh.triangles[t];
  return (mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3.0;
}

// Every triangle in exactly one face, all its vertices on the face's plane,
// the face's surface its first triangle's, and the face's normal pointing
// into the air.
void ExpectValidFaces(const TriangleMesh& mesh, const std::vector<PlanarFace>& faces,
                      double plane_tolerance) {
  std::vector<int> count(mesh.triangles.size(), 0);
  for (size_t f = 0; f < faces.size(); ++f) {
    const PlanarFace& face = faces[f];
    EXPECT_NEAR(face.normal.norm(), 1.0, 1e-12) << "face " << f;
    EXPECT_EQ(mesh.triangle_surfaces[face.triangles.at(0)], face.surface) << "face " << f;
    for (const int t : face.triangles) {
      ++count[t];
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(face.normal.dot(mesh.vertices[mesh.triangles[t][k]]), face.offset,
                    plane_tolerance)
            << "face " << f << " triangle " << t;
      }
      // 1 mm toward the normal is air, 1 mm against it is not.
      const Eigen::Vector3d c = Centroid(mesh, t);
      EXPECT_TRUE(IsInAir(mesh, c + 1e-3 * face.normal, 1e-4)) << "face " << f;
      EXPECT_FALSE(IsInAir(mesh, c - 1e-3 * face.normal, 1e-4)) << "face " << f;
    }
  }
  for (size_t t = 0; t < count.size(); ++t) EXPECT_EQ(count[t], 1) << "triangle " << t;
}

// The face whose normal is closest to `normal`.
const PlanarFace& FaceAlong(const std::vector<PlanarFace>& faces, const Eigen::Vector3d& normal) {
  return *std::max_element(faces.begin(), faces.end(),
                           [&](const PlanarFace& a, const PlanarFace& b) {
                             return a.normal.dot(normal) < b.normal.dot(normal);
                           });
}

TEST(MergeCoplanarFaces, BoxRoomHasSixInwardFaces) {
  const TriangleMesh mesh = MakeBox({0, 0, 0}, {7, 7, 3}, kRoomSideNames, Facing::kInward);
  const std::vector<PlanarFace> faces = MergeCoplanarFaces(mesh);
  ASSERT_EQ(faces.size(), 6u);
  ExpectValidFaces(mesh, faces, kPlaneTolerance);
  // Floor: normal up at height 0; ceiling: normal down, -n.x = -3; east wall x = 7.
  const PlanarFace& floor = FaceAlong(faces, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(mesh.surface_names[floor.surface], "floor");
  EXPECT_NEAR(floor.offset, 0.0, kPlaneTolerance);
  const PlanarFace& ceiling = FaceAlong(faces, -Eigen::Vector3d::UnitZ());
  EXPECT_EQ(mesh.surface_names[ceiling.surface], "ceiling");
  EXPECT_NEAR(ceiling.offset, -3.0, kPlaneTolerance);
  const PlanarFace& east = FaceAlong(faces, -Eigen::Vector3d::UnitX());
  EXPECT_EQ(mesh.surface_names[east.surface], "wall_east");
  EXPECT_NEAR(east.offset, -7.0, kPlaneTolerance);
  for (const PlanarFace& face : faces) EXPECT_EQ(face.triangles.size(), 2u);
}

TEST(MergeCoplanarFaces, SubdividedMovedBoxStillHasSixFaces) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> gaussian(0.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    motion.linear() = Eigen::Quaterniond(gaussian(rng), gaussian(rng), gaussian(rng), gaussian(rng))
                          .normalized()
                          .toRotationMatrix();
    motion.translation() = 20.0 * Eigen::Vector3d(gaussian(rng), gaussian(rng), gaussian(rng));
    const TriangleMesh mesh = Transform(
        Subdivide(Subdivide(MakeBox({0, 0, 0}, {7, 5, 3}, kRoomSideNames, Facing::kInward))),
        motion);
    const std::vector<PlanarFace> faces = MergeCoplanarFaces(mesh);
    ASSERT_EQ(faces.size(), 6u) << "trial " << trial;
    for (const PlanarFace& face : faces) EXPECT_EQ(face.triangles.size(), 32u);
    // Moved by tens of metres: rounding of 1e-16 relative on ~50 m coordinates.
    ExpectValidFaces(mesh, faces, 1e-9);
  }
}

TEST(MergeCoplanarFaces, ClassroomWithLecternHasTwelveFaces) {
  TriangleMesh mesh = MakeBox({0, 0, 0}, {7, 7, 3}, kRoomSideNames, Facing::kInward);
  AppendMesh(mesh, MakeBox({5.0, 5.6, 0.002}, {5.6, 6.1, 1.1}, "lectern", Facing::kOutward));
  const std::vector<PlanarFace> faces = MergeCoplanarFaces(mesh);
  // Six walls of the room, six sides of the lectern (its bottom floats 2 mm up).
  ASSERT_EQ(faces.size(), 12u);
  ExpectValidFaces(mesh, faces, kPlaneTolerance);
  int lectern_faces = 0;
  for (const PlanarFace& face : faces)
    lectern_faces += mesh.surface_names[face.surface] == "lectern";
  EXPECT_EQ(lectern_faces, 6);
}

TEST(MergeCoplanarFaces, LRoomHasSixWallsFloorAndCeiling) {
  const TriangleMesh mesh = LRoom();
  const std::vector<PlanarFace> faces = MergeCoplanarFaces(mesh);
  ASSERT_EQ(faces.size(), 8u);
  ExpectValidFaces(mesh, faces, kPlaneTolerance);
  int walls = 0;
  for (const PlanarFace& face : faces) {
    const std::string& name = mesh.surface_names[face.surface];
    if (name == "walls") {
      ++walls;
      EXPECT_EQ(face.triangles.size(), 2u);
      EXPECT_NEAR(face.normal.z(), 0.0, 1e-12);
    } else {
      // Floor and ceiling: the hexagon in four triangles.
      EXPECT_EQ(face.triangles.size(), 4u) << name;
    }
  }
  EXPECT_EQ(walls, 6);
  // Walls facing -x: the east wall x = 8 and the notch wall x = 4 (offsets -8,
  // -4); likewise toward -y. Facing +x and +y: one wall each, at 0.
  const Eigen::Vector3d axes[] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()};
  for (const Eigen::Vector3d& axis : axes) {
    std::vector<double> negative, positive;
    for (const PlanarFace& face : faces) {
      if (face.normal.dot(axis) < -0.5) negative.push_back(face.offset);
      if (face.normal.dot(axis) > 0.5) positive.push_back(face.offset);
    }
    std::sort(negative.begin(), negative.end());
    ASSERT_EQ(negative.size(), 2u) << axis.transpose();
    EXPECT_NEAR(negative[0], -8.0, kPlaneTolerance);
    EXPECT_NEAR(negative[1], -4.0, kPlaneTolerance);
    ASSERT_EQ(positive.size(), 1u) << axis.transpose();
    EXPECT_NEAR(positive[0], 0.0, kPlaneTolerance);
  }
}

TEST(MergeCoplanarFaces, DifferentSurfacesOnOnePlaneMerge) {
  TriangleMesh mesh = MakeBox({0, 0, 0}, {7, 7, 3}, kRoomSideNames, Facing::kInward);
  // Give one of the floor's two triangles its own surface (a rug): the floor
  // is still one reflector, holding both triangles.
  mesh.surface_names.push_back("rug");
  const int rug = static_cast<int>(mesh.surface_names.size()) - 1;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (mesh.surface_names[mesh.triangle_surfaces[t]] == "floor") {
      mesh.triangle_surfaces[t] = rug;
      break;
    }
  }
  const std::vector<PlanarFace> faces = MergeCoplanarFaces(mesh);
  ASSERT_EQ(faces.size(), 6u);
  ExpectValidFaces(mesh, faces, kPlaneTolerance);
  const PlanarFace& floor = FaceAlong(faces, Eigen::Vector3d::UnitZ());
  ASSERT_EQ(floor.triangles.size(), 2u);
  EXPECT_NE(mesh.triangle_surfaces[floor.triangles[0]], mesh.triangle_surfaces[floor.triangles[1]]);
}

TEST(MergeCoplanarFaces, SeparateCoplanarPiecesStaySeparate) {
  // Two boxes of one surface with coplanar tops that share no edge.
  TriangleMesh mesh = MakeBox({0, 0, 0}, {7, 7, 3}, kRoomSideNames, Facing::kInward);
  AppendMesh(mesh, MakeBox({1, 1, 0.5}, {2, 2, 1}, "table", Facing::kOutward));
  AppendMesh(mesh, MakeBox({3, 1, 0.5}, {4, 2, 1}, "table", Facing::kOutward));
  EXPECT_EQ(MergeCoplanarFaces(mesh).size(), 18u);
}

TEST(MergeCoplanarFaces, SlightFoldIsNotMerged) {
  // The floor folded along its diagonal by lowering one corner 1 cm: the far
  // corner then lies 1 cm off the other triangle's plane, 1000 x the tolerance.
  TriangleMesh mesh = MakeBox({0, 0, 0}, {7, 7, 3}, kRoomSideNames, Facing::kInward);
  mesh.vertices[0].z() = -0.01;  // corner (0, 0, 0) of the floor, the walls follow
  const std::vector<PlanarFace> faces = MergeCoplanarFaces(mesh);
  EXPECT_GT(faces.size(), 6u);
}

}  // namespace
}  // namespace rassl::sim
