// Room shells of generated worlds: outlines of cell masks are simple
// counter-clockwise polygons (or refused), every drawn shape's shell is
// closed, and its air volume matches the closed form of its cells.
#include "sim/worlds/room_shapes.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/acoustics/room_acoustics.h"
#include "sim/mesh/mesh_checks.h"

namespace rassl::sim {
namespace {

// Shell volumes are sums of tetrahedra: relative rounding of a few ulps per
// triangle, far below this.
constexpr double kVolumeTolerance = 1e-9;  // relative

double TwiceSignedArea(const std::vector<Eigen::Vector2d>& polygon) {
  double area = 0.0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const auto& p = polygon[i];
    const auto& q = polygon[(i + 1) % polygon.size()];
    area += p.x() * q.y() - q.x() * p.y();
  }
  return area;
}

TEST(RoomShapes, OutlineOfAnLIsItsSixCornersCounterClockwise) {
  const std::vector<double> edges = {0, 1, 2};
  const auto outline = TraceOutline(edges, edges, {{true, true}, {true, false}});
  ASSERT_TRUE(outline.has_value());
  EXPECT_EQ(outline->size(), 6u);
  EXPECT_DOUBLE_EQ(TwiceSignedArea(*outline), 2.0 * 3.0);  // three unit cells
}

TEST(RoomShapes, OutlineRefusesHolesPiecesAndCornerTouches) {
  const std::vector<double> e3 = {0, 1, 2, 3};
  const std::vector<double> e2 = {0, 1, 2};
  // A ring of eight cells around an empty centre.
  EXPECT_FALSE(TraceOutline(e3, e3, {{true, true, true}, {true, false, true}, {true, true, true}}));
  // Two cells apart.
  EXPECT_FALSE(
      TraceOutline(e3, e3, {{true, false, true}, {false, false, false}, {false, false, false}}));
  // Two cells touching at one corner only.
  EXPECT_FALSE(TraceOutline(e2, e2, {{true, false}, {false, true}}));
}

TEST(RoomShapes, EveryDrawnShellIsClosedWithTheVolumeOfItsCells) {
  for (RoomShape shape :
       {RoomShape::kBox, RoomShape::kL, RoomShape::kU, RoomShape::kT, RoomShape::kOrthogonal}) {
    for (uint64_t seed = 0; seed < 20; ++seed) {
      WorldRandom random(seed, 3);
      const FloorPlan plan = DrawFloorPlan(shape, 5.0, 12.0, random);
      Ceiling ceiling;
      ceiling.height = 2.7;
      ceiling.slope = (seed % 2) ? 0.15 : 0.0;
      ceiling.along_x = seed % 4 < 2;
      TriangleMesh shell = BuildShell(plan, ceiling);
      ASSERT_NO_THROW(CheckClosed(shell, "shell")) << RoomShapeName(shape) << " seed " << seed;
      OrientTowardAir(shell);
      // The volume over each floor cell is its area times the ceiling height
      // at the cell's centre (the ceiling is a plane).
      double expected = 0.0;
      for (size_t i = 0; i + 1 < plan.xs.size(); ++i) {
        for (size_t j = 0; j + 1 < plan.ys.size(); ++j) {
          if (!plan.floor[i][j]) continue;
          const Eigen::Vector2d centre(0.5 * (plan.xs[i] + plan.xs[i + 1]),
                                       0.5 * (plan.ys[j] + plan.ys[j + 1]));
          expected += (plan.xs[i + 1] - plan.xs[i]) * (plan.ys[j + 1] - plan.ys[j]) *
                      ceiling.HeightAt(centre);
        }
      }
      EXPECT_NEAR(AirVolume(shell), expected, kVolumeTolerance * expected)
          << RoomShapeName(shape) << " seed " << seed;
      // Shapes other than the box have a corner; the box has none.
      EXPECT_EQ(IsRectangle(plan), shape == RoomShape::kBox) << RoomShapeName(shape);
      // No cell narrower than the documented minimum.
      for (const auto* edges : {&plan.xs, &plan.ys}) {
        for (size_t k = 0; k + 1 < edges->size(); ++k) {
          EXPECT_GE((*edges)[k + 1] - (*edges)[k], kMinCellWidth);
        }
      }
    }
  }
}

TEST(RoomShapes, InsideFloorFollowsTheCells) {
  FloorPlan plan;
  plan.xs = {0, 2, 4};
  plan.ys = {0, 2, 4};
  plan.floor = {{true, true}, {true, false}};  // the cell x 2-4, y 2-4 is missing
  using Box = Eigen::AlignedBox2d;
  EXPECT_TRUE(InsideFloor(plan, Box(Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d(3.5, 1.5))));
  EXPECT_FALSE(InsideFloor(plan, Box(Eigen::Vector2d(1.5, 1.5), Eigen::Vector2d(2.5, 2.5))));
  EXPECT_FALSE(InsideFloor(plan, Box(Eigen::Vector2d(-0.1, 0.5), Eigen::Vector2d(1.0, 1.0))));
}

TEST(WorldRandom, SameSeedAndIndexGiveTheSameDraws) {
  WorldRandom a(2018, 17), b(2018, 17), c(2018, 18);
  bool differs = false;
  for (int k = 0; k < 100; ++k) {
    const double x = a.Uniform(0.0, 1.0);
    EXPECT_EQ(x, b.Uniform(0.0, 1.0));
    differs |= x != c.Uniform(0.0, 1.0);
    EXPECT_GE(x, 0.0);
    EXPECT_LT(x, 1.0);
    const int64_t n = a.Integer(-3, 3);
    EXPECT_EQ(n, b.Integer(-3, 3));
    c.Integer(-3, 3);
    EXPECT_GE(n, -3);
    EXPECT_LE(n, 3);
  }
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace rassl::sim
