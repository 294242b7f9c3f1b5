// Point location on a planar face (sim/face_index.h): a box room's floor with
// a box standing on it. The floor's boundary meets the walls at interior
// (concave) edges; the box's top meets its sides at exterior (convex) ones.
// Locate tells a specular reflection point from diffraction; ContactAt tells
// what a leg crossing the face's plane there meets, for the image sources'
// exact visibility.
#include "sim/face_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "sim/mesh_builders.h"
#include "sim/mesh_checks.h"
#include "sim/planar_faces.h"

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

}  // namespace
}  // namespace rassl::sim
