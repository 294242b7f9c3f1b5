// A benchmark suite file (SUITE.toml): how `rassl generate` draws its worlds.
// Read as strictly as a scenario (sim/scenario/strict_toml.h): an unknown key, a
// missing key, a wrong type or an out-of-range value is an error naming the
// file, line and column. Every key is documented in scenes/suites/standard.toml.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "sim/worlds/room_shapes.h"

namespace rassl::sim {

// Where the source is relative to the array.
enum class Placement { kLineOfSight, kOccluded, kAroundCorner };
// How the source behaves over time.
enum class Motion { kStatic, kMoving, kIntermittent };

std::string_view PlacementName(
    Placement placement);                    // "line_of_sight", "occluded", "around_corner"
std::string_view MotionName(Motion motion);  // "static", "moving", "intermittent"

// A [lo, hi] range read from a two-element array.
struct Range {
  double lo = 0.0;
  double hi = 0.0;
};
struct CountRange {
  int lo = 0;
  int hi = 0;
};

// The caps of a suite file: enough for any benchmark, small enough that a
// typo cannot ask for a year of generation.
inline constexpr int64_t kMaxSuiteWorlds = 100000;
inline constexpr int kMaxObstaclesPerKind = 12;
inline constexpr double kMaxWorldDuration = 600.0;   // s
inline constexpr double kMaxWorldFrameRate = 100.0;  // frames/s

struct SuiteSpec {
  std::filesystem::path file;
  std::string name;  // default: the file's stem
  uint64_t seed = 0;
  int64_t worlds = 0;
  // Every world's scenario settings.
  double duration = 10.0;   // s
  double frame_rate = 4.0;  // frames/s
  int max_order = 4;
  std::string front_end = "paper";  // a sim/scenario/presets.h front-end preset
  std::string map = "slam";         // a map-model preset
  bool audio = false;               // worlds render audio ([audio] in each scenario)
  // The categories, crossed: world i takes combination i mod (placements x
  // motions), placements varying slowest.
  std::vector<Placement> placements = {Placement::kLineOfSight, Placement::kOccluded,
                                       Placement::kAroundCorner};
  std::vector<Motion> motions = {Motion::kStatic, Motion::kMoving, Motion::kIntermittent};
  // [rooms]
  std::vector<RoomShape> shapes = {RoomShape::kBox, RoomShape::kL, RoomShape::kU, RoomShape::kT,
                                   RoomShape::kOrthogonal};
  Range size{5.0, 12.0};       // m, the plan's extent along x and along y
  Range height{2.6, 4.0};      // m, the ceiling's lowest height
  double slanted_share = 0.3;  // share of rooms with a slanted ceiling
  double max_slope = 0.25;     // rise per metre of a slanted ceiling
  // [obstacles]: how many of each, drawn uniformly in the range.
  CountRange furniture{0, 3};
  CountRange partitions{0, 1};
  CountRange pillars{0, 1};
};

// Reads and checks a suite file; throws rassl::Error with file and line.
SuiteSpec LoadSuite(const std::filesystem::path& path);
// The same from text in memory; `file` names it in errors.
SuiteSpec ParseSuite(std::string_view text, const std::filesystem::path& file);

}  // namespace rassl::sim
