// The world generator (sim/worlds/world_generator.h). Each attempt draws a whole
// world from the world's random stream: room, obstacles, source and array;
// an occluded world also gets a partition between the two. The attempt is
// kept if the points are in the air at every frame (the simulator's own
// test, IsInAir) and the category holds at every frame (order-0 paths of
// the image-source solver, on the full mesh and on the empty shell).
// Attempts follow one another on the same stream, so the result is still a
// function of (suite seed, world index).
#include "sim/worlds/world_generator.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/check.h"
#include "core/error.h"
#include "sim/mesh/mesh_builders.h"
#include "sim/mesh/mesh_checks.h"
#include "sim/scenario/trajectory.h"

namespace rassl::sim {
namespace {

// Room for people and hardware: the source and array stay this far from
// every surface (the simulator needs them strictly in the air; the margin
// keeps a voxel map's surfaces off them too), obstacles this far from walls
// and from one another, and the pair this far apart horizontally.
constexpr double kPointClearance = 0.35;  // m
constexpr double kObstacleGap = 0.3;      // m, obstacle to wall and to obstacle
constexpr double kMinSeparation = 1.5;    // m, array to source, horizontally
// Obstacles stand this far above the floor and pillars stop this far below
// the ceiling, so no obstacle face is coplanar with or touches the shell (a
// shared plane would merge faces of two components in the image sources).
constexpr double kShellGap = 0.02;  // m
// Tries per part of an attempt before the whole world is drawn again.
constexpr int kObstacleTries = 30;
constexpr int kPlacementTries = 40;

// Drawn lengths are rounded to the millimetre before any check, so the
// scenario files are readable and say exactly what was checked.
double Millimetres(double x) { return std::round(x * 1000.0) / 1000.0; }

// A random point on the floor plan (uniform in a random floor cell).
Eigen::Vector2d DrawFloorPoint(const FloorPlan& plan, WorldRandom& random) {
  std::vector<std::pair<size_t, size_t>> cells;
  for (size_t i = 0; i + 1 < plan.xs.size(); ++i) {
    for (size_t j = 0; j + 1 < plan.ys.size(); ++j) {
      if (plan.floor[i][j]) cells.emplace_back(i, j);
    }
  }
  const auto [i, j] = cells[random.Integer(0, static_cast<int64_t>(cells.size()) - 1)];
  return {Millimetres(random.Uniform(plan.xs[i], plan.xs[i + 1])),
          Millimetres(random.Uniform(plan.ys[j], plan.ys[j + 1]))};
}

// The footprint of a box grown by `margin` on every side.
Eigen::AlignedBox2d Footprint(const Eigen::AlignedBox3d& box, double margin) {
  const Eigen::Vector2d grow = Eigen::Vector2d::Constant(margin);
  return {box.min().head<2>() - grow, box.max().head<2>() + grow};
}

// Whether a new obstacle fits: inside the floor with the wall gap, apart
// from every other obstacle by the gap.
bool Fits(const FloorPlan& plan, const std::vector<Obstacle>& obstacles,
          const Eigen::AlignedBox3d& box) {
  if (!InsideFloor(plan, Footprint(box, kObstacleGap))) return false;
  for (const Obstacle& other : obstacles) {
    if (Footprint(other.box, kObstacleGap).intersects(Footprint(box, 0.0))) return false;
  }
  return true;
}

// One obstacle of a kind, its size drawn from what such things measure:
// furniture as tables, desks and cabinets; partitions as office screens or
// walls of board; pillars as structural columns, floor to ceiling.
std::optional<Obstacle> DrawObstacle(Obstacle::Kind kind, const FloorPlan& plan,
                                     const Ceiling& ceiling, const std::vector<Obstacle>& obstacles,
                                     WorldRandom& random) {
  const double lowest = LowestCeiling(plan, ceiling);
  for (int t = 0; t < kObstacleTries; ++t) {
    Eigen::Vector3d size = Eigen::Vector3d::Zero();
    switch (kind) {
      case Obstacle::Kind::kFurniture:
        size = {random.Uniform(0.4, 1.8), random.Uniform(0.4, 1.0), random.Uniform(0.4, 1.2)};
        break;
      case Obstacle::Kind::kPartition:
        size = {random.Uniform(1.0, 3.0), 0.1, random.Uniform(1.5, std::min(2.4, lowest - 0.3))};
        break;
      case Obstacle::Kind::kPillar: {
        const double side = random.Uniform(0.3, 0.6);
        size = {side, side, lowest - 2.0 * kShellGap};
        break;
      }
    }
    if (random.Chance(0.5)) std::swap(size.x(), size.y());
    for (int k = 0; k < 3; ++k) size[k] = Millimetres(size[k]);
    const Eigen::Vector2d at = DrawFloorPoint(plan, random);
    const Eigen::Vector3d min(at.x() - 0.5 * size.x(), at.y() - 0.5 * size.y(), kShellGap);
    const Obstacle obstacle{kind, Eigen::AlignedBox3d(min, min + size)};
    if (Fits(plan, obstacles, obstacle.box)) return obstacle;
  }
  return std::nullopt;
}

// The shell with every obstacle, surfaces named as the obstacle kinds.
TriangleMesh WorldMesh(const TriangleMesh& shell, const std::vector<Obstacle>& obstacles) {
  TriangleMesh mesh = shell;
  for (const Obstacle& obstacle : obstacles) {
    AppendMesh(mesh, MakeBox(obstacle.box.min(), obstacle.box.max(), ObstacleSurface(obstacle.kind),
                             Facing::kOutward));
  }
  return mesh;
}

// The source's trajectory: a fixed point, or a straight walk of 1.5-3 m at
// constant height from t = 0 to the end of the run (held after).
std::vector<Waypoint> DrawSource(Motion motion, const FloorPlan& plan, double top, double duration,
                                 WorldRandom& random) {
  const Eigen::Vector2d start = DrawFloorPoint(plan, random);
  const double z = Millimetres(random.Uniform(0.8, std::min(1.8, top)));
  if (motion != Motion::kMoving) return {{0.0, {start.x(), start.y(), z}}};
  const double heading = random.Uniform(0.0, 2.0 * M_PI);
  const double length = random.Uniform(1.5, 3.0);
  const Eigen::Vector2d end =
      start + length * Eigen::Vector2d(std::cos(heading), std::sin(heading));
  return {{0.0, {start.x(), start.y(), z}},
          {duration, {Millimetres(end.x()), Millimetres(end.y()), z}}};
}

// An intermittent source sounds 1.5-3 s, then pauses 1-2.5 s, from t = 0.
SignalSchedule DrawSchedule(Motion motion, WorldRandom& random) {
  SignalSchedule schedule;
  if (motion != Motion::kIntermittent) return schedule;
  schedule.kind = SignalSchedule::Kind::kPeriodic;
  schedule.on_duration = Millimetres(random.Uniform(1.5, 3.0));
  schedule.off_duration = Millimetres(random.Uniform(1.0, 2.5));
  return schedule;
}

// A partition across the line from the array to the source's mean position,
// at its middle, taller than both: what makes an occluded world occluded.
std::optional<Obstacle> DrawBlocker(const FloorPlan& plan, const Ceiling& ceiling,
                                    const std::vector<Obstacle>& obstacles,
                                    const Eigen::Vector3d& array,
                                    const std::vector<Eigen::Vector3d>& sources,
                                    WorldRandom& random) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& s : sources) mean += s / static_cast<double>(sources.size());
  double highest = array.z();
  for (const Eigen::Vector3d& s : sources) highest = std::max(highest, s.z());
  const Eigen::Vector2d mid =
      (0.5 * (array.head<2>() + mean.head<2>())).unaryExpr([](double x) { return Millimetres(x); });
  const Eigen::Vector2d d = mean.head<2>() - array.head<2>();
  const double top =
      Millimetres(std::min(highest + random.Uniform(0.6, 1.2), LowestCeiling(plan, ceiling) - 0.3));
  if (top <= highest + 0.3) return std::nullopt;
  const double length = Millimetres(random.Uniform(2.0, 3.5));
  constexpr double kThickness = 0.1;
  // Across the dominant direction of the line.
  const bool across_x = std::abs(d.x()) >= std::abs(d.y());
  const Eigen::Vector2d half = across_x ? Eigen::Vector2d(0.5 * kThickness, 0.5 * length)
                                        : Eigen::Vector2d(0.5 * length, 0.5 * kThickness);
  const Obstacle blocker{
      Obstacle::Kind::kPartition,
      Eigen::AlignedBox3d(Eigen::Vector3d(mid.x() - half.x(), mid.y() - half.y(), kShellGap),
                          Eigen::Vector3d(mid.x() + half.x(), mid.y() + half.y(), top))};
  if (!Fits(plan, obstacles, blocker.box)) return std::nullopt;
  return blocker;
}

// Whether the direct path is (`want` true) or is not there at every frame.
bool DirectAtEveryFrame(const ImageSourceSolver& solver, const Eigen::Vector3d& array,
                        const std::vector<Eigen::Vector3d>& sources, bool want) {
  return std::all_of(sources.begin(), sources.end(), [&](const Eigen::Vector3d& s) {
    return HasDirectPath(solver, s, array) == want;
  });
}

// The materials of the mesh's surfaces, one drawn row each.
std::vector<SurfaceMaterial> DrawMaterials(const TriangleMesh& mesh, WorldRandom& random) {
  std::vector<SurfaceMaterial> materials;
  for (const std::string& surface : mesh.surface_names) {
    MaterialUse use = MaterialUse::kWall;
    if (surface == "floor") use = MaterialUse::kFloor;
    if (surface == "ceiling") use = MaterialUse::kCeiling;
    if (surface == "furniture") use = MaterialUse::kFurniture;
    if (surface == "partitions") use = MaterialUse::kPartition;
    if (surface == "pillars") use = MaterialUse::kPillar;
    const auto rows = MaterialsFor(use);
    materials.push_back({surface, rows[random.Integer(0, static_cast<int64_t>(rows.size()) - 1)]});
  }
  return materials;
}

// One whole attempt; nullopt when some part did not fit or the category failed.
std::optional<GeneratedWorld> Attempt(const SuiteSpec& suite, Placement placement, Motion motion,
                                      const std::vector<double>& times, WorldRandom& random) {
  GeneratedWorld world;
  world.placement = placement;
  world.motion = motion;

  // The room: around a corner needs a shape with a corner.
  std::vector<RoomShape> shapes;
  for (RoomShape s : suite.shapes) {
    if (placement != Placement::kAroundCorner || s != RoomShape::kBox) shapes.push_back(s);
  }
  world.shape = shapes[random.Integer(0, static_cast<int64_t>(shapes.size()) - 1)];
  world.plan = DrawFloorPlan(world.shape, suite.size.lo, suite.size.hi, random);
  world.ceiling.height = Millimetres(random.Uniform(suite.height.lo, suite.height.hi));
  if (random.Chance(suite.slanted_share)) {
    world.ceiling.slope = Millimetres(random.Uniform(0.0, suite.max_slope));
    world.ceiling.along_x = random.Chance(0.5);
  }
  world.shell = BuildShell(world.plan, world.ceiling);

  // Obstacles; one that does not fit after its tries is left out.
  const auto count = [&](const CountRange& r) { return random.Integer(r.lo, r.hi); };
  const int64_t furniture = count(suite.furniture);
  const int64_t partitions = count(suite.partitions);
  const int64_t pillars = count(suite.pillars);
  for (auto [kind, n] : {std::pair{Obstacle::Kind::kFurniture, furniture},
                         std::pair{Obstacle::Kind::kPartition, partitions},
                         std::pair{Obstacle::Kind::kPillar, pillars}}) {
    for (int64_t k = 0; k < n; ++k) {
      if (auto o = DrawObstacle(kind, world.plan, world.ceiling, world.obstacles, random)) {
        world.obstacles.push_back(*o);
      }
    }
  }

  // Source and array, tried a few times in this room.
  const double top = LowestCeiling(world.plan, world.ceiling) - kPointClearance - 0.1;
  const ImageSourceSolver shell_solver(world.shell);
  for (int t = 0; t < kPlacementTries; ++t) {
    const Eigen::Vector2d a = DrawFloorPoint(world.plan, random);
    const Eigen::Vector3d array(a.x(), a.y(), Millimetres(random.Uniform(0.5, std::min(1.5, top))));
    std::vector<Waypoint> trajectory = DrawSource(motion, world.plan, top, suite.duration, random);
    std::vector<Eigen::Vector3d> sources;
    for (double time : times) sources.push_back(PositionAt(trajectory, time));
    const bool apart = std::all_of(sources.begin(), sources.end(), [&](const Eigen::Vector3d& s) {
      return (s - array).head<2>().norm() >= kMinSeparation;
    });
    if (!apart) continue;

    // The category on the empty shell first (cheap, and it decides corners).
    const bool shell_direct = DirectAtEveryFrame(shell_solver, array, sources, true);
    const bool shell_blocked = DirectAtEveryFrame(shell_solver, array, sources, false);
    if (placement == Placement::kAroundCorner ? !shell_blocked : !shell_direct) continue;

    std::vector<Obstacle> obstacles = world.obstacles;
    if (placement == Placement::kOccluded) {
      auto blocker = DrawBlocker(world.plan, world.ceiling, obstacles, array, sources, random);
      if (!blocker) continue;
      obstacles.push_back(*blocker);
    }
    TriangleMesh mesh = WorldMesh(world.shell, obstacles);
    CheckClosed(mesh, "generated world");
    OrientTowardAir(mesh);

    // In the air at every frame, as the simulator will require.
    if (!IsInAir(mesh, array, kPointClearance)) continue;
    const bool in_air = std::all_of(sources.begin(), sources.end(), [&](const Eigen::Vector3d& s) {
      return IsInAir(mesh, s, kPointClearance);
    });
    if (!in_air) continue;

    // The category on the full mesh.
    const ImageSourceSolver solver(mesh);
    const bool want_direct = placement == Placement::kLineOfSight;
    if (!DirectAtEveryFrame(solver, array, sources, want_direct)) continue;

    world.obstacles = std::move(obstacles);
    world.mesh = std::move(mesh);
    world.array_position = array;
    world.source_trajectory = std::move(trajectory);
    world.schedule = DrawSchedule(motion, random);
    world.materials = DrawMaterials(world.mesh, random);
    world.scenario_seed = random.Bits() >> 32;
    return world;
  }
  return std::nullopt;
}

}  // namespace

std::string ObstacleSurface(Obstacle::Kind kind) {
  switch (kind) {
    case Obstacle::Kind::kFurniture:
      return "furniture";
    case Obstacle::Kind::kPartition:
      return "partitions";
    case Obstacle::Kind::kPillar:
      return "pillars";
  }
  return "furniture";
}

std::pair<Placement, Motion> WorldCategory(const SuiteSpec& suite, int64_t index) {
  RASSL_CHECK_GE(index, 0);
  const auto combinations = static_cast<int64_t>(suite.placements.size() * suite.motions.size());
  const int64_t k = index % combinations;
  const auto motions = static_cast<int64_t>(suite.motions.size());
  return {suite.placements[static_cast<size_t>(k / motions)],
          suite.motions[static_cast<size_t>(k % motions)]};
}

std::vector<double> SuiteFrameTimes(const SuiteSpec& suite) {
  std::vector<double> times;
  for (int64_t k = 0;; ++k) {
    const double t = static_cast<double>(k) / suite.frame_rate;
    if (!(t < suite.duration)) break;
    times.push_back(t);
  }
  return times;
}

bool HasDirectPath(const ImageSourceSolver& solver, const Eigen::Vector3d& source,
                   const Eigen::Vector3d& receiver) {
  const std::vector<SpecularPath> paths = solver.FindPaths(source, receiver, 0);
  return std::any_of(paths.begin(), paths.end(),
                     [](const SpecularPath& p) { return p.order == 0; });
}

GeneratedWorld GenerateWorld(const SuiteSpec& suite, int64_t index) {
  const auto [placement, motion] = WorldCategory(suite, index);
  const std::vector<double> times = SuiteFrameTimes(suite);
  WorldRandom random(suite.seed, static_cast<uint64_t>(index));
  for (int attempt = 1; attempt <= kMaxWorldAttempts; ++attempt) {
    std::optional<GeneratedWorld> world = Attempt(suite, placement, motion, times, random);
    if (!world) continue;
    world->index = index;
    world->name = fmt::format("world-{:04d}", index);
    world->attempts = attempt;
    return std::move(*world);
  }
  throw Error(suite.file.string(), 0,
              fmt::format("world {}: no {} / {} world found in {} draws (rooms too small for "
                          "the obstacles, or a category the shapes cannot give)",
                          index, PlacementName(placement), MotionName(motion), kMaxWorldAttempts));
}

}  // namespace rassl::sim
