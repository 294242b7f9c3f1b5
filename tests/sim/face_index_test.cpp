// Point location on a planar face (sim/mesh/face_index.h): a box room's floor with
// a box standing on it. The floor's boundary meets the walls at interior
// (concave) edges; the box's top meets its sides at exterior (convex) ones.
// Locate tells a specular reflection point from diffraction; ContactAt tells
// what a leg crossing the face's plane there meets, for the image sources'
// exact visibility.
#include "sim/mesh/face_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "sim/mesh/mesh_builders.h"
#include "sim/mesh/mesh_checks.h"
#include "sim/mesh/planar_faces.h"
#include "tests/sim/image_source_rooms.h"

namespace rassl::sim {
namespace {

constexpr double kBand = 1e-4;  // m, the edge band

class FaceIndexTest : public ::testing::Test {
 protected:
  void SetUp() override {
    mesh_ = MakeBox({0, 0, 0}, {4, 3, 2.5}, kRoomSideNames, Facing::kInward);
    AppendMesh(mesh_, MakeBox({1, 1, 0.5}, {2, 2, 1.5}, "box", Facing::kOutward));
    OrientTowardAir(mesh_);
    faces_ = MergeCoplanarFaces(mesh_);
    indices_ = BuildFaceIndices(mesh_, faces_, kBand, 1e-7);
  }

  // The face whose plane is normal . x = offset.
  const FaceIndex& Face(const Eigen::Vector3d& normal, double offset) const {
    for (size_t f = 0; f < faces_.size(); ++f) {
      if (faces_[f].normal.dot(normal) > 0.999 && std::abs(faces_[f].offset - offset) < 1e-9) {
        return indices_[f];
      }
    }
    ADD_FAILURE() << "no face " << normal.transpose() << " . x = " << offset;
    return indices_.front();
  }

  TriangleMesh mesh_;
  std::vector<PlanarFace> faces_;
  std::vector<FaceIndex> indices_;
};

TEST_F(FaceIndexTest, LocateTellsAnInsideCornerFromAConvexEdge) {
  const FaceIndex& floor = Face({0, 0, 1}, 0.0);
  EXPECT_EQ(floor.Locate({2.5, 0.5, 0}).kind, FaceLocation::Kind::kInside);
  // On the floor's edge with the south wall: an inside corner, valid.
  const FaceLocation edge = floor.Locate({2.5, 0.5 * kBand, 0});
  EXPECT_EQ(edge.kind, FaceLocation::Kind::kOnInteriorEdge);
  EXPECT_NE(std::find(edge.neighbour_faces.begin(), edge.neighbour_faces.end(), -1),
            edge.neighbour_faces.begin());
  EXPECT_EQ(floor.Locate({5.0, 1.0, 0}).kind, FaceLocation::Kind::kOutside);

  // The box's top (facing up, at z = 1.5): near its rim is diffraction.
  const FaceIndex& top = Face({0, 0, 1}, 1.5);
  EXPECT_EQ(top.Locate({1.5, 1.5, 1.5}).kind, FaceLocation::Kind::kInside);
  EXPECT_EQ(top.Locate({1.5, 1.0 + 0.5 * kBand, 1.5}).kind, FaceLocation::Kind::kOutside);
  EXPECT_EQ(top.Locate({1.5, 2.5, 1.5}).kind, FaceLocation::Kind::kOutside);
}

TEST_F(FaceIndexTest, ContactAtSaysOnOffOrNearTheBoundaryWhateverTheEdge) {
  const FaceIndex& top = Face({0, 0, 1}, 1.5);
  EXPECT_EQ(top.ContactAt({1.5, 1.5, 1.5}), FaceIndex::Contact::kOn);
  EXPECT_EQ(top.ContactAt({1.5, 1.0 + 2.0 * kBand, 1.5}), FaceIndex::Contact::kOn);
  // Within the band of the rim, inside or outside it.
  EXPECT_EQ(top.ContactAt({1.5, 1.0 + 0.5 * kBand, 1.5}), FaceIndex::Contact::kNearBoundary);
  EXPECT_EQ(top.ContactAt({1.5, 1.0 - 0.5 * kBand, 1.5}), FaceIndex::Contact::kNearBoundary);
  EXPECT_EQ(top.ContactAt({1.5, 1.0 - 2.0 * kBand, 1.5}), FaceIndex::Contact::kOff);
  EXPECT_EQ(top.ContactAt({3.5, 2.5, 1.5}), FaceIndex::Contact::kOff);  // off the grid

  // The floor's interior edges count as boundary too.
  const FaceIndex& floor = Face({0, 0, 1}, 0.0);
  EXPECT_EQ(floor.ContactAt({2.5, 0.5 * kBand, 0}), FaceIndex::Contact::kNearBoundary);
  EXPECT_EQ(floor.ContactAt({2.5, 0.5, 0}), FaceIndex::Contact::kOn);
}

// A face of one convex polygon and one surface is located by its boundary
// lines away from them; the same face with a surface per tile the general
// way (grid, triangles, edges). Both must answer alike everywhere, near the
// boundary and its corners included, and the per-tile face must name the
// tile under the point.
TEST(FaceIndexConvex, BoundaryLinesAnswerAsTheGeneralWayDoes) {
  TriangleMesh uniform = test_rooms::TiledBox({0, 0, 0}, {4, 3, 2.5}, 3, false);
  TriangleMesh tiled = test_rooms::TiledBox({0, 0, 0}, {4, 3, 2.5}, 3, true);
  OrientTowardAir(uniform);
  OrientTowardAir(tiled);
  const std::vector<PlanarFace> faces = MergeCoplanarFaces(uniform);
  const std::vector<PlanarFace> tiled_faces = MergeCoplanarFaces(tiled);
  ASSERT_EQ(faces.size(), 6u);
  ASSERT_EQ(tiled_faces.size(), 6u);
  const std::vector<FaceIndex> fast = BuildFaceIndices(uniform, faces, kBand, 1e-7);
  const std::vector<FaceIndex> general = BuildFaceIndices(tiled, tiled_faces, kBand, 1e-7);

  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double offsets[] = {-3.0, -1.5, -0.5, 0.0, 0.5, 1.5, 3.0};  // in edge bands
  int inside = 0, near = 0, outside = 0;
  for (size_t f = 0; f < faces.size(); ++f) {
    ASSERT_TRUE(fast[f].convex_of_one_surface()) << "face " << f;
    ASSERT_FALSE(general[f].convex_of_one_surface()) << "face " << f;
    ASSERT_TRUE(faces[f].normal.isApprox(tiled_faces[f].normal));
    Eigen::AlignedBox3d box;
    for (int t : faces[f].triangles) {
      for (int k = 0; k < 3; ++k) box.extend(uniform.vertices[uniform.triangles[t][k]]);
    }
    for (int i = 0; i < 4000; ++i) {
      // Uniform over the face and 0.2 m around it, or snapped to within a
      // few bands of an edge line of the face or of a tile (each axis).
      Eigen::Vector3d p;
      for (int a = 0; a < 3; ++a) {
        const double lo = box.min()[a], hi = box.max()[a];
        p[a] = lo - 0.2 + (hi - lo + 0.4) * unit(rng);
        if (hi > lo && unit(rng) < 0.4) {
          const double line = lo + (hi - lo) * std::floor(4.0 * unit(rng)) / 3.0;
          p[a] = line + offsets[rng() % std::size(offsets)] * kBand;
        }
      }
      p -= (faces[f].normal.dot(p) - faces[f].offset) * faces[f].normal;
      const FaceLocation a = fast[f].Locate(p), b = general[f].Locate(p);
      ASSERT_EQ(a.kind, b.kind) << "face " << f << " at " << p.transpose();
      EXPECT_EQ(a.neighbour_faces, b.neighbour_faces) << "face " << f << " at " << p.transpose();
      if (a.kind != FaceLocation::Kind::kOutside) {
        EXPECT_EQ(uniform.triangle_surfaces[a.triangle], uniform.triangle_surfaces[b.triangle]);
        ASSERT_GE(b.triangle, 0);
        // The tile's own triangle holds the point (within the band).
        Eigen::AlignedBox3d tile;
        for (int k = 0; k < 3; ++k) tile.extend(tiled.vertices[tiled.triangles[b.triangle][k]]);
        EXPECT_LE(tile.exteriorDistance(p), 2.0 * kBand) << "face " << f << " at " << p.transpose();
      }
      EXPECT_EQ(fast[f].ContactAt(p), general[f].ContactAt(p))
          << "face " << f << " at " << p.transpose();
      inside += a.kind == FaceLocation::Kind::kInside;
      near += general[f].ContactAt(p) == FaceIndex::Contact::kNearBoundary;
      outside += a.kind == FaceLocation::Kind::kOutside;
    }
  }
  // Not vacuous: every answer was given many times.
  EXPECT_GT(inside, 5000);
  EXPECT_GT(near, 1000);
  EXPECT_GT(outside, 2000);
}

// Rectangles of one surface are located by lines; an L-shaped face (and,
// above, tiles of their own surfaces) are not.
TEST_F(FaceIndexTest, OnlyConvexFacesOfOneSurfaceUseTheirBoundaryLines) {
  EXPECT_TRUE(Face({0, 0, 1}, 0.0).convex_of_one_surface());  // the floor (the box floats)
  EXPECT_TRUE(Face({0, 0, 1}, 1.5).convex_of_one_surface());  // the box's top
  TriangleMesh l_room = test_rooms::LRoom();
  OrientTowardAir(l_room);
  const std::vector<PlanarFace> faces = MergeCoplanarFaces(l_room);
  const std::vector<FaceIndex> indices = BuildFaceIndices(l_room, faces, kBand, 1e-7);
  int convex = 0;
  for (size_t f = 0; f < faces.size(); ++f) {
    const bool horizontal = std::abs(faces[f].normal.z()) > 0.5;
    EXPECT_EQ(indices[f].convex_of_one_surface(), !horizontal) << "face " << f;
    convex += indices[f].convex_of_one_surface();
  }
  EXPECT_EQ(convex, 6);  // the six walls; the floor and ceiling are L-shaped
}

}  // namespace
}  // namespace rassl::sim
