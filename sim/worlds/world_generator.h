// Procedural worlds for benchmark suites (`rassl generate`, issue 12): a
// room shell (sim/worlds/room_shapes.h), obstacles, materials from the published
// table (sim/worlds/materials_table.h), and a source and array placed so that the
// world's category holds at every frame, checked with the image-source
// solver (sim/acoustics/image_sources.h): line of sight has the direct path; occluded
// has none, though the empty shell would (an obstacle blocks it); around the
// corner has none even in the empty shell (the room's own walls block it).
// A world is a function of (suite, world index) alone (sim/worlds/world_random.h).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/acoustics/image_sources.h"
#include "sim/mesh/mesh.h"
#include "sim/scenario/scenario.h"
#include "sim/worlds/materials_table.h"
#include "sim/worlds/room_shapes.h"
#include "sim/worlds/suite_file.h"

namespace rassl::sim {

struct Obstacle {
  enum class Kind { kFurniture, kPartition, kPillar };
  Kind kind = Kind::kFurniture;
  Eigen::AlignedBox3d box;  // axis-aligned, m
};

// The mesh surface name of an obstacle kind: "furniture", "partitions", "pillars".
std::string ObstacleSurface(Obstacle::Kind kind);

struct SurfaceMaterial {
  std::string surface;               // a surface of the world's mesh
  const MaterialRow* row = nullptr;  // from MaterialsFor
};

struct GeneratedWorld {
  int64_t index = 0;
  std::string name;  // "world-0007"
  Placement placement = Placement::kLineOfSight;
  Motion motion = Motion::kStatic;
  RoomShape shape = RoomShape::kBox;
  FloorPlan plan;
  Ceiling ceiling;
  std::vector<Obstacle> obstacles;         // including an occluded world's blocking partition
  TriangleMesh shell;                      // the room alone
  TriangleMesh mesh;                       // shell and obstacles, as written to room.obj
  std::vector<SurfaceMaterial> materials;  // one per mesh surface, in mesh order
  Eigen::Vector3d array_position = Eigen::Vector3d::Zero();
  std::vector<Waypoint> source_trajectory;  // one waypoint: a fixed source
  SignalSchedule schedule;                  // continuous unless intermittent
  uint64_t scenario_seed = 0;               // the scenario's seed (noise of its runs)
  int attempts = 0;                         // draws tried before the category held
};

// The category of world `index`: combination index mod (placements x
// motions), placements varying slowest.
std::pair<Placement, Motion> WorldCategory(const SuiteSpec& suite, int64_t index);

// Draws world `index` of the suite. Throws rassl::Error naming the suite file
// and the world if no draw satisfies the category within kMaxWorldAttempts
// (a suite whose ranges leave no room, e.g. tiny rooms and many obstacles).
GeneratedWorld GenerateWorld(const SuiteSpec& suite, int64_t index);

// How many whole-world draws GenerateWorld tries.
inline constexpr int kMaxWorldAttempts = 400;

// The frame times of a suite's worlds: k / frame_rate while < duration.
std::vector<double> SuiteFrameTimes(const SuiteSpec& suite);

// Whether the direct (order-0) path from source to receiver is unblocked.
bool HasDirectPath(const ImageSourceSolver& solver, const Eigen::Vector3d& source,
                   const Eigen::Vector3d& receiver);

}  // namespace rassl::sim
