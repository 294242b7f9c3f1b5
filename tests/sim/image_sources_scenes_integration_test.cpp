// ImageSourceSolver on every shipped room under scenes/, loaded as `rassl
// simulate` loads it: paths exist, obey the law of reflection, and run
// through the air.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <random>
#include <vector>

#include "sim/acoustics/image_sources.h"
#include "sim/mesh/mesh_checks.h"
#include "sim/mesh/mesh_loader.h"

namespace rassl::sim {
namespace {

// Unit-vector comparisons in double (see image_sources_property_test.cpp).
constexpr double kAngleTolerance = 1e-9;
// Sources and arrays in the scenes stand well clear of surfaces.
constexpr double kClearance = 0.3;
constexpr int kOrder = 3;
constexpr int kPairsPerRoom = 4;
constexpr int kSamplesPerLeg = 8;

std::vector<std::filesystem::path> ShippedObjMeshes() {
  std::vector<std::filesystem::path> meshes;
  const std::filesystem::path scenes = std::filesystem::path(RASSL_SOURCE_DIR) / "scenes";
  for (const auto& entry : std::filesystem::recursive_directory_iterator(scenes)) {
    if (entry.is_regular_file() && entry.path().extension() == ".obj") {
      meshes.push_back(entry.path());
    }
  }
  std::sort(meshes.begin(), meshes.end());
  return meshes;
}

Eigen::Vector3d RandomAirPoint(const TriangleMesh& mesh, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::AlignedBox3d bounds = mesh.Bounds();
  for (;;) {
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) p[k] = bounds.min()[k] + unit(rng) * bounds.sizes()[k];
    if (IsInAir(mesh, p, kClearance)) return p;
  }
}

TEST(ImageSourcesOnShippedRooms, PathsObeyTheReflectionLawAndStayInTheAir) {
  const std::vector<std::filesystem::path> meshes = ShippedObjMeshes();
  ASSERT_FALSE(meshes.empty()) << "no room meshes under scenes/";
  std::mt19937_64 rng(41);
  for (const std::filesystem::path& path : meshes) {
    SCOPED_TRACE(path.string());
    const ImageSourceSolver solver(LoadMesh(path));
    const TriangleMesh& mesh = solver.mesh();
    int64_t found = 0;
    for (int pair = 0; pair < kPairsPerRoom; ++pair) {
      const Eigen::Vector3d source = RandomAirPoint(mesh, rng);
      const Eigen::Vector3d receiver = RandomAirPoint(mesh, rng);
      ImageSourceStats stats;
      const std::vector<SpecularPath> paths = solver.FindPaths(source, receiver, kOrder, &stats);
      found += stats.valid;
      for (const SpecularPath& p : paths) {
        SCOPED_TRACE(testing::Message() << "source " << source.transpose() << " receiver "
                                        << receiver.transpose() << " order " << p.order);
        // The law of reflection at each reflection point.
        for (int i = 0; i < p.order; ++i) {
          const Eigen::Vector3d& n = solver.faces()[p.faces[i]].normal;
          const Eigen::Vector3d& q = p.points[i + 1];
          const Eigen::Vector3d in = (p.points[i] - q).normalized();
          const Eigen::Vector3d out = (p.points[i + 2] - q).normalized();
          EXPECT_GT(in.dot(n), 0.0);
          EXPECT_NEAR(in.dot(n), out.dot(n), kAngleTolerance);
          EXPECT_LT((in + out).cross(n).norm(), kAngleTolerance);
        }
        // Every leg in the air.
        for (size_t i = 0; i + 1 < p.points.size(); ++i) {
          for (int k = 1; k < kSamplesPerLeg; ++k) {
            const double t = static_cast<double>(k) / kSamplesPerLeg;
            const Eigen::Vector3d x = (1 - t) * p.points[i] + t * p.points[i + 1];
            EXPECT_TRUE(IsInAir(mesh, x, 0.0)) << "leg " << i << " at " << x.transpose();
          }
        }
      }
    }
    // Every room has first-order paths at least (its floor and ceiling).
    EXPECT_GT(found, kPairsPerRoom);
  }
}

}  // namespace
}  // namespace rassl::sim
