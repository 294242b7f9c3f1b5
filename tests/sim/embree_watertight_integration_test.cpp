// Embree watertightness on every shipped room: rays from random points in the
// air of each mesh under scenes/ (loaded as `rassl simulate` loads them) all
// hit a surface.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "sim/acoustics/embree_scene.h"
#include "sim/mesh/mesh_checks.h"
#include "sim/mesh/mesh_loader.h"

namespace rassl::sim {
namespace {

constexpr int kRaysPerRoom = 10000;
// Sources and arrays stand at least this far from surfaces in the scenes.
constexpr double kClearance = 0.05;

// Every mesh file shipped under scenes/, sorted (the test's own order).
std::vector<std::filesystem::path> ShippedMeshes() {
  std::vector<std::filesystem::path> meshes;
  const std::filesystem::path scenes = std::filesystem::path(RASSL_SOURCE_DIR) / "scenes";
  for (const auto& entry : std::filesystem::recursive_directory_iterator(scenes)) {
    const std::string extension = entry.path().extension().string();
    if (entry.is_regular_file() && (extension == ".obj" || extension == ".ply" ||
                                    extension == ".stl" || extension == ".gltf")) {
      meshes.push_back(entry.path());
    }
  }
  std::sort(meshes.begin(), meshes.end());
  return meshes;
}

TEST(EmbreeWatertight, RaysFromInsideEveryShippedRoomAllHit) {
  const std::vector<std::filesystem::path> meshes = ShippedMeshes();
  ASSERT_FALSE(meshes.empty()) << "no room meshes under scenes/";
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (const std::filesystem::path& path : meshes) {
    SCOPED_TRACE(path.string());
    const TriangleMesh mesh = LoadMesh(path);
    CheckClosed(mesh, path.string());
    const EmbreeScene scene(mesh);
    const Eigen::AlignedBox3d bounds = mesh.Bounds();
    int escapes = 0;
    for (int i = 0; i < kRaysPerRoom; ++i) {
      // A random point in the air (rejection sampling) and a uniform direction.
      Eigen::Vector3d origin;
      do {
        for (int k = 0; k < 3; ++k) origin[k] = bounds.min()[k] + unit(rng) * bounds.sizes()[k];
      } while (!IsInAir(mesh, origin, kClearance));
      Eigen::Vector3d direction;
      do {
        direction = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
      } while (direction.norm() < 1e-6);
      direction.normalize();
      if (!scene.ClosestHit(origin, direction, 0.0, std::numeric_limits<double>::infinity())) {
        ++escapes;
        if (escapes <= 5) {
          ADD_FAILURE() << "ray from " << origin.transpose() << " along " << direction.transpose()
                        << " escaped";
        }
      }
    }
    EXPECT_EQ(escapes, 0);
  }
}

}  // namespace
}  // namespace rassl::sim
