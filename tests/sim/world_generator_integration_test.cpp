// The worlds of the shipped smoke suite (scenes/suites/smoke.toml): each is
// a room the simulator accepts (its OBJ read back through the mesh loader,
// closed, every surface with a material, source and array in the air at
// every frame), its category holds at every frame by the image sources, and
// it is the same bytes however often and in whatever order it is drawn.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "sim/mesh/mesh_builders.h"
#include "sim/mesh/mesh_checks.h"
#include "sim/mesh/mesh_loader.h"
#include "sim/scenario/trajectory.h"
#include "sim/simulator.h"
#include "sim/worlds/world_generator.h"
#include "sim/worlds/world_scenario.h"

namespace rassl::sim {
namespace {

SuiteSpec Smoke() { return LoadSuite(std::string(RASSL_SOURCE_DIR) + "/scenes/suites/smoke.toml"); }

std::string ReadAll(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A scratch folder for one test.
std::filesystem::path Scratch(const std::string& tag) {
  std::random_device device;
  const auto dir = std::filesystem::temp_directory_path() /
                   ("rassl-world-" + tag + "-" + std::to_string(device()));
  std::filesystem::create_directories(dir);
  return dir;
}

// Whether the segment a-b crosses triangle t of the mesh (Moller-Trumbore in
// double): an oracle for the direct path that shares no code with the image
// sources or Embree.
bool SegmentCrosses(const TriangleMesh& mesh, size_t t, const Eigen::Vector3d& a,
                    const Eigen::Vector3d& b) {
  const Eigen::Vector3d& v0 = mesh.vertices[mesh.triangles[t][0]];
  const Eigen::Vector3d e1 = mesh.vertices[mesh.triangles[t][1]] - v0;
  const Eigen::Vector3d e2 = mesh.vertices[mesh.triangles[t][2]] - v0;
  const Eigen::Vector3d d = b - a;
  const Eigen::Vector3d p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-14) return false;
  const Eigen::Vector3d s = a - v0;
  const double u = s.dot(p) / det;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = d.dot(q) / det;
  const double h = e2.dot(q) / det;  // along the segment, 0 at a and 1 at b
  return u >= 0.0 && v >= 0.0 && u + v <= 1.0 && h > 0.0 && h < 1.0;
}

// Whether the segment crosses any triangle of the given surfaces.
bool Blocked(const TriangleMesh& mesh, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
             const std::vector<std::string>& surfaces) {
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const std::string& name = mesh.surface_names[mesh.triangle_surfaces[t]];
    if (std::find(surfaces.begin(), surfaces.end(), name) == surfaces.end()) continue;
    if (SegmentCrosses(mesh, t, a, b)) return true;
  }
  return false;
}

TEST(WorldGenerator, ShippedSuitesAreRead) {
  EXPECT_EQ(Smoke().worlds, 9);
  const SuiteSpec standard =
      LoadSuite(std::string(RASSL_SOURCE_DIR) + "/scenes/suites/standard.toml");
  EXPECT_GE(standard.worlds, 200);
  EXPECT_EQ(standard.placements.size() * standard.motions.size(), 9u);
}

TEST(WorldGenerator, EverySmokeWorldIsARoomTheSimulatorAccepts) {
  const SuiteSpec suite = Smoke();
  const auto dir = Scratch("accept");
  for (int64_t i = 0; i < suite.worlds; ++i) {
    const GeneratedWorld world = GenerateWorld(suite, i);
    SCOPED_TRACE(world.name);
    // Written and read back as any mesh file is: closed, watertight.
    const auto obj = dir / (world.name + ".obj");
    WriteObj(world.mesh, obj);
    const TriangleMesh loaded = LoadMesh(obj);
    EXPECT_EQ(loaded.triangles.size(), world.mesh.triangles.size());
    EXPECT_NO_THROW(CheckClosed(loaded, obj.string()));
    // The scenario as written, with the mesh beside it: the simulator's own
    // checks (materials for every surface, points in the air) pass.
    const auto toml = dir / (world.name + ".toml");
    std::ofstream(toml) << WorldScenarioToml(world, suite, obj.filename().string());
    const Scenario scenario = LoadScenario(toml);
    EXPECT_NO_THROW(Simulator simulator(scenario));
    EXPECT_EQ(scenario.front_end.preset, suite.front_end);
    EXPECT_EQ(scenario.max_order, suite.max_order);
  }
  std::filesystem::remove_all(dir);
}

TEST(WorldGenerator, CategoriesHoldAtEveryFrame) {
  const SuiteSpec suite = Smoke();
  const std::vector<double> times = SuiteFrameTimes(suite);
  for (int64_t i = 0; i < suite.worlds; ++i) {
    const GeneratedWorld world = GenerateWorld(suite, i);
    SCOPED_TRACE(world.name + " " + std::string(PlacementName(world.placement)));
    const ImageSourceSolver full(world.mesh);
    const ImageSourceSolver shell(world.shell);
    for (double t : times) {
      const Eigen::Vector3d source = PositionAt(world.source_trajectory, t);
      const bool direct = HasDirectPath(full, source, world.array_position);
      const bool shell_direct = HasDirectPath(shell, source, world.array_position);
      switch (world.placement) {
        case Placement::kLineOfSight:
          EXPECT_TRUE(direct) << "t " << t;
          break;
        case Placement::kOccluded:
          EXPECT_FALSE(direct) << "t " << t;
          EXPECT_TRUE(shell_direct) << "t " << t;  // an obstacle, not the room, blocks it
          break;
        case Placement::kAroundCorner:
          EXPECT_FALSE(direct) << "t " << t;
          EXPECT_FALSE(shell_direct) << "t " << t;  // the room's walls block it
          break;
      }
    }
    // The motion is the one asked for.
    EXPECT_EQ(world.source_trajectory.size() > 1, world.motion == Motion::kMoving);
    EXPECT_EQ(world.schedule.kind == SignalSchedule::Kind::kPeriodic,
              world.motion == Motion::kIntermittent);
    if (world.placement == Placement::kAroundCorner) {
      EXPECT_NE(world.shape, RoomShape::kBox);
    }
  }
}

TEST(WorldGenerator, CategoriesAgreeWithASegmentTestOnTheStandardSuite) {
  // The first 45 worlds of the standard suite (five of each category): the
  // straight segment from array to source, tested against the triangles
  // themselves, is clear (line of sight), crosses an obstacle but no wall,
  // floor or ceiling (occluded), or crosses the room's own shell (around the
  // corner), at every frame.
  const SuiteSpec suite = LoadSuite(std::string(RASSL_SOURCE_DIR) + "/scenes/suites/standard.toml");
  const std::vector<std::string> shell = {"walls", "floor", "ceiling"};
  const std::vector<std::string> obstacles = {"furniture", "partitions", "pillars"};
  const std::vector<double> times = SuiteFrameTimes(suite);
  std::map<Placement, int> frames;
  for (int64_t i = 0; i < 45; ++i) {
    const GeneratedWorld world = GenerateWorld(suite, i);
    SCOPED_TRACE(world.name + " " + std::string(PlacementName(world.placement)));
    for (double t : times) {
      const Eigen::Vector3d source = PositionAt(world.source_trajectory, t);
      const bool by_shell = Blocked(world.mesh, world.array_position, source, shell);
      const bool by_obstacle = Blocked(world.mesh, world.array_position, source, obstacles);
      switch (world.placement) {
        case Placement::kLineOfSight:
          EXPECT_FALSE(by_shell || by_obstacle) << "t " << t;
          break;
        case Placement::kOccluded:
          EXPECT_TRUE(by_obstacle && !by_shell) << "t " << t;
          break;
        case Placement::kAroundCorner:
          EXPECT_TRUE(by_shell) << "t " << t;
          break;
      }
      ++frames[world.placement];
    }
  }
  // Every placement was tested at 15 worlds x 40 frames.
  for (Placement p : {Placement::kLineOfSight, Placement::kOccluded, Placement::kAroundCorner}) {
    EXPECT_EQ(frames[p], 15 * static_cast<int>(times.size())) << PlacementName(p);
  }
  EXPECT_EQ(times.size(), 40u);
}

TEST(WorldGenerator, AWorldDependsOnSeedAndIndexAlone) {
  const SuiteSpec suite = Smoke();
  SuiteSpec bigger = suite;
  bigger.worlds = 5000;  // more worlds in the suite must not change world 4
  const auto dir = Scratch("determinism");
  const GeneratedWorld a = GenerateWorld(suite, 4);
  GenerateWorld(suite, 7);  // drawing others in between changes nothing
  const GeneratedWorld b = GenerateWorld(bigger, 4);
  EXPECT_EQ(WorldScenarioToml(a, suite, "room.obj"), WorldScenarioToml(b, suite, "room.obj"));
  std::filesystem::create_directories(dir / "a");
  std::filesystem::create_directories(dir / "b");
  WriteObj(a.mesh, dir / "a" / "room.obj");
  WriteObj(b.mesh, dir / "b" / "room.obj");
  EXPECT_EQ(ReadAll(dir / "a" / "room.obj"), ReadAll(dir / "b" / "room.obj"));
  EXPECT_EQ(ReadAll(dir / "a" / "room.mtl"), ReadAll(dir / "b" / "room.mtl"));
  // Another seed gives another world.
  SuiteSpec reseeded = suite;
  reseeded.seed += 1;
  EXPECT_NE(WorldScenarioToml(GenerateWorld(reseeded, 4), suite, "room.obj"),
            WorldScenarioToml(a, suite, "room.obj"));
  std::filesystem::remove_all(dir);
}

TEST(WorldGenerator, ObstaclesKeepClearOfOneAnotherAndOfThePoints) {
  SuiteSpec suite = Smoke();
  suite.furniture = {3, 6};  // crowded rooms, where overlaps would show
  suite.pillars = {1, 3};
  for (int64_t i = 0; i < suite.worlds; ++i) {
    const GeneratedWorld world = GenerateWorld(suite, i);
    SCOPED_TRACE(world.name);
    for (size_t a = 0; a < world.obstacles.size(); ++a) {
      for (size_t b = a + 1; b < world.obstacles.size(); ++b) {
        EXPECT_FALSE(world.obstacles[a].box.intersects(world.obstacles[b].box));
      }
      EXPECT_FALSE(world.obstacles[a].box.contains(world.array_position));
    }
    TriangleMesh mesh = world.mesh;
    OrientTowardAir(mesh);
    EXPECT_TRUE(IsInAir(mesh, world.array_position, 0.3));
    EXPECT_TRUE(IsInAir(mesh, world.source_trajectory.front().position, 0.3));
  }
}

}  // namespace
}  // namespace rassl::sim
