// Tests of core/localize/surface_segmentation: voxelized rooms built in code
// (a shoebox, tilted planes, rotated boxes, an L-shaped room), exact and
// with seeded map noise, give one surface per wall with normals within
// stated angles (the printed numbers are the measurements behind them);
// walls two voxels thick and a wall stepping between voxel layers are one
// surface each, the faces of a thin panel two; a small cube and a narrow
// strip are no surface; the result is deterministic; bad options are
// refused.
#include "core/localize/surface_segmentation.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <unordered_map>
#include <vector>

#include "core/voxel_map.h"
#include "tests/core/localize/shoebox_paths.h"

namespace rassl {
namespace {

constexpr double kRes = 0.1;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// Axis-aligned walls voxelize to exact layers: only rounding separates their
// least-squares normal from the axis.
constexpr double kAxisToleranceDeg = 1.0;
// An exact layer of voxels: its plane and centroid are exact up to rounding (m).
constexpr double kExactLayerTolerance = 1e-9;
// A normalised double vector's norm differs from 1 by a few ulps.
constexpr double kUnitTolerance = 1e-12;
// Tilted walls voxelize to staircases; over a whole wall the steps average
// out. Measured (printed below): at most 0.26 deg (a 3 x 2 m plane at 20 deg
// tilt), 0.11 deg for whole rooms; 1 deg leaves room for other tilts.
constexpr double kTiltedToleranceDeg = 1.0;
// With 5% of the voxels shifted by one voxel along the wall normal, 2%
// dropped and 0.5% stray voxels: measured at most 0.18 deg over 5 rooms x 5
// seeds (printed); the shifts average out over a wall as the staircase does.
constexpr double kNoisyToleranceDeg = 1.0;
// The share of voxels away from edges (AwayFromEdges) given to their own
// wall's surface. Exact maps give all of them; on noisy maps a shifted voxel
// one voxel off a tilted wall's staircase may fall out of reach of its plane,
// and a dropped neighbour may cut one off (measured: at least 0.9968).
constexpr double kMinOwnShareExact = 1.0;
constexpr double kMinOwnShareNoisy = 0.99;

// A flat rectangle of a room's surface: corner + a u + b v for a, b in [0, 1].
struct Panel {
  int wall = 0;
  Eigen::Vector3d corner, u, v;
};

// A voxelized room with the ground truth of every voxel.
struct TestRoom {
  VoxelMap map{kRes};
  std::vector<Eigen::Vector3d> wall_normals;  // world, unit, per wall id
  std::vector<Panel> panels;                  // world
  // The walls whose panels produced each voxel (two or three on edges).
  std::unordered_map<VoxelKey, std::set<int>, VoxelKeyHash> walls_of;
  std::vector<VoxelKey> outliers;  // stray voxels added by AddMapNoise
  Eigen::Isometry3d world_T_room = Eigen::Isometry3d::Identity();
  Eigen::Vector3d interior_lo = Eigen::Vector3d::Zero(), interior_hi = Eigen::Vector3d::Zero();
};

// The voxels of the panels (in the room frame, placed by world_T_room):
// points every quarter voxel, each voxelized.
TestRoom VoxelizePanels(const std::vector<Panel>& panels, const Eigen::Isometry3d& world_T_room) {
  TestRoom room;
  room.world_T_room = world_T_room;
  for (const Panel& panel : panels) {
    room.panels.push_back({panel.wall, world_T_room * panel.corner, world_T_room.linear() * panel.u,
                           world_T_room.linear() * panel.v});
    const Eigen::Vector3d n_world = (world_T_room.linear() * panel.u.cross(panel.v)).normalized();
    if (static_cast<int>(room.wall_normals.size()) <= panel.wall) {
      room.wall_normals.resize(panel.wall + 1);
    }
    room.wall_normals[panel.wall] = n_world;
    const int steps_u = static_cast<int>(std::ceil(panel.u.norm() / (0.25 * kRes)));
    const int steps_v = static_cast<int>(std::ceil(panel.v.norm() / (0.25 * kRes)));
    for (int a = 0; a <= steps_u; ++a)
      for (int b = 0; b <= steps_v; ++b) {
        const Eigen::Vector3d p_room =
            panel.corner + panel.u * (double(a) / steps_u) + panel.v * (double(b) / steps_v);
        const VoxelKey key = room.map.KeyOf(world_T_room * p_room);
        room.map.Insert(key);
        room.walls_of[key].insert(panel.wall);
      }
  }
  return room;
}

// A box room [0, size] in its own frame: walls -x +x -y +y floor ceiling.
TestRoom BoxRoom(const Eigen::Vector3d& s, const Eigen::Isometry3d& world_T_room) {
  const Eigen::Vector3d ex(s.x(), 0, 0), ey(0, s.y(), 0), ez(0, 0, s.z());
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  TestRoom room = VoxelizePanels({{0, o, ey, ez},
                                  {1, ex, ey, ez},
                                  {2, o, ex, ez},
                                  {3, ey, ex, ez},
                                  {4, o, ex, ey},
                                  {5, ez, ex, ey}},
                                 world_T_room);
  room.interior_hi = s;
  return room;
}

// An L-shaped room 2.5 m high: the footprint [0, 6] x [0, 3] plus
// [0, 3] x [3, 6], so 6 walls, a floor and a ceiling (8 surfaces).
TestRoom LRoom(const Eigen::Isometry3d& world_T_room) {
  const double h = 2.5;
  const Eigen::Vector3d up(0, 0, h);
  // The footprint's corners, counter-clockwise; wall i runs from corner i to i + 1.
  const std::vector<Eigen::Vector3d> c = {{0, 0, 0}, {6, 0, 0}, {6, 3, 0},
                                          {3, 3, 0}, {3, 6, 0}, {0, 6, 0}};
  std::vector<Panel> panels;
  for (int i = 0; i < 6; ++i) panels.push_back({i, c[i], c[(i + 1) % 6] - c[i], up});
  for (const auto& [wall, z] : {std::pair{6, 0.0}, std::pair{7, h}}) {
    panels.push_back({wall, {0, 0, z}, {6, 0, 0}, {0, 3, 0}});
    panels.push_back({wall, {0, 3, z}, {3, 0, 0}, {0, 3, 0}});
  }
  TestRoom room = VoxelizePanels(panels, world_T_room);
  // Stray voxels go in the L's first arm (a box inside the room).
  room.interior_hi = Eigen::Vector3d(6, 3, h);
  return room;
}

// A single tilted rectangle, 3 x 2 m, whose normal is `tilt_deg` from z
// towards the azimuth `azimuth_deg`.
TestRoom TiltedPlane(double tilt_deg, double azimuth_deg) {
  const Eigen::Isometry3d world_T_room(
      Eigen::AngleAxisd(azimuth_deg / kRadToDeg, Eigen::Vector3d::UnitZ()) *
      Eigen::AngleAxisd(tilt_deg / kRadToDeg, Eigen::Vector3d::UnitY()));
  TestRoom room = VoxelizePanels({{0, {-1.5, -1, 0.03}, {3, 0, 0}, {0, 2, 0}}}, world_T_room);
  // Stray voxels go in the 1 m above it.
  room.interior_lo = Eigen::Vector3d(-1.5, -1, 0.03);
  room.interior_hi = Eigen::Vector3d(1.5, 1, 1.0);
  return room;
}

// A rotation by angle_deg about axis.
Eigen::Isometry3d Rotation(double angle_deg, const Eigen::Vector3d& axis) {
  return Eigen::Isometry3d(Eigen::AngleAxisd(angle_deg / kRadToDeg, axis.normalized()));
}

// The keys of a set in sorted order, for seeded noise that does not depend on hash order.
std::vector<VoxelKey> SortedKeys(const VoxelMap& map) {
  std::vector<VoxelKey> keys(map.occupied().begin(), map.occupied().end());
  std::sort(keys.begin(), keys.end(), [](const VoxelKey& p, const VoxelKey& q) {
    return std::tie(p.x, p.y, p.z) < std::tie(q.x, q.y, q.z);
  });
  return keys;
}

// Map noise: 5% of the voxels shifted by one voxel along their wall's normal
// (its largest axis, either way), 2% dropped, and 0.5% stray voxels uniform
// in the room's interior kept 3 voxels clear of the walls.
void AddMapNoise(TestRoom& room, uint64_t seed) {
  constexpr double kShift = 0.05, kDrop = 0.02, kOutliers = 0.005;
  constexpr double kOutlierMargin = 3 * kRes;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const std::vector<VoxelKey> keys = SortedKeys(room.map);
  VoxelMap noisy(kRes);
  std::unordered_map<VoxelKey, std::set<int>, VoxelKeyHash> walls_of;
  for (const VoxelKey& key : keys) {
    const std::set<int>& walls = room.walls_of.at(key);
    if (unit(rng) < kDrop) continue;
    VoxelKey moved = key;
    if (unit(rng) < kShift) {
      Eigen::Index axis = 0;
      room.wall_normals[*walls.begin()].cwiseAbs().maxCoeff(&axis);
      const int step = unit(rng) < 0.5 ? -1 : 1;
      (axis == 0 ? moved.x : axis == 1 ? moved.y : moved.z) += step;
    }
    noisy.Insert(moved);
    walls_of[moved].insert(walls.begin(), walls.end());
  }
  const int outliers = static_cast<int>(kOutliers * keys.size());
  const Eigen::Vector3d lo = room.interior_lo.array() + kOutlierMargin;
  const Eigen::Vector3d hi = room.interior_hi.array() - kOutlierMargin;
  for (int i = 0; i < outliers; ++i) {
    const Eigen::Vector3d p_room =
        lo + (hi - lo).cwiseProduct(Eigen::Vector3d(unit(rng), unit(rng), unit(rng)));
    const VoxelKey key = noisy.KeyOf(room.world_T_room * p_room);
    if (noisy.Contains(key)) continue;
    noisy.Insert(key);
    room.outliers.push_back(key);
  }
  room.map = std::move(noisy);
  room.walls_of = std::move(walls_of);
}

// The distance from p to a panel (u and v are orthogonal).
double DistanceToPanel(const Panel& panel, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = p - panel.corner;
  const double a = std::clamp(d.dot(panel.u) / panel.u.squaredNorm(), 0.0, 1.0);
  const double b = std::clamp(d.dot(panel.v) / panel.v.squaredNorm(), 0.0, 1.0);
  return (d - a * panel.u - b * panel.v).norm();
}

// A voxel produced by one wall, at least kEdgeClearance voxels from every other
// wall: on an edge the voxel lies on both walls' planes within a voxel
// (measured: 0.6 voxel from both at oblique edges), and either surface is right.
constexpr double kEdgeClearance = 1.0;
bool AwayFromEdges(const TestRoom& room, const VoxelKey& key) {
  const std::set<int>& walls = room.walls_of.at(key);
  if (walls.size() != 1) return false;
  const Eigen::Vector3d c = room.map.CenterOf(key);
  for (const Panel& panel : room.panels) {
    if (panel.wall != *walls.begin() && DistanceToPanel(panel, c) < kEdgeClearance * kRes) {
      return false;
    }
  }
  return true;
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))) * kRadToDeg;
}

// The angle between a surface's normal and the axis nearest it.
double AxisErrorDeg(const PlanarSurface& s) {
  Eigen::Index axis = 0;
  s.normal.cwiseAbs().maxCoeff(&axis);
  return AngleDeg(s.normal, Eigen::Vector3d::Unit(axis));
}

// How well a segmentation matches a room's walls.
struct Match {
  int surfaces = 0;
  bool one_to_one = false;     // each wall's most common surface is a different one
  double max_angle_deg = 0.0;  // over walls, its surface's normal against the wall's
  double own_share = 0.0;      // of the voxels away from edges, in their wall's surface
  int outliers_in_surfaces = 0;
};

Match MatchWalls(const TestRoom& room, const SurfaceSegmentation& seg) {
  Match match;
  match.surfaces = static_cast<int>(seg.surfaces().size());
  const int walls = static_cast<int>(room.wall_normals.size());
  // Votes of each wall's single-wall voxels for surfaces.
  std::vector<std::map<const PlanarSurface*, int>> votes(walls);
  for (const auto& [key, ws] : room.walls_of) {
    if (ws.size() == 1) ++votes[*ws.begin()][seg.SurfaceOf(key)];
  }
  std::vector<const PlanarSurface*> surface_of_wall(walls, nullptr);
  std::set<const PlanarSurface*> taken;
  match.one_to_one = true;
  for (int w = 0; w < walls; ++w) {
    int best = -1;
    for (const auto& [surface, count] : votes[w]) {
      if (surface != nullptr && count > best) {
        best = count;
        surface_of_wall[w] = surface;
      }
    }
    if (surface_of_wall[w] == nullptr || !taken.insert(surface_of_wall[w]).second) {
      match.one_to_one = false;
      match.max_angle_deg = 90.0;
      continue;
    }
    match.max_angle_deg =
        std::max(match.max_angle_deg, AngleDeg(surface_of_wall[w]->normal, room.wall_normals[w]));
  }
  // Voxels away from edges in their own wall's surface.
  int single = 0, own = 0;
  for (const auto& [key, ws] : room.walls_of) {
    if (!AwayFromEdges(room, key)) continue;
    ++single;
    own += seg.SurfaceOf(key) != nullptr && seg.SurfaceOf(key) == surface_of_wall[*ws.begin()];
  }
  match.own_share = single > 0 ? double(own) / single : 0.0;
  for (const VoxelKey& key : room.outliers)
    match.outliers_in_surfaces += seg.SurfaceOf(key) != nullptr;
  return match;
}

// Properties every segmentation has: each surface voxel lies near its plane
// and inside its bounds; counts add up; normals are unit.
void ExpectConsistent(const VoxelMap& map, const SurfaceSegmentation& seg,
                      const SegmentationOptions& options) {
  // The final refit moves a plane a little after the distance test: allow
  // half a voxel more.
  const double max_distance = (options.max_distance_voxels + 0.5) * map.resolution();
  std::map<const PlanarSurface*, int> counts;
  for (const VoxelKey& key : map.occupied()) {
    const PlanarSurface* s = seg.SurfaceOf(key);
    if (s == nullptr) continue;
    ++counts[s];
    const Eigen::Vector3d c = map.CenterOf(key);
    EXPECT_LE(std::abs(s->normal.dot(c - s->centroid)), max_distance)
        << "voxel " << key.x << " " << key.y << " " << key.z;
    EXPECT_TRUE(s->bounds.contains(c));
  }
  int total = 0;
  for (const PlanarSurface& s : seg.surfaces()) {
    EXPECT_EQ(counts[&s], s.voxels);
    EXPECT_GE(s.voxels, options.min_voxels);
    EXPECT_NEAR(s.normal.norm(), 1.0, kUnitTolerance);
    total += s.voxels;
  }
  EXPECT_EQ(seg.summary().voxels_in_surfaces, total);
  EXPECT_EQ(seg.summary().surfaces, static_cast<int>(seg.surfaces().size()));
  EXPECT_EQ(seg.summary().voxels, static_cast<int>(map.size()));
}

// Segments a room, prints the measurement and checks it against the bounds.
void ExpectWalls(const std::string& name, const TestRoom& room, double max_angle_deg,
                 double min_own_share) {
  SCOPED_TRACE(name);
  const SegmentationOptions options;
  const SurfaceSegmentation seg = SurfaceSegmentation::Segment(room.map, options);
  const Match m = MatchWalls(room, seg);
  std::cout << name << ": " << seg.summary().BriefReport() << ", walls " << room.wall_normals.size()
            << ", max normal error " << m.max_angle_deg << " deg, own share " << m.own_share
            << ", passes " << seg.summary().reassign_passes << ", dropped regions "
            << seg.summary().dropped_regions << "\n";
  EXPECT_EQ(m.surfaces, static_cast<int>(room.wall_normals.size())) << name;
  if (m.surfaces != static_cast<int>(room.wall_normals.size())) {
    for (const PlanarSurface& s : seg.surfaces()) {
      std::cout << "  surface: normal " << s.normal.transpose() << ", centroid "
                << s.centroid.transpose() << ", " << s.voxels << " voxels, rms " << s.rms
                << " m, bounds " << s.bounds.min().transpose() << " to "
                << s.bounds.max().transpose() << "\n";
    }
  }
  EXPECT_TRUE(m.one_to_one) << name;
  EXPECT_LE(m.max_angle_deg, max_angle_deg) << name;
  EXPECT_GE(m.own_share, min_own_share) << name;
  EXPECT_EQ(m.outliers_in_surfaces, 0) << name;
  ExpectConsistent(room.map, seg, options);
}

TEST(SurfaceSegmentation, ShoeboxGivesSixAxisAlignedWalls) {
  // One layer of voxels outside [0, size]: every voxel, edges and corners
  // included, belongs to one wall that contains it.
  const Eigen::Vector3d size(5, 4, 3);
  const VoxelMap map = testing::ShoeboxWallMap(size, kRes);
  const SurfaceSegmentation seg = SurfaceSegmentation::Segment(map);
  std::cout << "shoebox: " << seg.summary().BriefReport() << "\n";
  ASSERT_EQ(seg.surfaces().size(), 6u);
  const Eigen::Vector3i n = (size / kRes).array().round().cast<int>();
  for (const VoxelKey& key : map.occupied()) {
    const PlanarSurface* s = seg.SurfaceOf(key);
    ASSERT_NE(s, nullptr) << key.x << " " << key.y << " " << key.z;
    // The walls through this voxel, as (axis, key coordinate of the layer).
    const int k[3] = {key.x, key.y, key.z};
    Eigen::Index axis = 0;
    s->normal.cwiseAbs().maxCoeff(&axis);
    EXPECT_TRUE(k[axis] == -1 || k[axis] == n[axis]) << key.x << " " << key.y << " " << key.z;
    EXPECT_NEAR(s->centroid[axis], (k[axis] + 0.5) * kRes, kExactLayerTolerance);
  }
  for (const PlanarSurface& s : seg.surfaces()) {
    EXPECT_LE(AxisErrorDeg(s), kAxisToleranceDeg);
    EXPECT_LT(s.rms, kExactLayerTolerance);  // each wall is one exact layer
  }
  EXPECT_EQ(seg.summary().voxels_in_surfaces, static_cast<int>(map.size()));
  ExpectConsistent(map, seg, {});
}

TEST(SurfaceSegmentation, TiltedPlanesGiveTheirNormal) {
  for (const double tilt : {20.0, 35.0}) {
    for (const double azimuth : {0.0, 30.0}) {
      const TestRoom room = TiltedPlane(tilt, azimuth);
      ExpectWalls("plane tilted " + std::to_string(tilt) + " az " + std::to_string(azimuth), room,
                  kTiltedToleranceDeg, kMinOwnShareExact);
    }
  }
}

TEST(SurfaceSegmentation, BoxRoomsGiveSixWallsAtAnyRotation) {
  const Eigen::Vector3d size(5, 4, 3);
  ExpectWalls("box", BoxRoom(size, Eigen::Isometry3d::Identity()), kAxisToleranceDeg,
              kMinOwnShareExact);
  ExpectWalls("box rotated 20 deg about z", BoxRoom(size, Rotation(20, {0, 0, 1})),
              kTiltedToleranceDeg, kMinOwnShareExact);
  ExpectWalls("box rotated 35 deg about (1,2,3)", BoxRoom(size, Rotation(35, {1, 2, 3})),
              kTiltedToleranceDeg, kMinOwnShareExact);
}

TEST(SurfaceSegmentation, LShapedRoomGivesEightSurfaces) {
  ExpectWalls("L room", LRoom(Eigen::Isometry3d::Identity()), kAxisToleranceDeg, kMinOwnShareExact);
  ExpectWalls("L room rotated 20 deg about z", LRoom(Rotation(20, {0, 0, 1})), kTiltedToleranceDeg,
              kMinOwnShareExact);
}

TEST(SurfaceSegmentation, NoisyMapsKeepTheirSurfaces) {
  struct Case {
    std::string name;
    TestRoom room;
  };
  std::vector<Case> cases;
  cases.push_back({"noisy box", BoxRoom({5, 4, 3}, Eigen::Isometry3d::Identity())});
  cases.push_back({"noisy box rotated 35 deg", BoxRoom({5, 4, 3}, Rotation(35, {1, 2, 3}))});
  cases.push_back({"noisy L room", LRoom(Eigen::Isometry3d::Identity())});
  cases.push_back({"noisy L room rotated 20 deg", LRoom(Rotation(20, {0, 0, 1}))});
  cases.push_back({"noisy plane tilted 35 deg", TiltedPlane(35, 30)});
  // Five noise seeds per room.
  for (const Case& c : cases) {
    for (const uint64_t seed : {20, 21, 22, 23, 24}) {
      TestRoom room = c.room;
      AddMapNoise(room, seed);
      ExpectWalls(c.name + ", seed " + std::to_string(seed), room, kNoisyToleranceDeg,
                  kMinOwnShareNoisy);
    }
  }
}

// A shoebox [0, n) voxels whose walls are `thickness` voxel layers thick,
// outside the room.
VoxelMap ThickShoebox(const Eigen::Vector3i& n, int thickness) {
  VoxelMap map(kRes);
  for (int x = -thickness; x < n.x() + thickness; ++x)
    for (int y = -thickness; y < n.y() + thickness; ++y)
      for (int z = -thickness; z < n.z() + thickness; ++z) {
        const bool inside = x >= 0 && x < n.x() && y >= 0 && y < n.y() && z >= 0 && z < n.z();
        if (!inside) map.Insert({x, y, z});
      }
  return map;
}

TEST(SurfaceSegmentation, TwoLayerWallsAreOneSurfaceEach) {
  // Walls two voxels thick: planarity at h = 2 is 0.125, above
  // max_seed_planarity, so they seed through the fall of planarity from
  // h = 2 to h = 3 (to 0.0625). Each layer of a wall belongs to that wall.
  // (Three solid layers are not supported: at h = 2 they measured 9 surfaces
  // for 6 walls, at h = 3 23.)
  const Eigen::Vector3i n(40, 30, 25);
  for (const int thickness : {1, 2}) {
    const VoxelMap map = ThickShoebox(n, thickness);
    const SurfaceSegmentation seg = SurfaceSegmentation::Segment(map);
    std::cout << thickness << " layers: " << seg.summary().BriefReport() << "\n";
    ASSERT_EQ(seg.surfaces().size(), 6u) << thickness << " layers";
    for (const PlanarSurface& s : seg.surfaces()) {
      EXPECT_LE(AxisErrorDeg(s), kAxisToleranceDeg);
    }
    // A voxel inside a wall's slab, away from the edges, is in that wall.
    for (const VoxelKey& k : map.occupied()) {
      const bool in_x = k.x < 0 || k.x >= n.x(), in_y = k.y < 0 || k.y >= n.y(),
                 in_z = k.z < 0 || k.z >= n.z();
      if (in_x + in_y + in_z != 1) continue;
      const PlanarSurface* s = seg.SurfaceOf(k);
      ASSERT_NE(s, nullptr) << k.x << " " << k.y << " " << k.z;
      const int axis = in_x ? 0 : in_y ? 1 : 2;
      EXPECT_GT(std::abs(s->normal[axis]), 0.99) << k.x << " " << k.y << " " << k.z;
    }
    ExpectConsistent(map, seg, {});
  }
}

TEST(SurfaceSegmentation, SteppedWallIsOneSurface) {
  // A map off the grid's axes by its registration error puts a wall in one
  // voxel layer on one side of a line and in the next on the other. Growth
  // stops at the step (the local fits over it tilt by 17 deg at h = 2); the
  // two parts are merged.
  const Eigen::Vector3d size(5, 4, 3);
  VoxelMap map = testing::ShoeboxWallMap(size, kRes);
  const int nx = 50;
  for (int y = 20; y <= 40; ++y)
    for (int z = 0; z < 30; ++z) {
      map.Erase({nx, y, z});
      map.Insert({nx + 1, y, z});
    }
  const SurfaceSegmentation seg = SurfaceSegmentation::Segment(map);
  std::cout << "stepped wall: " << seg.summary().BriefReport() << ", merged "
            << seg.summary().merged_regions << "\n";
  ASSERT_EQ(seg.surfaces().size(), 6u);
  const PlanarSurface* wall = seg.SurfaceOf({nx, 5, 15});
  ASSERT_NE(wall, nullptr);
  EXPECT_EQ(seg.SurfaceOf({nx + 1, 30, 15}), wall);
  // The plane lies between the two layers.
  EXPECT_GT(wall->centroid.x(), (nx + 0.5) * kRes);
  EXPECT_LT(wall->centroid.x(), (nx + 1.5) * kRes);
  ExpectConsistent(map, seg, {});
}

TEST(SurfaceSegmentation, PanelFacesTwoVoxelsApartStayApart) {
  // A free-standing hollow panel 3 voxels thick inside a shoebox (as the
  // classroom's 0.2 m obstacle voxelizes): its two broad faces are parallel
  // and adjacent through the panel's rim, but two voxels apart, beyond
  // max_distance_voxels, so they are two surfaces.
  VoxelMap map = testing::ShoeboxWallMap({5, 5, 3}, kRes);
  const int x0 = 20, x1 = 22, y0 = 10, y1 = 30, z1 = 20;
  for (int x = x0; x <= x1; ++x)
    for (int y = y0; y <= y1; ++y)
      for (int z = 0; z <= z1; ++z) {
        if (x == x0 || x == x1 || y == y0 || y == y1 || z == z1) map.Insert({x, y, z});
      }
  const SurfaceSegmentation seg = SurfaceSegmentation::Segment(map);
  std::cout << "panel: " << seg.summary().BriefReport() << "\n";
  EXPECT_EQ(seg.surfaces().size(), 8u);
  const PlanarSurface *a = seg.SurfaceOf({x0, 20, 10}), *b = seg.SurfaceOf({x1, 20, 10});
  ASSERT_TRUE(a != nullptr && b != nullptr);
  EXPECT_NE(a, b);
  EXPECT_LE(AxisErrorDeg(*a), kAxisToleranceDeg);
  EXPECT_LE(AxisErrorDeg(*b), kAxisToleranceDeg);
  ExpectConsistent(map, seg, {});
}

TEST(SurfaceSegmentation, NarrowStripIsNoSurface) {
  // A flat strip 3 voxels wide and 60 long: 180 voxels, enough for
  // min_voxels, but narrower than min_width_voxels (a ledge, or a chamfer
  // along an edge); 5 wide is a surface.
  for (const int width : {3, 5}) {
    VoxelMap strip(kRes);
    for (int x = 0; x < 60; ++x)
      for (int y = 0; y < width; ++y) strip.Insert({x, y, 0});
    const SurfaceSegmentation seg = SurfaceSegmentation::Segment(strip);
    EXPECT_EQ(seg.surfaces().size(), width >= SegmentationOptions{}.min_width_voxels ? 1u : 0u)
        << "width " << width;
  }
}

TEST(SurfaceSegmentation, SmallCubeIsNoSurface) {
  // A solid 3 x 3 x 3 voxel cube alone: 27 voxels, below min_voxels.
  VoxelMap cube(kRes);
  for (int x = 0; x < 3; ++x)
    for (int y = 0; y < 3; ++y)
      for (int z = 0; z < 3; ++z) cube.Insert({x, y, z});
  EXPECT_TRUE(SurfaceSegmentation::Segment(cube).surfaces().empty());

  // The same cube standing on the floor of a shoebox: still six surfaces; its
  // bottom layer, one voxel above the floor's layer, may join the floor, the
  // rest is in no surface.
  VoxelMap room = testing::ShoeboxWallMap({4, 3, 2.5}, kRes);
  for (const VoxelKey& k : cube.occupied()) room.Insert({k.x + 10, k.y + 10, k.z});
  const SurfaceSegmentation seg = SurfaceSegmentation::Segment(room);
  EXPECT_EQ(seg.surfaces().size(), 6u);
  for (const VoxelKey& k : cube.occupied()) {
    if (k.z >= 1) {
      EXPECT_EQ(seg.SurfaceOf({k.x + 10, k.y + 10, k.z}), nullptr);
    }
  }
  ExpectConsistent(room, seg, {});
}

TEST(SurfaceSegmentation, IsDeterministicInAnyInsertionOrder) {
  TestRoom room = LRoom(Rotation(20, {0, 0, 1}));
  AddMapNoise(room, 7);
  // The same keys inserted in reverse order give another hash-set history.
  std::vector<VoxelKey> keys = SortedKeys(room.map);
  std::reverse(keys.begin(), keys.end());
  VoxelMap reversed(kRes);
  for (const VoxelKey& k : keys) reversed.Insert(k);
  const SurfaceSegmentation a = SurfaceSegmentation::Segment(room.map);
  const SurfaceSegmentation b = SurfaceSegmentation::Segment(room.map);
  const SurfaceSegmentation c = SurfaceSegmentation::Segment(reversed);
  for (const SurfaceSegmentation* other : {&b, &c}) {
    ASSERT_EQ(a.surfaces().size(), other->surfaces().size());
    for (size_t i = 0; i < a.surfaces().size(); ++i) {
      const PlanarSurface &p = a.surfaces()[i], &q = other->surfaces()[i];
      EXPECT_EQ(p.normal, q.normal);
      EXPECT_EQ(p.centroid, q.centroid);
      EXPECT_EQ(p.rms, q.rms);
      EXPECT_EQ(p.voxels, q.voxels);
      EXPECT_EQ(p.bounds.min(), q.bounds.min());
      EXPECT_EQ(p.bounds.max(), q.bounds.max());
    }
    for (const VoxelKey& k : keys) {
      const PlanarSurface *p = a.SurfaceOf(k), *q = other->SurfaceOf(k);
      ASSERT_EQ(p == nullptr, q == nullptr);
      if (p != nullptr) {
        EXPECT_EQ(p - a.surfaces().data(), q - other->surfaces().data());
      }
    }
  }
}

TEST(SurfaceSegmentation, EmptyMapAndUnoccupiedKeysHaveNoSurface) {
  const SurfaceSegmentation empty = SurfaceSegmentation::Segment(VoxelMap(kRes));
  EXPECT_TRUE(empty.surfaces().empty());
  EXPECT_EQ(empty.summary().voxels, 0);
  const SurfaceSegmentation box =
      SurfaceSegmentation::Segment(testing::ShoeboxWallMap({3, 3, 2}, kRes));
  EXPECT_EQ(box.SurfaceOf({5, 5, 5}), nullptr);  // inside the room: free space
}

TEST(SegmentationOptions, ValidateRefusesEachBadOption) {
  EXPECT_EQ(SegmentationOptions{}.Validate(), "");
  struct Bad {
    std::string name;
    SegmentationOptions options;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<Bad> bad;
  for (const int h : {0, 9, -1}) {
    bad.push_back({"normal_half_width", {}});
    bad.back().options.normal_half_width = h;
  }
  for (const double a : {0.0, 90.0, -5.0, nan}) {
    bad.push_back({"max_angle_deg", {}});
    bad.back().options.max_angle_deg = a;
  }
  for (const double d : {0.0, -1.0, nan, inf}) {
    bad.push_back({"max_distance_voxels", {}});
    bad.back().options.max_distance_voxels = d;
  }
  for (const int m : {2, 0, -30}) {
    bad.push_back({"min_voxels", {}});
    bad.back().options.min_voxels = m;
  }
  for (const double p : {0.0, 1.5, nan}) {
    bad.push_back({"max_seed_planarity", {}});
    bad.back().options.max_seed_planarity = p;
  }
  for (const double w : {-1.0, nan, inf}) {
    bad.push_back({"min_width_voxels", {}});
    bad.back().options.min_width_voxels = w;
  }
  for (const Bad& b : bad) {
    const std::string message = b.options.Validate();
    EXPECT_NE(message.find(b.name), std::string::npos) << b.name << ": \"" << message << "\"";
  }
}

}  // namespace
}  // namespace rassl
