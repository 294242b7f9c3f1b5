// The suite file reader (sim/worlds/suite_file.h), written with the strict TOML
// reader the scenario file uses.
#include "sim/worlds/suite_file.h"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <iterator>

#include "core/error.h"
#include "core/formats/input_file.h"
#include "sim/scenario/presets.h"
#include "sim/scenario/scenario.h"
#include "sim/scenario/strict_toml.h"

namespace rassl::sim {
namespace {

using namespace strict_toml;  // the reader this file is written in

// A non-empty list of distinct names, each parsed by `parse`.
template <typename T, typename Parse>
std::vector<T> ReadNames(const KeyReader& r, std::string_view key, Parse parse,
                         const std::string& expected) {
  const toml::node* node = r.Get(key);
  const std::string path = r.Path(key);
  const toml::array& a = ToArray(r.ctx(), *node, path);
  if (a.empty()) FailAt(r.ctx(), node->source(), path + ": needs at least one entry");
  std::vector<T> values;
  for (size_t i = 0; i < a.size(); ++i) {
    const std::string text = ToText(r.ctx(), a[i], Index(path, i));
    const std::optional<T> value = parse(text);
    if (!value) Fail(r.ctx(), a[i], Index(path, i), "expected one of " + expected);
    if (std::find(values.begin(), values.end(), *value) != values.end()) {
      Fail(r.ctx(), a[i], Index(path, i), "listed twice");
    }
    values.push_back(*value);
  }
  return values;
}

// [lo, hi] within [min, max], lo <= hi.
Range ReadRange(const KeyReader& r, std::string_view key, double min, double max) {
  const toml::node& node = *r.Get(key);
  const std::string path = r.Path(key);
  const toml::array& a = ToArray(r.ctx(), node, path, 2);
  Range range{ToDouble(r.ctx(), a[0], Index(path, 0)), ToDouble(r.ctx(), a[1], Index(path, 1))};
  CheckClosedRange(r.ctx(), a[0], Index(path, 0), range.lo, min, max);
  CheckClosedRange(r.ctx(), a[1], Index(path, 1), range.hi, min, max);
  if (range.lo > range.hi) Fail(r.ctx(), a[1], Index(path, 1), "must be >= the lower bound");
  return range;
}

// [lo, hi] integers in [0, kMaxObstaclesPerKind], lo <= hi.
CountRange ReadCounts(const KeyReader& r, std::string_view key) {
  const toml::node& node = *r.Get(key);
  const std::string path = r.Path(key);
  const toml::array& a = ToArray(r.ctx(), node, path, 2);
  int64_t bounds[2];
  for (size_t i = 0; i < 2; ++i) {
    bounds[i] = ToInteger(r.ctx(), a[i], Index(path, i));
    if (bounds[i] < 0 || bounds[i] > kMaxObstaclesPerKind) {
      Fail(r.ctx(), a[i], Index(path, i), fmt::format("must be in [0, {}]", kMaxObstaclesPerKind));
    }
  }
  if (bounds[0] > bounds[1]) Fail(r.ctx(), a[1], Index(path, 1), "must be >= the lower bound");
  return {static_cast<int>(bounds[0]), static_cast<int>(bounds[1])};
}

std::optional<Placement> ParsePlacement(std::string_view name) {
  for (Placement p : {Placement::kLineOfSight, Placement::kOccluded, Placement::kAroundCorner}) {
    if (PlacementName(p) == name) return p;
  }
  return std::nullopt;
}

std::optional<Motion> ParseMotion(std::string_view name) {
  for (Motion m : {Motion::kStatic, Motion::kMoving, Motion::kIntermittent}) {
    if (MotionName(m) == name) return m;
  }
  return std::nullopt;
}

void ReadRooms(const Context& ctx, const toml::node& node, SuiteSpec& suite) {
  KeyReader r(ctx, ToTable(ctx, node, "rooms"), "rooms",
              {"shapes", "size", "height", "slanted_share", "max_slope"});
  if (r.Get("shapes")) {
    suite.shapes = ReadNames<RoomShape>(r, "shapes", ParseRoomShape,
                                        "\"box\", \"l\", \"u\", \"t\", \"orthogonal\"");
  }
  // 3 m .. 50 m: smaller leaves no room for an array and a source; larger
  // is a hall whose image sources an order-4 run cannot afford.
  if (r.Get("size")) suite.size = ReadRange(r, "size", 3.0, 50.0);
  if (r.Get("height")) suite.height = ReadRange(r, "height", 2.2, 20.0);
  ReadDouble(r, "slanted_share", suite.slanted_share, InRange(0.0, 1.0));
  ReadDouble(r, "max_slope", suite.max_slope, InRange(0.0, 1.0));
}

void ReadObstacles(const Context& ctx, const toml::node& node, SuiteSpec& suite) {
  KeyReader r(ctx, ToTable(ctx, node, "obstacles"), "obstacles",
              {"furniture", "partitions", "pillars"});
  if (r.Get("furniture")) suite.furniture = ReadCounts(r, "furniture");
  if (r.Get("partitions")) suite.partitions = ReadCounts(r, "partitions");
  if (r.Get("pillars")) suite.pillars = ReadCounts(r, "pillars");
}

SuiteSpec ReadSuite(const Context& ctx, const toml::table& root,
                    const std::filesystem::path& file) {
  KeyReader r(ctx, root, "",
              {"name", "seed", "worlds", "duration", "frame_rate", "max_order", "front_end", "map",
               "audio", "placements", "motions", "rooms", "obstacles"});
  SuiteSpec suite;
  suite.file = file;
  suite.name = file.stem().string();
  if (const toml::node* n = r.Get("name")) suite.name = ToText(ctx, *n, "name");

  // The seed and the number of worlds are required: they are the suite.
  const toml::node& seed = r.Require("seed");
  const int64_t seed_value = ToInteger(ctx, seed, "seed");
  if (seed_value < 0) Fail(ctx, seed, "seed", "must be >= 0");
  suite.seed = static_cast<uint64_t>(seed_value);
  const toml::node& worlds = r.Require("worlds");
  suite.worlds = ToInteger(ctx, worlds, "worlds");
  if (suite.worlds < 1 || suite.worlds > kMaxSuiteWorlds) {
    Fail(ctx, worlds, "worlds", fmt::format("must be in [1, {}]", kMaxSuiteWorlds));
  }

  // Every world's run settings.
  ReadDouble(r, "duration", suite.duration, InRange(0.0, kMaxWorldDuration));
  if (const toml::node* n = r.Get("duration")) CheckPositive(ctx, *n, "duration", suite.duration);
  ReadDouble(r, "frame_rate", suite.frame_rate, InRange(0.0, kMaxWorldFrameRate));
  if (const toml::node* n = r.Get("frame_rate")) {
    CheckPositive(ctx, *n, "frame_rate", suite.frame_rate);
  }
  if (const toml::node* n = r.Get("max_order")) {
    const int64_t order = ToInteger(ctx, *n, "max_order");
    if (order < 0 || order > kMaxReflectionOrder) {
      Fail(ctx, *n, "max_order", fmt::format("must be in [0, {}]", kMaxReflectionOrder));
    }
    suite.max_order = static_cast<int>(order);
  }
  if (const toml::node* n = r.Get("front_end")) {
    suite.front_end = ToText(ctx, *n, "front_end");
    if (!FrontEndPreset(suite.front_end))
      Fail(ctx, *n, "front_end", "expected \"ideal\" or \"paper\"");
  }
  if (const toml::node* n = r.Get("map")) {
    suite.map = ToText(ctx, *n, "map");
    if (!MapModelPreset(suite.map)) Fail(ctx, *n, "map", "expected \"ideal\" or \"slam\"");
  }
  if (const toml::node* n = r.Get("audio")) suite.audio = ToBool(ctx, *n, "audio");

  // The categories.
  if (r.Get("placements")) {
    suite.placements = ReadNames<Placement>(r, "placements", ParsePlacement,
                                            "\"line_of_sight\", \"occluded\", \"around_corner\"");
  }
  if (r.Get("motions")) {
    suite.motions =
        ReadNames<Motion>(r, "motions", ParseMotion, "\"static\", \"moving\", \"intermittent\"");
  }
  if (const toml::node* n = r.Get("rooms")) ReadRooms(ctx, *n, suite);
  if (const toml::node* n = r.Get("obstacles")) ReadObstacles(ctx, *n, suite);

  // Around a corner needs a room with a corner: a shape other than a box.
  const bool around_corner = std::find(suite.placements.begin(), suite.placements.end(),
                                       Placement::kAroundCorner) != suite.placements.end();
  const bool non_convex = std::any_of(suite.shapes.begin(), suite.shapes.end(),
                                      [](RoomShape s) { return s != RoomShape::kBox; });
  if (around_corner && !non_convex) {
    const toml::node* where = r.Get("placements");
    const std::string what =
        "placements: \"around_corner\" needs a room shape other than \"box\" in rooms.shapes";
    if (where == nullptr) throw Error(ctx.file, 0, what);
    FailAt(ctx, where->source(), what);
  }
  return suite;
}

}  // namespace

std::string_view PlacementName(Placement placement) {
  switch (placement) {
    case Placement::kLineOfSight:
      return "line_of_sight";
    case Placement::kOccluded:
      return "occluded";
    case Placement::kAroundCorner:
      return "around_corner";
  }
  return "line_of_sight";
}

std::string_view MotionName(Motion motion) {
  switch (motion) {
    case Motion::kStatic:
      return "static";
    case Motion::kMoving:
      return "moving";
    case Motion::kIntermittent:
      return "intermittent";
  }
  return "static";
}

SuiteSpec ParseSuite(std::string_view text, const std::filesystem::path& file) {
  const Context ctx{file.string()};
  const toml::table root = ParseDocument(ctx, text);
  return ReadSuite(ctx, root, file);
}

SuiteSpec LoadSuite(const std::filesystem::path& path) {
  CheckInputFile(path, "a suite file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string(), 0, "cannot open suite file");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error(path.string(), 0, "cannot read suite file");
  return ParseSuite(text, path);
}

}  // namespace rassl::sim
