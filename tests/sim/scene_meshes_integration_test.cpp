// The shipped room meshes (scenes/*/*.obj) are generated from the builders
// here. This test checks that each file on disk is the geometry the code
// describes and that each is a usable room; with RASSL_REGENERATE_SCENES=1 it
// first rewrites the files:
//   RASSL_REGENERATE_SCENES=1 ./build/ci/tests/sim_integration_tests
//       --gtest_filter='SceneMeshes.*'
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "sim/mesh/mesh_builders.h"
#include "sim/mesh/mesh_checks.h"
#include "sim/mesh/mesh_loader.h"
#include "sim/mesh/planar_faces.h"

namespace rassl::sim {
namespace {

// A 7 x 7 x 3 m classroom (the paper's room) with a lectern-size box that
// floats 2 mm above the floor, so it is a closed component of its own.
TriangleMesh Classroom() {
  TriangleMesh mesh = MakeBox({0, 0, 0}, {7, 7, 3}, kRoomSideNames, Facing::kInward);
  AppendMesh(mesh, MakeBox({5.0, 5.6, 0.002}, {5.6, 6.1, 1.1}, "lectern", Facing::kOutward));
  return mesh;
}

// The classroom with a 20 cm x 1.8 m x 2 m obstacle beside the array's path.
TriangleMesh ClassroomObstacle() {
  TriangleMesh mesh = Classroom();
  AppendMesh(mesh, MakeBox({2.0, 2.6, 0.002}, {2.2, 4.4, 2.0}, "obstacle", Facing::kOutward));
  return mesh;
}

// An L-shaped room: the 8 x 8 m square without its quadrant x, y > 4.
TriangleMesh LRoom() {
  return MakeExtrudedPolygon({{0, 0}, {8, 0}, {8, 4}, {4, 4}, {4, 8}, {0, 8}}, 0.0, 3.0, "floor",
                             "ceiling", {"walls"}, Facing::kInward);
}

// An 8 x 6 x 3 m room split by a 2.5 m high partition, to hide a source.
TriangleMesh Hidden() {
  TriangleMesh mesh = MakeBox({0, 0, 0}, {8, 6, 3}, kRoomSideNames, Facing::kInward);
  AppendMesh(mesh, MakeBox({3.9, 1.5, 0.002}, {4.1, 4.5, 2.5}, "partition", Facing::kOutward));
  return mesh;
}

struct Scene {
  std::string path;  // relative to the source root
  std::function<TriangleMesh()> build;
  size_t planar_faces;  // six per box, eight for the L room
};

const std::vector<Scene>& Scenes() {
  static const std::vector<Scene> scenes = {
      {"scenes/classroom/classroom.obj", Classroom, 12},
      {"scenes/classroom/classroom_obstacle.obj", ClassroomObstacle, 18},
      {"scenes/l_room/l_room.obj", LRoom, 8},
      {"scenes/hidden/hidden.obj", Hidden, 12},
  };
  return scenes;
}

std::filesystem::path SourcePath(const std::string& relative) {
  return std::filesystem::path(RASSL_SOURCE_DIR) / relative;
}

// Triangles as (surface, corners rotated to start at the least), snapped to a
// 10 um grid so assimp's float coordinates match the builders' doubles.
std::vector<std::pair<std::string, std::array<std::array<double, 3>, 3>>> Canonical(
    const TriangleMesh& mesh) {
  constexpr double kGrid = 1e-5;
  std::vector<std::pair<std::string, std::array<std::array<double, 3>, 3>>> out;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    std::array<std::array<double, 3>, 3> corners;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& v = mesh.vertices[mesh.triangles[t][k]];
      corners[k] = {std::round(v.x() / kGrid) * kGrid, std::round(v.y() / kGrid) * kGrid,
                    std::round(v.z() / kGrid) * kGrid};
    }
    std::rotate(corners.begin(), std::min_element(corners.begin(), corners.end()), corners.end());
    out.emplace_back(mesh.surface_names[mesh.triangle_surfaces[t]], corners);
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(SceneMeshes, ShippedFilesAreTheBuiltGeometry) {
  const char* regenerate = std::getenv("RASSL_REGENERATE_SCENES");
  for (const Scene& scene : Scenes()) {
    const TriangleMesh built = scene.build();
    if (regenerate != nullptr && std::string(regenerate) == "1") {
      std::filesystem::create_directories(SourcePath(scene.path).parent_path());
      WriteObj(built, SourcePath(scene.path));
    }
    const TriangleMesh loaded = LoadMesh(SourcePath(scene.path));
    EXPECT_EQ(Canonical(loaded), Canonical(built)) << scene.path;
    EXPECT_EQ(loaded.vertices.size(), built.vertices.size()) << scene.path;
  }
}

TEST(SceneMeshes, ShippedRoomsAreClosedAndOrientedTowardAir) {
  for (const Scene& scene : Scenes()) {
    TriangleMesh mesh = LoadMesh(SourcePath(scene.path));
    EXPECT_NO_THROW(CheckClosed(mesh, scene.path));
    // The files are written oriented: orienting again changes nothing.
    const std::vector<Eigen::Vector3i> as_shipped = mesh.triangles;
    OrientTowardAir(mesh);
    EXPECT_EQ(mesh.triangles, as_shipped) << scene.path;
    const std::vector<PlanarFace> faces = MergeCoplanarFaces(mesh);
    EXPECT_EQ(faces.size(), scene.planar_faces) << scene.path;
    // Each face's normal points into the air, 1 mm off its first triangle.
    for (const PlanarFace& face : faces) {
      const Eigen::Vector3i& tri = mesh.triangles[face.triangles[0]];
      const Eigen::Vector3d c =
          (mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3.0;
      EXPECT_TRUE(IsInAir(mesh, c + 1e-3 * face.normal, 1e-4))
          << scene.path << " surface " << mesh.surface_names[face.surface];
    }
  }
}

TEST(SceneMeshes, SurfaceNamesAreTheScenariosNames) {
  const auto names = [](const std::string& path) {
    const TriangleMesh mesh = LoadMesh(SourcePath(path));
    return std::set<std::string>(mesh.surface_names.begin(), mesh.surface_names.end());
  };
  const std::set<std::string> room(kRoomSideNames.begin(), kRoomSideNames.end());
  std::set<std::string> expected = room;
  expected.insert("lectern");
  EXPECT_EQ(names("scenes/classroom/classroom.obj"), expected);
  expected.insert("obstacle");
  EXPECT_EQ(names("scenes/classroom/classroom_obstacle.obj"), expected);
  EXPECT_EQ(names("scenes/l_room/l_room.obj"),
            (std::set<std::string>{"floor", "ceiling", "walls"}));
  expected = room;
  expected.insert("partition");
  EXPECT_EQ(names("scenes/hidden/hidden.obj"), expected);
}

TEST(SceneMeshes, KnownPointsAreInTheAirOrNot) {
  const TriangleMesh classroom = LoadMesh(SourcePath("scenes/classroom/classroom_obstacle.obj"));
  EXPECT_TRUE(IsInAir(classroom, {3.5, 3.5, 1.5}, 0.05));
  EXPECT_FALSE(IsInAir(classroom, {5.3, 5.85, 0.5}, 0.0));  // inside the lectern
  EXPECT_FALSE(IsInAir(classroom, {2.1, 3.5, 1.0}, 0.0));   // inside the obstacle
  const TriangleMesh l_room = LoadMesh(SourcePath("scenes/l_room/l_room.obj"));
  EXPECT_TRUE(IsInAir(l_room, {2.0, 6.0, 1.5}, 0.05));
  EXPECT_FALSE(IsInAir(l_room, {6.0, 6.0, 1.5}, 0.0));  // the notch is outside
  const TriangleMesh hidden = LoadMesh(SourcePath("scenes/hidden/hidden.obj"));
  EXPECT_TRUE(IsInAir(hidden, {6.0, 3.0, 1.2}, 0.05));
  EXPECT_FALSE(IsInAir(hidden, {4.0, 3.0, 1.2}, 0.0));  // inside the partition
}

}  // namespace
}  // namespace rassl::sim
