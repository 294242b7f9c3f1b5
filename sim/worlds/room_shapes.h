// Room shells for generated worlds: a floor plan made of grid cells (a box,
// an L, a U, a T, or a random orthogonal polygon), its outline, and the
// closed shell mesh with a flat or slanted (mono-pitch) ceiling. Every shape
// is a union of axis-aligned cells, so "is this rectangle inside the room"
// is a question about cells, and every outline is a simple polygon.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string_view>
#include <vector>

#include "sim/mesh/mesh.h"
#include "sim/worlds/world_random.h"

namespace rassl::sim {

enum class RoomShape { kBox, kL, kU, kT, kOrthogonal };

// "box", "l", "u", "t", "orthogonal".
std::string_view RoomShapeName(RoomShape shape);
std::optional<RoomShape> ParseRoomShape(std::string_view name);

// A floor plan: column edges xs (increasing, xs[0] = 0), row edges ys, and
// which cells are floor. Cell (i, j) spans [xs[i], xs[i+1]] x [ys[j], ys[j+1]].
struct FloorPlan {
  std::vector<double> xs;
  std::vector<double> ys;
  std::vector<std::vector<bool>> floor;  // floor[i][j], i along x, j along y
  // The outline: counter-clockwise, corners only (no collinear vertex).
  std::vector<Eigen::Vector2d> outline;
};

// The ceiling: height at the plan's origin plus a slope along x or y
// (z = height + slope * coordinate); slope 0 is a flat ceiling.
struct Ceiling {
  double height = 3.0;  // m
  double slope = 0.0;   // rise per metre, >= 0
  bool along_x = true;  // the slope's direction

  double HeightAt(const Eigen::Vector2d& p) const {
    return height + slope * (along_x ? p.x() : p.y());
  }
};

// Draws a floor plan of `shape` whose extent along x and along y is each
// drawn in [size_min, size_max] m, no cell narrower than kMinCellWidth (the
// plan grows if the range is too small for the shape's cells). The plan is
// turned by a random multiple of 90 degrees and maybe mirrored.
FloorPlan DrawFloorPlan(RoomShape shape, double size_min, double size_max, WorldRandom& random);

// The narrowest cell of a drawn plan, m: an arm of an L is at least this wide.
inline constexpr double kMinCellWidth = 2.0;

// Whether the closed rectangle lies inside the floor (every cell it
// overlaps is floor, and it lies within the grid).
bool InsideFloor(const FloorPlan& plan, const Eigen::AlignedBox2d& rect);

// Whether the plan is a rectangle (every cell is floor).
bool IsRectangle(const FloorPlan& plan);

// The lowest ceiling height over the whole plan, m.
double LowestCeiling(const FloorPlan& plan, const Ceiling& ceiling);

// The closed shell, normals inward: floor at z = 0, the ceiling above the
// outline, one wall per outline edge; surfaces "floor", "ceiling", "walls".
TriangleMesh BuildShell(const FloorPlan& plan, const Ceiling& ceiling);

// The outline of a cell mask, or nullopt if the floor cells are not one
// simply connected polygon (a hole, two pieces, or cells touching only at
// a corner). Exposed for tests.
std::optional<std::vector<Eigen::Vector2d>> TraceOutline(
    const std::vector<double>& xs, const std::vector<double>& ys,
    const std::vector<std::vector<bool>>& floor);

}  // namespace rassl::sim
