// Mesh up axis and unit scale: a z-up room turned y-up and into millimetres
// comes back exactly (up to rounding), keeps its orientation toward the air,
// and the hint names the key that undoes each change.
#include "sim/mesh/mesh_frame.h"

#include <gtest/gtest.h>

#include <string>

#include "sim/mesh/mesh_builders.h"
#include "sim/mesh/mesh_checks.h"

namespace rassl::sim {
namespace {

// A y-up, millimetre copy of a z-up metre mesh: the inverse of ToWorldFrame.
TriangleMesh AsYUpMillimetres(const TriangleMesh& mesh) {
  TriangleMesh out = mesh;
  for (Eigen::Vector3d& v : out.vertices) v = 1000.0 * Eigen::Vector3d(v.x(), v.z(), -v.y());
  return out;
}

// Rounding of a scale by 1000 and back, in metres.
constexpr double kTolerance = 1e-12;

TEST(MeshFrame, YUpMillimetresComeBackToZUpMetres) {
  const TriangleMesh room = MakeBox({0, 0, 0}, {7, 6, 3}, kRoomSideNames, Facing::kInward);
  const TriangleMesh back = ToWorldFrame(AsYUpMillimetres(room), {'y', 0.001});
  ASSERT_EQ(back.vertices.size(), room.vertices.size());
  for (size_t i = 0; i < room.vertices.size(); ++i) {
    EXPECT_LT((back.vertices[i] - room.vertices[i]).norm(), kTolerance) << "vertex " << i;
  }
  // A rotation, not a mirror: the room's air stays inside.
  EXPECT_TRUE(IsInAir(back, {3.5, 3.0, 1.5}, 0.1));
  EXPECT_EQ(back.triangles, room.triangles);
}

TEST(MeshFrame, XUpTurnsXIntoZ) {
  TriangleMesh mesh;
  mesh.vertices = {{1, 2, 3}};
  const TriangleMesh out = ToWorldFrame(mesh, {'x', 2.0});
  EXPECT_EQ(out.vertices[0], Eigen::Vector3d(4, 6, 2));
}

TEST(MeshFrame, HintNamesTheKeyThatFixesTheMesh) {
  const TriangleMesh room = MakeBox({0, 0, 0}, {7, 6, 3}, kRoomSideNames, Facing::kInward);
  EXPECT_FALSE(MeshFrameHint(room).has_value()) << *MeshFrameHint(room);
  const std::optional<std::string> big = MeshFrameHint(Scale(room, 1000.0));
  ASSERT_TRUE(big.has_value());
  EXPECT_NE(big->find("mesh_unit_scale = 0.001"), std::string::npos) << *big;
  const std::optional<std::string> cm = MeshFrameHint(Scale(room, 100.0));
  ASSERT_TRUE(cm.has_value());
  EXPECT_NE(cm->find("mesh_unit_scale = 0.01"), std::string::npos) << *cm;
  // A y-up room in metres (7 x 3 x 7, z its longest side): mesh_up = "y".
  const std::optional<std::string> side = MeshFrameHint(
      ToWorldFrame(AsYUpMillimetres(MakeBox({0, 0, 0}, {7, 7, 3}, kRoomSideNames, Facing::kInward)),
                   {'z', 0.001}));
  ASSERT_TRUE(side.has_value());
  EXPECT_NE(side->find("mesh_up = \"y\""), std::string::npos) << *side;
}

TEST(MeshFrameDeathTest, BadFrameAborts) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const TriangleMesh room = MakeBox({0, 0, 0}, {7, 6, 3}, kRoomSideNames, Facing::kInward);
  EXPECT_DEATH(ToWorldFrame(room, {'w', 1.0}), "mesh frame");
  EXPECT_DEATH(ToWorldFrame(room, {'z', 0.0}), "mesh frame");
}

}  // namespace
}  // namespace rassl::sim
