// The shipped benchmarks put their sources and arrays at round, symmetric
// positions, where some specular paths pass exactly through an interior edge
// or corner of the room (the truth once lacked them). A path through an
// interior edge is the limit of the paths on either side of it, so every path
// at the exact positions has its own twin (same order, length within the
// nudge) at generic positions a hair away: none is counted twice, none is
// made up. The reverse does not hold at an exterior edge: a reflection exactly
// on the rim of an obstacle is diffraction and dropped, while on one side of
// it the path exists (the classroom's lectern: 73 paths exact, 75 on one
// side). Where no reflection meets an exterior edge the counts are equal.
// Not yet held: in the obstacles scene 3 exact paths (orders 2-4) have no
// twin on some sides; a leg that grazes an obstacle's rim is left to Embree's
// float answer, which no robust predicate checks yet (issue 13).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "sim/acoustics/image_sources.h"
#include "sim/mesh/mesh_loader.h"

namespace rassl::sim {
namespace {

// 0.1 mm: generic (no edge within reach of a path's points in double) yet
// far too small to open or close a path by geometry in rooms of metres whose
// obstacles stand centimetres clear of the benchmark positions.
constexpr double kNudge = 1e-4;  // m

struct Benchmark {
  const char* mesh;
  Eigen::Vector3d source, array;
  bool equal_counts;  // no reflection exactly on an obstacle's rim
  bool twins;         // every exact path has a twin (see the obstacles scene above)
};

const Benchmark kBenchmarks[] = {
    {"scenes/classroom/classroom.obj", {4.5, 5.0, 1.2}, {2.0, 2.0, 0.6}, true, true},  // stationary
    {"scenes/classroom/classroom_obstacle.obj",
     {1.0, 3.5, 1.3},
     {3.0, 3.5, 0.6},
     false,
     true},                                                                      // hidden
    {"scenes/hidden/hidden.obj", {6.0, 3.0, 1.2}, {2.0, 3.0, 0.6}, true, true},  // partition
    {"scenes/l_room/l_room.obj", {6.5, 2.0, 1.2}, {2.0, 6.0, 1.0}, true, true},  // corner
    {"scenes/obstacles/obstacles.obj", {6.3, 3.0, 1.2}, {1.5, 3.0, 1.0}, false, false},
};

TEST(ImageSourceEdgesOnShippedScenes, ExactPositionsCountWhatNearbyGenericOnesCount) {
  std::mt19937_64 rng(135);
  std::normal_distribution<double> normal(0.0, 1.0);
  const auto nudge = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector3d(
        p + kNudge * Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized());
  };
  for (const Benchmark& b : kBenchmarks) {
    const TriangleMesh mesh = LoadMesh(std::filesystem::path(RASSL_SOURCE_DIR) / b.mesh);
    for (const ImageSearch search : {ImageSearch::kBeam, ImageSearch::kExhaustive}) {
      ImageSourceOptions options;
      options.search = search;
      const ImageSourceSolver solver(mesh, options);
      ImageSourceStats stats;
      const size_t exact = solver.FindPaths(b.source, b.array, 4, &stats).size();
      SCOPED_TRACE(testing::Message()
                   << b.mesh << (search == ImageSearch::kBeam ? " beam" : " exhaustive") << ": "
                   << exact << " paths, " << stats.edge_duplicates << " edge duplicates dropped");
      std::printf("%s %s: %zu paths at order <= 4, %lld edge duplicates dropped\n", b.mesh,
                  search == ImageSearch::kBeam ? "beam" : "exhaustive", exact,
                  static_cast<long long>(stats.edge_duplicates));
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d source = nudge(b.source), array = nudge(b.array);
        const std::vector<SpecularPath> nudged = solver.FindPaths(source, array, 4);
        SCOPED_TRACE(testing::Message() << "source " << source.transpose() << " array "
                                        << array.transpose() << ": " << nudged.size() << " paths");
        // One-to-one: each exact path takes the first unused twin.
        std::vector<bool> used(nudged.size(), false);
        for (const SpecularPath& path : solver.FindPaths(b.source, b.array, 4)) {
          bool matched = false;
          for (size_t i = 0; i < nudged.size() && !matched; ++i) {
            if (used[i] || nudged[i].order != path.order ||
                std::abs(nudged[i].length - path.length) > 3.0 * kNudge) {
              continue;
            }
            used[i] = matched = true;
          }
          if (b.twins) {
            EXPECT_TRUE(matched) << "order " << path.order << " length " << path.length
                                 << " has no twin";
          }
        }
        if (b.equal_counts) {
          EXPECT_EQ(nudged.size(), exact);
        }
      }
    }
  }
}

// A tree at a still array serves its moving source (rassl simulate does
// this): along the moving benchmark's legs, at its round-number positions,
// some legs pass exactly over the obstacle's rim, where a trace from the
// other end decides the tie otherwise (15 of its 160 sounding frames gained
// or lost a path when the tree's paths were turned round). Traced from the
// source's own images, they are a fresh search's to the bit.
TEST(ImageSourceEdgesOnShippedScenes, ATreeAtTheArrayGivesTheMovingBenchmarksPathsToTheBit) {
  const TriangleMesh mesh =
      LoadMesh(std::filesystem::path(RASSL_SOURCE_DIR) / "scenes/classroom/classroom_obstacle.obj");
  const ImageSourceSolver solver(mesh);
  const Eigen::Vector3d array(3.0, 3.5, 0.6);
  const ImageTree tree = solver.BuildImageTree(array, 4);
  const Eigen::Vector3d legs[2][2] = {{{1.0, 1.5, 1.3}, {1.0, 5.5, 1.3}},
                                      {{6.0, 5.5, 1.3}, {6.0, 1.5, 1.3}}};
  int paths = 0;
  for (const auto& leg : legs) {
    for (int k = 0; k < 80; ++k) {  // 20 s at 4 frames a second
      const Eigen::Vector3d source = leg[0] + (leg[1] - leg[0]) * (k / 80.0);
      const std::vector<SpecularPath> fresh = solver.FindPaths(source, array, 4);
      const std::vector<SpecularPath> turned = solver.FindPathsToTreeSource(source, tree);
      SCOPED_TRACE(testing::Message() << "source " << source.transpose());
      ASSERT_EQ(turned.size(), fresh.size());
      for (size_t i = 0; i < fresh.size(); ++i) {
        EXPECT_EQ(turned[i].faces, fresh[i].faces) << "path " << i;
        EXPECT_EQ(turned[i].surfaces, fresh[i].surfaces) << "path " << i;
        EXPECT_EQ(turned[i].points, fresh[i].points) << "path " << i;
        EXPECT_EQ(turned[i].length, fresh[i].length) << "path " << i;
      }
      paths += static_cast<int>(fresh.size());
    }
  }
  EXPECT_GT(paths, 160 * 60);
}

}  // namespace
}  // namespace rassl::sim
