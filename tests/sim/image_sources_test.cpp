// ImageSourceSolver on shoeboxes against the closed-form Allen-Berkley image
// lattice (as pyroomacoustics' image_source_shoebox enumerates it).
#include "sim/acoustics/image_sources.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "core/error.h"
#include "sim/mesh/mesh_builders.h"
#include "sim/mesh/mesh_checks.h"

namespace rassl::sim {
namespace {

// Image positions come from plane reflections in double; a few ulps of
// rounding per reflection in a room of metres stay far below 1e-9 m.
constexpr double kImageTolerance = 1e-9;

struct LatticeImage {
  Eigen::Vector3d position;
  int order = 0;
};

// The images of `source` in the box [0, size] with |i| + |j| + |k| <= max_order:
// along each axis, index n puts the image at n L + s (n even) or n L + L - s (n odd).
std::vector<LatticeImage> ShoeboxLattice(const Eigen::Vector3d& source, const Eigen::Vector3d& size,
                                         int max_order) {
  std::vector<LatticeImage> images;
  for (int i = -max_order; i <= max_order; ++i) {
    for (int j = -max_order; j <= max_order; ++j) {
      for (int k = -max_order; k <= max_order; ++k) {
        const int n[3] = {i, j, k};
        const int order = std::abs(i) + std::abs(j) + std::abs(k);
        if (order > max_order) continue;
        LatticeImage image;
        image.order = order;
        for (int d = 0; d < 3; ++d) {
          const double step = std::abs(n[d]) % 2 == 1 ? size[d] - source[d] : source[d];
          image.position[d] = n[d] * size[d] + step;
        }
        images.push_back(image);
      }
    }
  }
  return images;
}

// The image a path comes from: along its first leg, at the path's length.
Eigen::Vector3d FinalImage(const SpecularPath& path) {
  const Eigen::Vector3d& receiver = path.points[0];
  return receiver + path.length * (path.points[1] - receiver).normalized();
}

struct RandomShoebox {
  Eigen::Vector3d size, source, receiver;
};

// A random box 3-9 x 3-9 x 2.4-4 m and two points in its inner 80 %.
RandomShoebox MakeRandomShoebox(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  RandomShoebox box;
  box.size = Eigen::Vector3d(3 + 6 * unit(rng), 3 + 6 * unit(rng), 2.4 + 1.6 * unit(rng));
  for (int d = 0; d < 3; ++d) {
    box.source[d] = box.size[d] * (0.1 + 0.8 * unit(rng));
    box.receiver[d] = box.size[d] * (0.1 + 0.8 * unit(rng));
  }
  return box;
}

TEST(ImageSources, ShoeboxMatchesClosedFormLattice) {
  std::mt19937_64 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    const RandomShoebox box = MakeRandomShoebox(rng);
    const ImageSourceSolver solver(
        MakeBox(Eigen::Vector3d::Zero(), box.size, kRoomSideNames, Facing::kInward));
    ASSERT_EQ(solver.faces().size(), 6u) << "a box has six planar faces";
    const int max_order = 4;
    const std::vector<SpecularPath> paths = solver.FindPaths(box.source, box.receiver, max_order);
    const std::vector<LatticeImage> lattice = ShoeboxLattice(box.source, box.size, max_order);
    SCOPED_TRACE(testing::Message()
                 << "trial " << trial << " box " << box.size.transpose() << " source "
                 << box.source.transpose() << " receiver " << box.receiver.transpose());
    ASSERT_EQ(paths.size(), lattice.size());

    // One-to-one: each path's image is a lattice image of the same order.
    std::vector<bool> used(lattice.size(), false);
    for (const SpecularPath& path : paths) {
      const Eigen::Vector3d image = path.order == 0 ? path.points.back() : FinalImage(path);
      int match = -1;
      for (size_t i = 0; i < lattice.size(); ++i) {
        if (!used[i] && (lattice[i].position - image).norm() < kImageTolerance) {
          match = static_cast<int>(i);
          break;
        }
      }
      ASSERT_GE(match, 0) << "path of order " << path.order << " from image " << image.transpose()
                          << " is not in the lattice";
      used[match] = true;
      EXPECT_EQ(path.order, lattice[match].order) << image.transpose();
      EXPECT_NEAR(path.length, (lattice[match].position - box.receiver).norm(), kImageTolerance)
          << image.transpose();
    }
  }
}

TEST(ImageSources, ShoeboxCumulativeCountsAre7_25_63_129) {
  const int kExpected[] = {1, 7, 25, 63, 129};
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    const RandomShoebox box = MakeRandomShoebox(rng);
    const ImageSourceSolver solver(
        MakeBox(Eigen::Vector3d::Zero(), box.size, kRoomSideNames, Facing::kInward));
    for (int max_order = 0; max_order <= 4; ++max_order) {
      ImageSourceStats stats;
      const std::vector<SpecularPath> paths =
          solver.FindPaths(box.source, box.receiver, max_order, &stats);
      EXPECT_EQ(static_cast<int>(paths.size()), kExpected[max_order])
          << "order " << max_order << " box " << box.size.transpose() << " source "
          << box.source.transpose() << " receiver " << box.receiver.transpose();
      EXPECT_EQ(stats.valid, static_cast<int64_t>(paths.size()));
      EXPECT_GE(stats.candidates, stats.valid);
    }
  }
}

// The number of image sequences in the box [0, size] that the DFS rule
// allows (a face reflects an image only if the image is strictly on its air
// side, never the face that made it), counted on coordinates alone.
int64_t CountShoeboxCandidates(const Eigen::Vector3d& image, const Eigen::Vector3d& size,
                               int last_side, int remaining) {
  int64_t count = 1;
  if (remaining == 0) return count;
  for (int side = 0; side < 6; ++side) {
    const int axis = side / 2;
    const bool at_max = side % 2 == 1;
    const double distance = at_max ? size[axis] - image[axis] : image[axis];
    if (side == last_side || distance <= 0.0) continue;
    Eigen::Vector3d child = image;
    child[axis] = at_max ? 2 * size[axis] - image[axis] : -image[axis];
    count += CountShoeboxCandidates(child, size, side, remaining - 1);
  }
  return count;
}

TEST(ImageSources, ShoeboxCandidatesAreTheImagesTheDfsRuleAllows) {
  // The exhaustive search tries exactly these; the beam search a subset of
  // them, with the same paths. The reference asks Embree about every leg;
  // the beam search's exact visibility asks it about none in a convex room,
  // whose walls no leg can cross.
  ImageSourceOptions exhaustive;
  exhaustive.search = ImageSearch::kExhaustive;
  exhaustive.exact_visibility = false;
  std::mt19937_64 rng(4);
  for (int trial = 0; trial < 5; ++trial) {
    const RandomShoebox box = MakeRandomShoebox(rng);
    const TriangleMesh room =
        MakeBox(Eigen::Vector3d::Zero(), box.size, kRoomSideNames, Facing::kInward);
    const ImageSourceSolver reference(room, exhaustive);
    const ImageSourceSolver beam(room);
    for (int max_order = 0; max_order <= 4; ++max_order) {
      ImageSourceStats stats, beam_stats;
      reference.FindPaths(box.source, box.receiver, max_order, &stats);
      EXPECT_EQ(stats.candidates, CountShoeboxCandidates(box.source, box.size, -1, max_order))
          << "order " << max_order << " box " << box.size.transpose();
      EXPECT_GT(stats.embree_queries, 0);
      beam.FindPaths(box.source, box.receiver, max_order, &beam_stats);
      EXPECT_LE(beam_stats.candidates, stats.candidates) << "order " << max_order;
      EXPECT_EQ(beam_stats.valid, stats.valid) << "order " << max_order;
      EXPECT_EQ(beam_stats.embree_queries, 0) << "order " << max_order;
    }
  }
}

TEST(ImageSources, CapCandidatesIsRefusedNamingIt) {
  // A shoebox at order 4 tries 321 candidates exhaustively (7 + 30 + ...):
  // a cap of 100 stops the search with an error, in both searches and in the
  // tree, instead of running on as faces^order would.
  const TriangleMesh room =
      MakeBox(Eigen::Vector3d::Zero(), Eigen::Vector3d(7, 5, 3), kRoomSideNames, Facing::kInward);
  const Eigen::Vector3d source(2, 1.5, 1.2);
  const Eigen::Vector3d receiver(5, 3.5, 1.6);
  for (const ImageSearch search : {ImageSearch::kExhaustive, ImageSearch::kBeam}) {
    ImageSourceOptions options;
    options.search = search;
    options.max_candidates = 100;
    const ImageSourceSolver solver(room, options);
    EXPECT_NO_THROW(solver.FindPaths(source, receiver, 2));  // 37 candidates at most
    try {
      solver.FindPaths(source, receiver, 4);
      ADD_FAILURE() << "the cap was not applied";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("more than 100 image candidates"), std::string::npos)
          << e.what();
    }
    EXPECT_THROW(solver.BuildImageTree(source, 4), Error);
  }
  ImageSourceOptions bad;
  bad.max_candidates = 0;
  EXPECT_FALSE(bad.IsValid());
}

TEST(ImageSources, PathPointsRunFromReceiverToSource) {
  const ImageSourceSolver solver(
      MakeBox(Eigen::Vector3d::Zero(), Eigen::Vector3d(5, 4, 3), kRoomSideNames, Facing::kInward));
  const Eigen::Vector3d source(1, 1, 1), receiver(4, 3, 2);
  for (const SpecularPath& path : solver.FindPaths(source, receiver, 3)) {
    ASSERT_EQ(path.points.size(), static_cast<size_t>(path.order + 2));
    ASSERT_EQ(path.faces.size(), static_cast<size_t>(path.order));
    ASSERT_EQ(path.surfaces.size(), static_cast<size_t>(path.order));
    EXPECT_EQ(path.points.front(), receiver);
    EXPECT_EQ(path.points.back(), source);
    // The length from images equals the sum of the legs.
    double legs = 0.0;
    for (size_t i = 0; i + 1 < path.points.size(); ++i) {
      legs += (path.points[i + 1] - path.points[i]).norm();
    }
    EXPECT_NEAR(path.length, legs, kImageTolerance) << "order " << path.order;
    for (size_t i = 0; i < path.faces.size(); ++i) {
      EXPECT_EQ(path.surfaces[i], solver.faces()[path.faces[i]].surface);
    }
  }
}

TEST(ImageSources, MaxPathLengthDropsExactlyTheLongerPaths) {
  const ImageSourceSolver full(
      MakeBox(Eigen::Vector3d::Zero(), Eigen::Vector3d(5, 4, 3), kRoomSideNames, Facing::kInward));
  ImageSourceOptions options;
  options.max_path_length = 12.0;
  const ImageSourceSolver pruned(
      MakeBox(Eigen::Vector3d::Zero(), Eigen::Vector3d(5, 4, 3), kRoomSideNames, Facing::kInward),
      options);
  const Eigen::Vector3d source(1, 1, 1), receiver(4, 3, 2);
  ImageSourceStats full_stats, pruned_stats;
  const std::vector<SpecularPath> all = full.FindPaths(source, receiver, 4, &full_stats);
  const std::vector<SpecularPath> short_paths =
      pruned.FindPaths(source, receiver, 4, &pruned_stats);
  int expected = 0;
  for (const SpecularPath& path : all) expected += path.length <= options.max_path_length;
  EXPECT_EQ(static_cast<int>(short_paths.size()), expected);
  for (const SpecularPath& path : short_paths) EXPECT_LE(path.length, options.max_path_length);
  EXPECT_LT(pruned_stats.candidates, full_stats.candidates);
}

TEST(ImageSources, ConcurrentQueriesMatchSerialOnes) {
  // FindPaths is const and shares one Embree scene: threads must see what a
  // serial run sees, bit for bit.
  TriangleMesh room =
      MakeBox(Eigen::Vector3d::Zero(), Eigen::Vector3d(7, 6, 3), kRoomSideNames, Facing::kInward);
  AppendMesh(room, MakeBox({2, 2, 0.5}, {3, 3.5, 1.8}, "occluder", Facing::kOutward));
  const ImageSourceSolver solver(room);
  constexpr int kThreads = 4;
  constexpr int kQueriesPerThread = 6;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> queries;
  while (queries.size() < kThreads * kQueriesPerThread) {
    const Eigen::Vector3d a(0.3 + 6.4 * unit(rng), 0.3 + 5.4 * unit(rng), 0.3 + 2.4 * unit(rng));
    const Eigen::Vector3d b(0.3 + 6.4 * unit(rng), 0.3 + 5.4 * unit(rng), 0.3 + 2.4 * unit(rng));
    if (IsInAir(room, a, 0.2) && IsInAir(room, b, 0.2)) queries.emplace_back(a, b);
  }
  std::vector<std::vector<SpecularPath>> serial, parallel(queries.size());
  for (const auto& [a, b] : queries) serial.push_back(solver.FindPaths(a, b, 3));
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int i = t; i < static_cast<int>(queries.size()); i += kThreads) {
        parallel[i] = solver.FindPaths(queries[i].first, queries[i].second, 3);
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (size_t i = 0; i < queries.size(); ++i) {
    ASSERT_EQ(parallel[i].size(), serial[i].size()) << "query " << i;
    for (size_t j = 0; j < serial[i].size(); ++j) {
      EXPECT_EQ(parallel[i][j].length, serial[i][j].length) << "query " << i << " path " << j;
      EXPECT_EQ(parallel[i][j].faces, serial[i][j].faces) << "query " << i << " path " << j;
    }
  }
}

TEST(ImageSourcesDeathTest, NonFiniteEndpointsAbort) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const ImageSourceSolver solver(
      MakeBox(Eigen::Vector3d::Zero(), Eigen::Vector3d(5, 4, 3), kRoomSideNames, Facing::kInward));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_DEATH(solver.FindPaths({nan, 1, 1}, {2, 2, 2}, 2), "source");
  EXPECT_DEATH(solver.FindPaths({1, 1, 1}, {2, nan, 2}, 2), "receiver");
  EXPECT_DEATH(solver.FindPaths({1, 1, 1}, {2, 2, 2}, -1), "max_order");
}

}  // namespace
}  // namespace rassl::sim
