// The beam-pruned image search against the exhaustive reference on random
// rooms with obstacles: every path found (recall 1 per order, the same
// lengths), no path added; the image tree reused for many receivers gives
// the same paths as a fresh search; walls tiled into many coplanar
// triangles with their own materials reflect like one wall, each reflection
// taking the material of the tile it hits.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <utility>
#include <vector>

#include "sim/acoustics/image_sources.h"
#include "sim/mesh/mesh_builders.h"
#include "sim/mesh/mesh_checks.h"
#include "tests/sim/image_source_rooms.h"

namespace rassl::sim {
namespace {

// Lengths come from the same image positions in double (the beam only
// prunes, it computes nothing of a path): equal to rounding.
constexpr double kLengthTolerance = 1e-9;
// Sources and receivers stand this far from surfaces: generic positions, no
// path within Embree's float precision of an edge.
constexpr double kClearance = 0.15;

// The reference: every image, and Embree's answer for every leg.
ImageSourceOptions Exhaustive() {
  ImageSourceOptions options;
  options.search = ImageSearch::kExhaustive;
  options.exact_visibility = false;
  return options;
}

// (order, length) of every path, sorted.
std::vector<std::pair<int, double>> OrdersAndLengths(const std::vector<SpecularPath>& paths) {
  std::vector<std::pair<int, double>> out;
  for (const SpecularPath& path : paths) out.emplace_back(path.order, path.length);
  std::sort(out.begin(), out.end());
  return out;
}

// A random box room with 1-4 boxes on a grid (no overlaps), or the L room
// with one box.
TriangleMesh RandomRoom(std::mt19937_64& rng, int trial) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  if (trial % 3 == 2) {
    TriangleMesh room = test_rooms::LRoom();
    const double x = 0.8 + 2.0 * unit(rng), y = 0.8 + 2.0 * unit(rng);
    AppendMesh(room, MakeBox({x, y, 0.3 * unit(rng) + 0.002},
                             {x + 0.4 + 0.6 * unit(rng), y + 0.4 + 0.6 * unit(rng), 1.9}, "box",
                             Facing::kOutward));
    return room;
  }
  const Eigen::Vector3d size(5 + 4 * unit(rng), 4 + 4 * unit(rng), 2.5 + unit(rng));
  TriangleMesh room = MakeBox(Eigen::Vector3d::Zero(), size, kRoomSideNames, Facing::kInward);
  const int boxes = 1 + static_cast<int>(unit(rng) * 4);
  for (int b = 0; b < boxes; ++b) {
    // Box b in its own quarter of the floor plan.
    const double x0 = (b % 2) * size.x() / 2 + 0.5, y0 = (b / 2) * size.y() / 2 + 0.5;
    const double wx = 0.3 + (size.x() / 2 - 1.5) * unit(rng);
    const double wy = 0.3 + (size.y() / 2 - 1.5) * unit(rng);
    const double z0 = unit(rng) < 0.5 ? 0.002 : 0.3 + unit(rng);
    AppendMesh(room, MakeBox({x0, y0, z0}, {x0 + wx, y0 + wy, z0 + 0.3 + unit(rng)}, "box",
                             Facing::kOutward));
  }
  return room;
}

TEST(ImageSourcesBeam, FindsEveryPathOfTheExhaustiveSearchOnRandomRoomsWithObstacles) {
  constexpr int kTrials = 90;
  constexpr int kMaxOrder = 4;
  std::mt19937_64 rng(131);
  std::vector<int64_t> reference_by_order(kMaxOrder + 1, 0), found_by_order(kMaxOrder + 1, 0);
  int64_t reference_candidates = 0, beam_candidates = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const TriangleMesh room = RandomRoom(rng, trial);
    const ImageSourceSolver reference(room, Exhaustive());
    const ImageSourceSolver beam(room);
    const Eigen::Vector3d source = test_rooms::RandomAirPoint(beam.mesh(), rng, kClearance);
    const Eigen::Vector3d receiver = test_rooms::RandomAirPoint(beam.mesh(), rng, kClearance);
    const int order = trial % 3 == 2 ? kMaxOrder : 3;
    ImageSourceStats reference_stats, beam_stats;
    const auto expected =
        OrdersAndLengths(reference.FindPaths(source, receiver, order, &reference_stats));
    const auto actual = OrdersAndLengths(beam.FindPaths(source, receiver, order, &beam_stats));
    SCOPED_TRACE(testing::Message()
                 << "trial " << trial << " faces " << beam.faces().size() << " source "
                 << source.transpose() << " receiver " << receiver.transpose());
    ASSERT_EQ(actual.size(), expected.size());
    for (size_t i = 0; i < actual.size(); ++i) {
      EXPECT_EQ(actual[i].first, expected[i].first) << "path " << i;
      EXPECT_NEAR(actual[i].second, expected[i].second, kLengthTolerance) << "path " << i;
    }
    for (const auto& [o, length] : expected) ++reference_by_order[o];
    for (const auto& [o, length] : actual) ++found_by_order[o];
    EXPECT_LE(beam_stats.candidates, reference_stats.candidates);
    reference_candidates += reference_stats.candidates;
    beam_candidates += beam_stats.candidates;
  }
  // Recall per order, and the pruning, as a record of the run.
  for (int o = 0; o <= kMaxOrder; ++o) {
    std::printf("order %d: %lld of %lld reference paths\n", o,
                static_cast<long long>(found_by_order[o]),
                static_cast<long long>(reference_by_order[o]));
    EXPECT_EQ(found_by_order[o], reference_by_order[o]) << "order " << o;
  }
  std::printf("candidates: beam %lld, exhaustive %lld\n", static_cast<long long>(beam_candidates),
              static_cast<long long>(reference_candidates));
  // Not vacuous: the rooms have paths of every order, and the beam prunes.
  for (int o = 1; o <= kMaxOrder; ++o) EXPECT_GT(reference_by_order[o], 0) << "order " << o;
  EXPECT_LT(2 * beam_candidates, reference_candidates);
}

// Rooms of more than 64 faces choose the last reflection's faces plane by
// plane (sim/acoustics/image_sources.cpp): furnished rooms of 12 boxes (78 faces)
// against the exhaustive search.
TEST(ImageSourcesBeam, FindsEveryPathOfTheExhaustiveSearchInRoomsOfManyFaces) {
  std::mt19937_64 rng(136);
  int64_t paths = 0;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    const TriangleMesh room = test_rooms::FurnishedRoom(12, seed);
    const ImageSourceSolver reference(room, Exhaustive());
    const ImageSourceSolver beam(room);
    ASSERT_GT(beam.faces().size(), 64u);
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector3d source = test_rooms::RandomAirPoint(beam.mesh(), rng, kClearance);
      const Eigen::Vector3d receiver = test_rooms::RandomAirPoint(beam.mesh(), rng, kClearance);
      const auto expected = OrdersAndLengths(reference.FindPaths(source, receiver, 3));
      const auto actual = OrdersAndLengths(beam.FindPaths(source, receiver, 3));
      SCOPED_TRACE(testing::Message() << "seed " << seed << " source " << source.transpose()
                                      << " receiver " << receiver.transpose());
      ASSERT_EQ(actual.size(), expected.size());
      for (size_t i = 0; i < actual.size(); ++i) {
        EXPECT_EQ(actual[i].first, expected[i].first) << "path " << i;
        EXPECT_NEAR(actual[i].second, expected[i].second, kLengthTolerance) << "path " << i;
      }
      paths += static_cast<int64_t>(expected.size());
    }
  }
  EXPECT_GT(paths, 100);
}

TEST(ImageSourcesBeam, ReusedImageTreeGivesTheSamePathsForEveryReceiver) {
  const TriangleMesh room = test_rooms::FurnishedRoom(6, 3);
  for (const ImageSearch search : {ImageSearch::kBeam, ImageSearch::kExhaustive}) {
    ImageSourceOptions options;
    options.search = search;
    const ImageSourceSolver solver(room, options);
    std::mt19937_64 rng(132);
    const Eigen::Vector3d source = test_rooms::RandomAirPoint(solver.mesh(), rng, kClearance);
    const ImageTree tree = solver.BuildImageTree(source, 3);
    EXPECT_EQ(tree.source(), source);
    EXPECT_EQ(tree.max_order(), 3);
    int paths = 0;
    for (int k = 0; k < 6; ++k) {
      const Eigen::Vector3d receiver = test_rooms::RandomAirPoint(solver.mesh(), rng, kClearance);
      ImageSourceStats fresh_stats, reused_stats;
      const std::vector<SpecularPath> fresh = solver.FindPaths(source, receiver, 3, &fresh_stats);
      const std::vector<SpecularPath> reused = solver.FindPaths(tree, receiver, &reused_stats);
      ASSERT_EQ(reused.size(), fresh.size()) << "receiver " << receiver.transpose();
      for (size_t i = 0; i < fresh.size(); ++i) {
        EXPECT_EQ(reused[i].faces, fresh[i].faces) << "path " << i;
        EXPECT_EQ(reused[i].surfaces, fresh[i].surfaces) << "path " << i;
        EXPECT_EQ(reused[i].length, fresh[i].length) << "path " << i;
        EXPECT_EQ(reused[i].points, fresh[i].points) << "path " << i;
      }
      // Without a max_path_length, the reused tree visits its every image; a
      // fresh beam search also skips last reflections its receiver cannot
      // see. Both trace back the same images: the tree keeps the beams.
      EXPECT_EQ(reused_stats.candidates, tree.size());
      EXPECT_LE(fresh_stats.candidates, tree.size());
      EXPECT_EQ(reused_stats.traced, fresh_stats.traced);
      if (search == ImageSearch::kExhaustive) {
        EXPECT_EQ(fresh_stats.candidates, tree.size());
        EXPECT_EQ(fresh_stats.traced, tree.size());
      } else {
        EXPECT_LT(2 * fresh_stats.traced, tree.size());  // the beam's test skips most images
      }
      paths += static_cast<int>(fresh.size());
    }
    EXPECT_GT(paths, 6);
  }
}

// Reciprocity: a tree built at the receiver tells which face sequences
// each source may reach it by, and the paths traced along them from the
// source are a fresh search's from that source, in its order, to the last
// bit. Random rooms with obstacles (some with more faces that can block a
// leg than exact visibility takes, so Embree's legs too), a room of tiles
// with their own surfaces, and (below) the shipped moving benchmark, whose
// round-number positions put legs exactly on edges.
TEST(ImageSourcesBeam, ATreeAtTheReceiverGivesTheSourcesPathsTurnedRound) {
  constexpr int kTrials = 45;
  std::mt19937_64 rng(134);
  int64_t paths = 0, edge_paths = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const TriangleMesh room =
        trial == 0 ? test_rooms::TiledBox({0, 0, 0}, {6, 5, 3}, 4, true) : RandomRoom(rng, trial);
    const ImageSourceSolver solver(room);
    const Eigen::Vector3d receiver = test_rooms::RandomAirPoint(solver.mesh(), rng, kClearance);
    const int order = trial % 3 == 2 ? 4 : 3;
    const ImageTree tree = solver.BuildImageTree(receiver, order);
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d source = test_rooms::RandomAirPoint(solver.mesh(), rng, kClearance);
      ImageSourceStats fresh_stats, turned_stats;
      const std::vector<SpecularPath> fresh =
          solver.FindPaths(source, receiver, order, &fresh_stats);
      const std::vector<SpecularPath> turned =
          solver.FindPathsToTreeSource(source, tree, &turned_stats);
      SCOPED_TRACE(testing::Message() << "trial " << trial << " source " << source.transpose()
                                      << " receiver " << receiver.transpose());
      ASSERT_EQ(turned.size(), fresh.size());
      for (size_t i = 0; i < fresh.size(); ++i) {
        EXPECT_EQ(turned[i].order, fresh[i].order) << "path " << i;
        EXPECT_EQ(turned[i].faces, fresh[i].faces) << "path " << i;
        EXPECT_EQ(turned[i].surfaces, fresh[i].surfaces) << "path " << i;
        EXPECT_EQ(turned[i].length, fresh[i].length) << "path " << i;
        EXPECT_EQ(turned[i].points, fresh[i].points) << "path " << i;
      }
      EXPECT_EQ(turned_stats.edge_duplicates, fresh_stats.edge_duplicates);
      paths += static_cast<int64_t>(fresh.size());
      edge_paths += fresh_stats.edge_duplicates;
    }
  }
  EXPECT_GT(paths, 2000);  // not vacuous
  std::printf("reciprocity: %lld paths, %lld edge duplicates\n", static_cast<long long>(paths),
              static_cast<long long>(edge_paths));
}

TEST(ImageSourcesBeam, ReusedTreeFiltersByMaxPathLengthExactly) {
  ImageSourceOptions options;
  options.max_path_length = 14.0;
  const TriangleMesh room = test_rooms::RoomWithBox();
  const ImageSourceSolver solver(room, options);
  const ImageSourceSolver unlimited(room);
  std::mt19937_64 rng(133);
  const Eigen::Vector3d source = test_rooms::RandomAirPoint(solver.mesh(), rng, kClearance);
  const ImageTree tree = solver.BuildImageTree(source, 4);
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d receiver = test_rooms::RandomAirPoint(solver.mesh(), rng, kClearance);
    const auto fresh = OrdersAndLengths(solver.FindPaths(source, receiver, 4));
    const auto reused = OrdersAndLengths(solver.FindPaths(tree, receiver));
    EXPECT_EQ(reused, fresh) << "receiver " << receiver.transpose();
    for (const auto& [order, length] : reused) EXPECT_LE(length, options.max_path_length);
    // And from a tree at the receiver, by reciprocity.
    const auto turned =
        OrdersAndLengths(solver.FindPathsToTreeSource(source, solver.BuildImageTree(receiver, 4)));
    EXPECT_EQ(turned, fresh) << "receiver " << receiver.transpose();
    // Not vacuous: the limit drops paths.
    EXPECT_LT(fresh.size(), unlimited.FindPaths(source, receiver, 4).size());
  }
}

// Whether p (on the triangle's plane) is in triangle t: the three
// sub-triangles' areas add up to the triangle's own (an independent test).
bool InTriangle(const TriangleMesh& mesh, int t, const Eigen::Vector3d& p) {
  const Eigen::Vector3i& tri = mesh.triangles[t];
  const Eigen::Vector3d &a = mesh.vertices[tri[0]], &b = mesh.vertices[tri[1]],
                        &c = mesh.vertices[tri[2]];
  const auto area = [](const Eigen::Vector3d& x, const Eigen::Vector3d& y,
                       const Eigen::Vector3d& z) { return 0.5 * (y - x).cross(z - x).norm(); };
  return area(p, b, c) + area(a, p, c) + area(a, b, p) <= area(a, b, c) * (1.0 + 1e-9);
}

TEST(ImageSourcesBeam, TiledWallsReflectLikeOneWallWithEachTilesMaterial) {
  // 972 tiles with their own surfaces: six planar faces, the shoebox's 129
  // paths at order 4, each reflection's surface that of the tile holding its
  // point.
  const Eigen::Vector3d size(7, 7, 3);
  const TriangleMesh tiled = test_rooms::TiledBox(Eigen::Vector3d::Zero(), size, 9, true);
  ASSERT_EQ(tiled.triangles.size(), 972u);
  ASSERT_EQ(tiled.surface_names.size(), 972u);
  const ImageSourceSolver solver(tiled);
  const ImageSourceSolver plain(
      MakeBox(Eigen::Vector3d::Zero(), size, kRoomSideNames, Facing::kInward));
  ASSERT_EQ(solver.faces().size(), 6u);
  std::mt19937_64 rng(134);
  int reflections = 0;
  for (int trial = 0; trial < 4; ++trial) {
    const Eigen::Vector3d source = test_rooms::RandomAirPoint(plain.mesh(), rng, kClearance);
    const Eigen::Vector3d receiver = test_rooms::RandomAirPoint(plain.mesh(), rng, kClearance);
    const std::vector<SpecularPath> paths = solver.FindPaths(source, receiver, 4);
    EXPECT_EQ(paths.size(), 129u);
    EXPECT_EQ(OrdersAndLengths(paths).size(),
              OrdersAndLengths(plain.FindPaths(source, receiver, 4)).size());
    const auto tiled_lengths = OrdersAndLengths(paths);
    const auto plain_lengths = OrdersAndLengths(plain.FindPaths(source, receiver, 4));
    for (size_t i = 0; i < std::min(tiled_lengths.size(), plain_lengths.size()); ++i) {
      EXPECT_NEAR(tiled_lengths[i].second, plain_lengths[i].second, kLengthTolerance);
    }
    for (const SpecularPath& path : paths) {
      for (int i = 0; i < path.order; ++i) {
        const Eigen::Vector3d& q = path.points[i + 1];
        std::vector<int> holding;
        for (int t : solver.faces()[path.faces[i]].triangles) {
          if (InTriangle(solver.mesh(), t, q))
            holding.push_back(solver.mesh().triangle_surfaces[t]);
        }
        ASSERT_FALSE(holding.empty()) << q.transpose();
        EXPECT_NE(std::find(holding.begin(), holding.end(), path.surfaces[i]), holding.end())
            << "reflection at " << q.transpose() << " took surface " << path.surfaces[i];
        ++reflections;
      }
    }
  }
  EXPECT_GT(reflections, 400);
}

}  // namespace
}  // namespace rassl::sim
