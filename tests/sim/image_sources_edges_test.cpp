// Paths through edges: in a shoebox, a path through an interior edge (two
// walls meeting) or corner (three) is one lattice image, so it must be found
// exactly once, whatever order of the walls the search tries; a reflection
// exactly at an exterior edge (the rim of a box) is diffraction, not a
// specular path, while one just inside the rim is.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <vector>

#include "sim/acoustics/image_sources.h"
#include "sim/mesh/mesh_builders.h"

namespace rassl::sim {
namespace {

// Images are plane reflections in double: far below 1e-9 m of rounding.
constexpr double kImageTolerance = 1e-9;

// The closed-form images of `source` in the box [0, size] up to max_order
// (as in image_sources_test.cpp).
std::vector<Eigen::Vector3d> ShoeboxLattice(const Eigen::Vector3d& source,
                                            const Eigen::Vector3d& size, int max_order) {
  std::vector<Eigen::Vector3d> images;
  for (int i = -max_order; i <= max_order; ++i) {
    for (int j = -max_order; j <= max_order; ++j) {
      for (int k = -max_order; k <= max_order; ++k) {
        if (std::abs(i) + std::abs(j) + std::abs(k) > max_order) continue;
        const int n[3] = {i, j, k};
        Eigen::Vector3d image;
        for (int d = 0; d < 3; ++d) {
          const double step = std::abs(n[d]) % 2 == 1 ? size[d] - source[d] : source[d];
          image[d] = n[d] * size[d] + step;
        }
        images.push_back(image);
      }
    }
  }
  return images;
}

Eigen::Vector3d FinalImage(const SpecularPath& path) {
  if (path.order == 0) return path.points.back();
  const Eigen::Vector3d& receiver = path.points[0];
  return receiver + path.length * (path.points[1] - receiver).normalized();
}

// Every lattice image found by exactly one path, for both searches.
void ExpectEachLatticeImageOnce(const Eigen::Vector3d& size, const Eigen::Vector3d& source,
                                const Eigen::Vector3d& receiver, int* edge_duplicates) {
  const TriangleMesh room = MakeBox(Eigen::Vector3d::Zero(), size, kRoomSideNames, Facing::kInward);
  for (const ImageSearch search : {ImageSearch::kBeam, ImageSearch::kExhaustive}) {
    ImageSourceOptions options;
    options.search = search;
    const ImageSourceSolver solver(room, options);
    ImageSourceStats stats;
    const std::vector<SpecularPath> paths = solver.FindPaths(source, receiver, 4, &stats);
    const std::vector<Eigen::Vector3d> lattice = ShoeboxLattice(source, size, 4);
    SCOPED_TRACE(testing::Message()
                 << (search == ImageSearch::kBeam ? "beam" : "exhaustive") << " source "
                 << source.transpose() << " receiver " << receiver.transpose());
    EXPECT_EQ(paths.size(), lattice.size());
    std::vector<int> found(lattice.size(), 0);
    for (const SpecularPath& path : paths) {
      const Eigen::Vector3d image = FinalImage(path);
      bool matched = false;
      for (size_t i = 0; i < lattice.size() && !matched; ++i) {
        if ((lattice[i] - image).norm() < 1e3 * kImageTolerance) {
          ++found[i];
          matched = true;
        }
      }
      EXPECT_TRUE(matched) << "order " << path.order << " image " << image.transpose();
    }
    for (size_t i = 0; i < lattice.size(); ++i) {
      EXPECT_EQ(found[i], 1) << "lattice image " << lattice[i].transpose();
    }
    *edge_duplicates += static_cast<int>(stats.edge_duplicates);

    // The same from a tree at the receiver (reciprocity): the edge paths
    // found twice there too, the same one of each pair kept, to the bit.
    ImageSourceStats turned_stats;
    const std::vector<SpecularPath> turned =
        solver.FindPathsToTreeSource(source, solver.BuildImageTree(receiver, 4), &turned_stats);
    ASSERT_EQ(turned.size(), paths.size());
    EXPECT_EQ(turned_stats.edge_duplicates, stats.edge_duplicates);
    for (size_t i = 0; i < paths.size(); ++i) {
      EXPECT_EQ(turned[i].faces, paths[i].faces) << "path " << i;
      EXPECT_EQ(turned[i].points, paths[i].points) << "path " << i;
      EXPECT_EQ(turned[i].length, paths[i].length) << "path " << i;
    }
  }
}

TEST(ImageSourceEdges, PathThroughAnInteriorEdgeCountsOnce) {
  // Receiver (1, 2, 1) and source (1, 4, 1): the image across the west wall
  // and the floor, (-1, 4, -1), is seen through the point (0, 3, 0) on their
  // shared edge; both orders of the two walls reach it.
  int duplicates = 0;
  ExpectEachLatticeImageOnce({6, 6, 3}, {1, 4, 1}, {1, 2, 1}, &duplicates);
  EXPECT_GT(duplicates, 0) << "the edge path must have been found twice and merged";
}

TEST(ImageSourceEdges, PathThroughACornerCountsOnce) {
  // Receiver (1, 1, 1) and source (2, 2, 2): the image across three walls,
  // (-2, -2, -2), is seen through the corner (0, 0, 0).
  int duplicates = 0;
  ExpectEachLatticeImageOnce({6, 5, 3}, {2, 2, 2}, {1, 1, 1}, &duplicates);
  EXPECT_GT(duplicates, 0);
}

TEST(ImageSourceEdges, ShippedStationaryPositionsCountEveryLatticeImageOnce) {
  // The classroom benchmark's source and array in its 7 x 7 x 3 m shell
  // (without the lectern): the positions whose truth lacked edge paths.
  int duplicates = 0;
  ExpectEachLatticeImageOnce({7, 7, 3}, {4.5, 5.0, 1.2}, {2.0, 2.0, 0.6}, &duplicates);
}

// The order-1 paths off the top of the box [2, 3] x [2, 3] x [0.002, 1] from
// a source and receiver mirrored about x = x_reflection at 1.6 m.
int TopReflections(double x_reflection) {
  TriangleMesh room = MakeBox({0, 0, 0}, {6, 5, 3}, kRoomSideNames, Facing::kInward);
  AppendMesh(room, MakeBox({2, 2, 0.002}, {3, 3, 1}, "box", Facing::kOutward));
  const ImageSourceSolver solver(room);
  const Eigen::Vector3d source(x_reflection - 0.5, 2.5, 1.6),
      receiver(x_reflection + 0.5, 2.5, 1.6);
  int count = 0;
  for (const SpecularPath& path : solver.FindPaths(source, receiver, 1)) {
    if (path.order == 1 && std::abs(path.points[1].z() - 1.0) < 1e-9) ++count;
  }
  return count;
}

TEST(ImageSourceEdges, NoPathThroughAnExteriorEdge) {
  EXPECT_EQ(TopReflections(2.9), 1) << "inside the rim: a specular path";
  EXPECT_EQ(TopReflections(3.0), 0) << "on the rim: diffraction";
  EXPECT_EQ(TopReflections(3.0 - 1e-6), 0) << "within the edge band of the rim";
  EXPECT_EQ(TopReflections(3.1), 0) << "beyond the rim: no top to reflect on";
}

}  // namespace
}  // namespace rassl::sim
