// Floor plans as cell masks, their outlines, and shell meshes.
//
// A plan is a mask of grid cells with drawn column widths and row depths.
// The named shapes are fixed masks (L: 2 x 2 less a corner; U: 3 x 2 less the
// middle of one long side; T: 3 x 2 less two corners of one side); the
// orthogonal polygon grows a random connected set of cells on a 3 x 3 grid
// and keeps it only if it is simply connected with no corner-to-corner
// touch. The outline is the chain of cell edges between floor and non-floor
// (each floor cell's edges walked counter-clockwise, the shared ones
// cancelling), which is a simple counter-clockwise polygon exactly when the
// mask passes those checks.
#include "sim/worlds/room_shapes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <queue>
#include <utility>

#include "core/check.h"
#include "sim/mesh/mesh_builders.h"

namespace rassl::sim {
namespace {

using Mask = std::vector<std::vector<bool>>;  // mask[i][j], i along x

bool At(const Mask& mask, int i, int j) {
  if (i < 0 || j < 0 || i >= static_cast<int>(mask.size())) return false;
  if (j >= static_cast<int>(mask[i].size())) return false;
  return mask[i][j];
}

// A mask of nx x ny cells, all floor except those listed.
Mask MaskWithout(int nx, int ny, std::initializer_list<std::pair<int, int>> holes) {
  Mask mask(nx, std::vector<bool>(ny, true));
  for (auto [i, j] : holes) mask[i][j] = false;
  return mask;
}

// One of the eight symmetries of the square applied to a mask.
Mask Turn(Mask mask, bool transpose, bool flip_x, bool flip_y) {
  if (transpose) {
    Mask turned(mask[0].size(), std::vector<bool>(mask.size()));
    for (size_t i = 0; i < mask.size(); ++i) {
      for (size_t j = 0; j < mask[i].size(); ++j) turned[j][i] = mask[i][j];
    }
    mask = std::move(turned);
  }
  if (flip_x) std::reverse(mask.begin(), mask.end());
  if (flip_y) {
    for (auto& column : mask) std::reverse(column.begin(), column.end());
  }
  return mask;
}

// A random connected set of 4..7 cells on a 3 x 3 grid, grown from a random
// cell by adding random 4-neighbours; not a full rectangle.
Mask GrowOrthogonalMask(WorldRandom& random) {
  constexpr int kGrid = 3;
  for (;;) {
    Mask mask(kGrid, std::vector<bool>(kGrid, false));
    const int target = static_cast<int>(random.Integer(4, 7));
    mask[random.Integer(0, kGrid - 1)][random.Integer(0, kGrid - 1)] = true;
    int count = 1;
    while (count < target) {
      // The empty cells next to the region, in a fixed scan order.
      std::vector<std::pair<int, int>> frontier;
      for (int i = 0; i < kGrid; ++i) {
        for (int j = 0; j < kGrid; ++j) {
          if (mask[i][j]) continue;
          if (At(mask, i - 1, j) || At(mask, i + 1, j) || At(mask, i, j - 1) ||
              At(mask, i, j + 1)) {
            frontier.emplace_back(i, j);
          }
        }
      }
      const auto [i, j] = frontier[random.Integer(0, static_cast<int64_t>(frontier.size()) - 1)];
      mask[i][j] = true;
      ++count;
    }
    // Keep it if it is one simple polygon that is not a rectangle.
    std::vector<double> edges = {0, 1, 2, 3};
    const auto outline = TraceOutline(edges, edges, mask);
    if (outline && outline->size() > 4) return mask;
  }
}

// Cell edges along one axis: n cells, total extent drawn in [lo, hi], each
// cell at least kMinCellWidth.
std::vector<double> DrawEdges(int n, double lo, double hi, WorldRandom& random) {
  const double extent = std::max(random.Uniform(lo, hi), n * kMinCellWidth);
  std::vector<double> weights(n);
  double sum = 0.0;
  for (double& w : weights) sum += (w = random.Uniform(0.5, 1.5));
  std::vector<double> edges = {0.0};
  const double spare = extent - n * kMinCellWidth;
  // Widths to the centimetre (readable files); each stays >= kMinCellWidth.
  for (int i = 0; i < n; ++i) {
    const double width = kMinCellWidth + std::floor(100.0 * spare * weights[i] / sum) / 100.0;
    edges.push_back(std::round(100.0 * (edges.back() + width)) / 100.0);
  }
  return edges;
}

}  // namespace

std::string_view RoomShapeName(RoomShape shape) {
  switch (shape) {
    case RoomShape::kBox:
      return "box";
    case RoomShape::kL:
      return "l";
    case RoomShape::kU:
      return "u";
    case RoomShape::kT:
      return "t";
    case RoomShape::kOrthogonal:
      return "orthogonal";
  }
  return "box";
}

std::optional<RoomShape> ParseRoomShape(std::string_view name) {
  for (RoomShape shape :
       {RoomShape::kBox, RoomShape::kL, RoomShape::kU, RoomShape::kT, RoomShape::kOrthogonal}) {
    if (RoomShapeName(shape) == name) return shape;
  }
  return std::nullopt;
}

std::optional<std::vector<Eigen::Vector2d>> TraceOutline(const std::vector<double>& xs,
                                                         const std::vector<double>& ys,
                                                         const Mask& floor) {
  const int nx = static_cast<int>(xs.size()) - 1;
  const int ny = static_cast<int>(ys.size()) - 1;
  RASSL_CHECK_MSG(nx >= 1 && ny >= 1 && static_cast<int>(floor.size()) == nx,
                  "grid " << nx << " x " << ny << ", mask of " << floor.size() << " columns");

  // One piece: a walk over floor cells reaches them all.
  std::vector<std::pair<int, int>> cells;
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      if (At(floor, i, j)) cells.emplace_back(i, j);
    }
  }
  if (cells.empty()) return std::nullopt;
  const auto flood = [&](bool value, std::pair<int, int> start, int lo_i, int hi_i, int lo_j,
                         int hi_j) {
    std::map<std::pair<int, int>, bool> seen;
    std::queue<std::pair<int, int>> queue;
    queue.push(start);
    seen[start] = true;
    while (!queue.empty()) {
      const auto [i, j] = queue.front();
      queue.pop();
      for (auto [di, dj] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
        const std::pair<int, int> n{i + di, j + dj};
        if (n.first < lo_i || n.first > hi_i || n.second < lo_j || n.second > hi_j) continue;
        if (At(floor, n.first, n.second) != value || seen.count(n)) continue;
        seen[n] = true;
        queue.push(n);
      }
    }
    return seen;
  };
  if (flood(true, cells.front(), 0, nx - 1, 0, ny - 1).size() != cells.size()) return std::nullopt;

  // No hole: every empty cell is reached from outside the grid.
  const auto outside = flood(false, {-1, -1}, -1, nx, -1, ny);
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      if (!At(floor, i, j) && !outside.count({i, j})) return std::nullopt;
    }
  }

  // No corner-to-corner touch (the outline would visit a vertex twice).
  for (int i = 1; i < nx; ++i) {
    for (int j = 1; j < ny; ++j) {
      const bool a = At(floor, i - 1, j - 1), b = At(floor, i, j - 1);
      const bool c = At(floor, i - 1, j), d = At(floor, i, j);
      if ((a && d && !b && !c) || (b && c && !a && !d)) return std::nullopt;
    }
  }

  // The boundary edges, each floor cell walked counter-clockwise.
  std::map<std::pair<int, int>, std::pair<int, int>> next;
  for (auto [i, j] : cells) {
    if (!At(floor, i, j - 1)) next[{i, j}] = {i + 1, j};
    if (!At(floor, i + 1, j)) next[{i + 1, j}] = {i + 1, j + 1};
    if (!At(floor, i, j + 1)) next[{i + 1, j + 1}] = {i, j + 1};
    if (!At(floor, i - 1, j)) next[{i, j + 1}] = {i, j};
  }

  // Chain them from the lowest vertex, keeping corners only.
  std::vector<std::pair<int, int>> chain;
  std::pair<int, int> v = next.begin()->first;
  do {
    chain.push_back(v);
    v = next.at(v);
  } while (v != chain.front() && chain.size() <= next.size());
  if (chain.size() != next.size()) return std::nullopt;
  std::vector<Eigen::Vector2d> outline;
  const size_t n = chain.size();
  for (size_t k = 0; k < n; ++k) {
    const auto& p = chain[(k + n - 1) % n];
    const auto& q = chain[k];
    const auto& r = chain[(k + 1) % n];
    const bool straight = (p.first == q.first && q.first == r.first) ||
                          (p.second == q.second && q.second == r.second);
    if (!straight) outline.emplace_back(xs[q.first], ys[q.second]);
  }
  return outline;
}

FloorPlan DrawFloorPlan(RoomShape shape, double size_min, double size_max, WorldRandom& random) {
  RASSL_CHECK_MSG(size_min > 0.0 && size_min <= size_max, size_min << " .. " << size_max);
  // The cell mask of the shape, in one of its eight orientations.
  Mask mask;
  switch (shape) {
    case RoomShape::kBox:
      mask = MaskWithout(1, 1, {});
      break;
    case RoomShape::kL:
      mask = MaskWithout(2, 2, {{1, 1}});
      break;
    case RoomShape::kU:
      mask = MaskWithout(3, 2, {{1, 1}});
      break;
    case RoomShape::kT:
      mask = MaskWithout(3, 2, {{0, 0}, {2, 0}});
      break;
    case RoomShape::kOrthogonal:
      mask = GrowOrthogonalMask(random);
      break;
  }
  const bool transpose = random.Chance(0.5);
  const bool flip_x = random.Chance(0.5);
  const bool flip_y = random.Chance(0.5);
  mask = Turn(mask, transpose, flip_x, flip_y);

  // Cell sizes, then the outline.
  FloorPlan plan;
  plan.floor = mask;
  plan.xs = DrawEdges(static_cast<int>(mask.size()), size_min, size_max, random);
  plan.ys = DrawEdges(static_cast<int>(mask[0].size()), size_min, size_max, random);
  auto outline = TraceOutline(plan.xs, plan.ys, plan.floor);
  RASSL_CHECK_MSG(outline.has_value(), "shape " << RoomShapeName(shape) << " gave no outline");
  plan.outline = std::move(*outline);
  return plan;
}

bool InsideFloor(const FloorPlan& plan, const Eigen::AlignedBox2d& rect) {
  if (rect.isEmpty()) return false;
  if (rect.min().x() < plan.xs.front() || rect.max().x() > plan.xs.back() ||
      rect.min().y() < plan.ys.front() || rect.max().y() > plan.ys.back()) {
    return false;
  }
  // Every cell whose interior the rectangle overlaps must be floor.
  for (size_t i = 0; i + 1 < plan.xs.size(); ++i) {
    for (size_t j = 0; j + 1 < plan.ys.size(); ++j) {
      const bool overlaps = plan.xs[i + 1] > rect.min().x() && plan.xs[i] < rect.max().x() &&
                            plan.ys[j + 1] > rect.min().y() && plan.ys[j] < rect.max().y();
      if (overlaps && !plan.floor[i][j]) return false;
    }
  }
  return true;
}

bool IsRectangle(const FloorPlan& plan) { return plan.outline.size() == 4; }

double LowestCeiling(const FloorPlan& plan, const Ceiling& ceiling) {
  // A plane's lowest point over a polygon is at a corner.
  double lowest = ceiling.HeightAt(plan.outline.front());
  for (const Eigen::Vector2d& p : plan.outline) lowest = std::min(lowest, ceiling.HeightAt(p));
  return lowest;
}

TriangleMesh BuildShell(const FloorPlan& plan, const Ceiling& ceiling) {
  // A prism of height 1, then the top ring lifted onto the ceiling plane:
  // the lift keeps every vertex's order along z, so windings stay inward.
  constexpr double kTop = 1.0;
  TriangleMesh mesh =
      MakeExtrudedPolygon(plan.outline, 0.0, kTop, "floor", "ceiling", {"walls"}, Facing::kInward);
  for (Eigen::Vector3d& v : mesh.vertices) {
    if (v.z() == kTop) v.z() = ceiling.HeightAt(v.head<2>());
  }
  return mesh;
}

}  // namespace rassl::sim
