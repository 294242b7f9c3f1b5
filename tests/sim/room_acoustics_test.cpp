// Room statistics against a shoebox's closed form: volume, areas, Eyring's
// T60 (and Sabine's limit for small absorption), with an occluder's volume
// taken out of the air.
#include "sim/acoustics/room_acoustics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sim/mesh/mesh_builders.h"
#include "sim/mesh/mesh_checks.h"

namespace rassl::sim {
namespace {

// Sums of a few dozen products of metre-sized numbers.
constexpr double kTolerance = 1e-9;

TEST(RoomAcoustics, ShoeboxVolumeAndAreasMatchClosedForm) {
  const TriangleMesh box = MakeBox(Eigen::Vector3d(1.0, -2.0, 0.5), Eigen::Vector3d(7.0, 3.0, 3.5),
                                   kRoomSideNames, Facing::kInward);
  EXPECT_NEAR(AirVolume(box), 6.0 * 5.0 * 3.0, kTolerance);
  const std::vector<double> areas = SurfaceAreas(box);
  ASSERT_EQ(areas.size(), 6u);
  EXPECT_NEAR(areas[kXMin], 15.0, kTolerance);
  EXPECT_NEAR(areas[kXMax], 15.0, kTolerance);
  EXPECT_NEAR(areas[kYMin], 18.0, kTolerance);
  EXPECT_NEAR(areas[kZMin], 30.0, kTolerance);
  EXPECT_NEAR(areas[kZMax], 30.0, kTolerance);
}

TEST(RoomAcoustics, OccluderVolumeIsNotAir) {
  TriangleMesh room =
      MakeBox(Eigen::Vector3d::Zero(), Eigen::Vector3d(6.0, 5.0, 3.0), "wall", Facing::kInward);
  AppendMesh(room, MakeBox(Eigen::Vector3d(1.0, 1.0, 0.0 + 0.5), Eigen::Vector3d(2.0, 3.0, 1.5),
                           "table", Facing::kOutward));
  OrientTowardAir(room);
  EXPECT_NEAR(AirVolume(room), 90.0 - 2.0, kTolerance);
}

TEST(RoomAcoustics, EyringMatchesClosedFormAndSabineForSmallAbsorption) {
  const double c = 343.0;
  // Eyring: 24 ln 10 V / (c (-S ln(1 - a) + 4 m V)).
  EXPECT_NEAR(EyringT60(90.0, 126.0, 0.2, 0.0, c),
              24.0 * std::numbers::ln10 * 90.0 / (c * -126.0 * std::log(0.8)), kTolerance);
  EXPECT_NEAR(EyringT60(90.0, 126.0, 0.2, 0.01, c),
              24.0 * std::numbers::ln10 * 90.0 / (c * (-126.0 * std::log(0.8) + 3.6)), kTolerance);
  // Sabine's 0.161 V / (S a) in the limit of small a.
  EXPECT_NEAR(EyringT60(90.0, 126.0, 1e-4, 0.0, c), 0.161 * 90.0 / (126.0 * 1e-4),
              0.002 * 0.161 * 90.0 / (126.0 * 1e-4));
  EXPECT_EQ(EyringT60(90.0, 126.0, 1.0, 0.0, c), 0.0);
}

TEST(RoomAcoustics, StatisticsWeightAbsorptionByArea) {
  const TriangleMesh box = MakeBox(Eigen::Vector3d::Zero(), Eigen::Vector3d(6.0, 5.0, 3.0),
                                   kRoomSideNames, Facing::kInward);
  std::vector<std::array<double, 7>> absorption(6);
  for (auto& bands : absorption) bands.fill(0.1);
  absorption[kZMax].fill(0.6);  // the ceiling, 30 of 126 m^2
  std::array<double, 7> air{};
  air[6] = 0.02;
  const RoomStatistics room = ComputeRoomStatistics(box, absorption, air, 343.0);
  EXPECT_NEAR(room.volume, 90.0, kTolerance);
  EXPECT_NEAR(room.area, 126.0, kTolerance);
  EXPECT_NEAR(room.mean_free_path, 4.0 * 90.0 / 126.0, kTolerance);
  const double mean = (96.0 * 0.1 + 30.0 * 0.6) / 126.0;
  EXPECT_NEAR(room.mean_absorption[3], mean, kTolerance);
  EXPECT_NEAR(room.t60[3], EyringT60(90.0, 126.0, mean, 0.0, 343.0), kTolerance);
  EXPECT_NEAR(room.t60[6], EyringT60(90.0, 126.0, mean, 0.02, 343.0), kTolerance);
  EXPECT_LT(room.t60[6], room.t60[3]);
}

}  // namespace
}  // namespace rassl::sim
