#include "sim/mesh/mesh_builders.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "sim/mesh/mesh_checks.h"

namespace rassl::sim {
namespace {

// Rounding of sums of a few dozen products of metre-scale coordinates.
constexpr double kVolumeTolerance = 1e-9;

// The enclosed volume (positive when normals point outward).
double SignedVolume(const TriangleMesh& mesh) {
  double six_volume = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    six_volume += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]]));
  }
  return six_volume / 6.0;
}

// The surface name of the wall triangles whose outward normal is along `dir`.
std::string SurfaceFacing(const TriangleMesh& mesh, const Eigen::Vector3d& dir) {
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector3i& tri = mesh.triangles[t];
    const Eigen::Vector3d n = (mesh.vertices[tri[1]] - mesh.vertices[tri[0]])
                                  .cross(mesh.vertices[tri[2]] - mesh.vertices[tri[0]])
                                  .normalized();
    if (n.dot(dir) > 1.0 - 1e-12) return mesh.surface_names[mesh.triangle_surfaces[t]];
  }
  return "";
}

TEST(MakeBox, ClosedWithSignedVolumeAndNamedSides) {
  const Eigen::Vector3d lo(1, 2, 3), hi(2.5, 4, 7);
  const TriangleMesh out = MakeBox(lo, hi, kRoomSideNames, Facing::kOutward);
  const TriangleMesh in = MakeBox(lo, hi, kRoomSideNames, Facing::kInward);
  EXPECT_NO_THROW(CheckClosed(out, "out"));
  EXPECT_EQ(out.triangles.size(), 12u);
  EXPECT_NEAR(SignedVolume(out), 1.5 * 2 * 4, kVolumeTolerance);
  EXPECT_NEAR(SignedVolume(in), -1.5 * 2 * 4, kVolumeTolerance);
  // Outward normals: -x is the west wall, +z the ceiling; inward: the floor faces +z.
  EXPECT_EQ(SurfaceFacing(out, -Eigen::Vector3d::UnitX()), "wall_west");
  EXPECT_EQ(SurfaceFacing(out, Eigen::Vector3d::UnitY()), "wall_north");
  EXPECT_EQ(SurfaceFacing(out, Eigen::Vector3d::UnitZ()), "ceiling");
  EXPECT_EQ(SurfaceFacing(in, Eigen::Vector3d::UnitZ()), "floor");
  EXPECT_EQ(SurfaceFacing(in, Eigen::Vector3d::UnitX()), "wall_west");
}

TEST(MakeExtrudedPolygon, VolumeAndWallNamesForEitherWinding) {
  const std::vector<Eigen::Vector2d> ccw = {{0, 0}, {8, 0}, {8, 4}, {4, 4}, {4, 8}, {0, 8}};
  const std::vector<std::string> names = {"s", "e1", "n1", "e2", "n2", "w"};
  std::vector<Eigen::Vector2d> cw(ccw.rbegin(), ccw.rend());
  // Edge i of cw runs from cw[i] = ccw[5 - i] to ccw[4 - i]: ccw's edge 4 - i.
  std::vector<std::string> cw_names(6);
  for (int i = 0; i < 6; ++i) cw_names[i] = names[(4 - i + 6) % 6];
  for (const auto& [polygon, walls] : {std::pair(ccw, names), std::pair(cw, cw_names)}) {
    const TriangleMesh mesh =
        MakeExtrudedPolygon(polygon, 0.5, 3.5, "floor", "ceiling", walls, Facing::kOutward);
    EXPECT_NO_THROW(CheckClosed(mesh, "L"));
    EXPECT_NEAR(SignedVolume(mesh), 48.0 * 3.0, kVolumeTolerance);
    EXPECT_EQ(mesh.triangles.size(), 2u * 4u + 2u * 6u);
    EXPECT_EQ(SurfaceFacing(mesh, -Eigen::Vector3d::UnitY()), "s");
    EXPECT_EQ(SurfaceFacing(mesh, -Eigen::Vector3d::UnitX()), "w");
    EXPECT_EQ(SurfaceFacing(mesh, -Eigen::Vector3d::UnitZ()), "floor");
  }
  const TriangleMesh inward =
      MakeExtrudedPolygon(ccw, 0.0, 3.0, "floor", "ceiling", {"walls"}, Facing::kInward);
  EXPECT_NEAR(SignedVolume(inward), -48.0 * 3.0, kVolumeTolerance);
  EXPECT_EQ(inward.surface_names.size(), 3u);
}

TEST(AppendMesh, MergesSurfacesByName) {
  TriangleMesh mesh = MakeBox({0, 0, 0}, {7, 7, 3}, kRoomSideNames, Facing::kInward);
  AppendMesh(mesh, MakeBox({1, 1, 1}, {2, 2, 2}, "floor", Facing::kOutward));
  AppendMesh(mesh, MakeBox({3, 3, 1}, {4, 4, 2}, "box", Facing::kOutward));
  EXPECT_EQ(mesh.surface_names.size(), 7u);
  EXPECT_EQ(mesh.vertices.size(), 24u);
  EXPECT_EQ(mesh.triangles.size(), 36u);
  int floor_triangles = 0;
  for (const int s : mesh.triangle_surfaces) floor_triangles += mesh.surface_names[s] == "floor";
  EXPECT_EQ(floor_triangles, 2 + 12);
  EXPECT_NO_THROW(CheckClosed(mesh, "three boxes"));
}

TEST(Transform, RigidMotionKeepsVolumeEvenWithAReflection) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> gaussian(0.0, 1.0);
  const TriangleMesh box = MakeBox({0, 0, 0}, {1, 2, 3}, "box", Facing::kOutward);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    motion.linear() = Eigen::Quaterniond(gaussian(rng), gaussian(rng), gaussian(rng), gaussian(rng))
                          .normalized()
                          .toRotationMatrix();
    if (trial % 2 == 1) motion.linear().col(0) *= -1.0;  // a reflection
    motion.translation() = Eigen::Vector3d(gaussian(rng), gaussian(rng), gaussian(rng));
    EXPECT_NEAR(SignedVolume(Transform(box, motion)), 6.0, kVolumeTolerance) << "trial " << trial;
  }
  EXPECT_NEAR(SignedVolume(Scale(box, 2.5)), 6.0 * 2.5 * 2.5 * 2.5, kVolumeTolerance);
}

TEST(WriteObj, WritesGroupsAndMaterialLibrary) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "rassl_builders_test";
  std::filesystem::create_directories(dir);
  const TriangleMesh mesh = MakeBox({0, 0, 0}, {0.1, 7, 3}, kRoomSideNames, Facing::kInward);
  WriteObj(mesh, dir / "room.obj");
  std::ifstream obj(dir / "room.obj");
  std::stringstream obj_text;
  obj_text << obj.rdbuf();
  std::ifstream mtl(dir / "room.mtl");
  std::stringstream mtl_text;
  mtl_text << mtl.rdbuf();
  EXPECT_NE(obj_text.str().find("mtllib room.mtl\n"), std::string::npos);
  EXPECT_NE(obj_text.str().find("v 0.1 7 3\n"), std::string::npos) << obj_text.str();
  for (const std::string& name : kRoomSideNames) {
    EXPECT_NE(obj_text.str().find("usemtl " + name + "\n"), std::string::npos) << name;
    EXPECT_NE(mtl_text.str().find("newmtl " + name + "\n"), std::string::npos) << name;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rassl::sim
