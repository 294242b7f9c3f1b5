// Rooms for the image-source tests and benchmark (issue 13's rows): the
// shoebox, the L room, a room with a box obstacle, walls tiled into many
// coplanar triangles (one surface, or one per tile), and rooms furnished with
// many separate boxes. Built in code with fixed seeds, header-only so that
// bench/image_sources_benchmark.cpp builds the same rooms the tests check.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "sim/mesh/mesh.h"
#include "sim/mesh/mesh_builders.h"
#include "sim/mesh/mesh_checks.h"

namespace rassl::sim::test_rooms {

inline TriangleMesh Shoebox() {
  return MakeBox({0, 0, 0}, {7, 7, 3}, kRoomSideNames, Facing::kInward);
}

inline TriangleMesh LRoom() {
  const std::vector<Eigen::Vector2d> polygon = {{0, 0}, {8, 0}, {8, 4}, {4, 4}, {4, 8}, {0, 8}};
  return MakeExtrudedPolygon(polygon, 0.0, 3.0, "floor", "ceiling",
                             {"south", "east", "notch_south", "notch_west", "north", "west"},
                             Facing::kInward);
}

// The 7 x 6 x 3 m room with one box obstacle standing on the floor.
inline TriangleMesh RoomWithBox() {
  TriangleMesh room = MakeBox({0, 0, 0}, {7, 6, 3}, kRoomSideNames, Facing::kInward);
  AppendMesh(room, MakeBox({2.0, 2.5, 0.3}, {2.6, 4.0, 1.8}, "obstacle", Facing::kOutward));
  return room;
}

// The box [min, max] with every side cut into n x n quads (2 n^2 coplanar
// triangles per side), facing inward. With `surface_per_tile` every triangle
// has its own surface ("tile_<k>"), else the sides have kRoomSideNames.
// Grid vertices are computed by one formula, so neighbouring sides share
// their border vertices exactly (the mesh is closed).
inline TriangleMesh TiledBox(const Eigen::Vector3d& min, const Eigen::Vector3d& max, int n,
                             bool surface_per_tile) {
  TriangleMesh mesh;
  const auto at = [&](int axis, int i) {
    return min[axis] + (max[axis] - min[axis]) * static_cast<double>(i) / n;
  };
  for (int side = 0; side < 6; ++side) {
    // The side's fixed axis, and the two axes it spans.
    const int axis = side / 2;
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    const double fixed = side % 2 == 0 ? min[axis] : max[axis];
    const int base = static_cast<int>(mesh.vertices.size());
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; j <= n; ++j) {
        Eigen::Vector3d v;
        v[axis] = fixed;
        v[a] = at(a, i);
        v[b] = at(b, j);
        mesh.vertices.push_back(v);
      }
    }
    // Inward: the normal points to +axis on the min side, -axis on the max side.
    const bool flip = side % 2 == 1;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        const int v00 = base + i * (n + 1) + j, v10 = v00 + n + 1, v01 = v00 + 1, v11 = v10 + 1;
        const Eigen::Vector3i t0 =
            flip ? Eigen::Vector3i(v00, v11, v10) : Eigen::Vector3i(v00, v10, v11);
        const Eigen::Vector3i t1 =
            flip ? Eigen::Vector3i(v00, v01, v11) : Eigen::Vector3i(v00, v11, v01);
        for (const Eigen::Vector3i& t : {t0, t1}) {
          mesh.triangles.push_back(t);
          if (surface_per_tile) {
            mesh.triangle_surfaces.push_back(static_cast<int>(mesh.surface_names.size()));
            mesh.surface_names.push_back("tile_" + std::to_string(mesh.triangles.size() - 1));
          } else {
            mesh.triangle_surfaces.push_back(side);
          }
        }
      }
    }
    if (!surface_per_tile && side == 5) {
      mesh.surface_names.assign(kRoomSideNames.begin(), kRoomSideNames.end());
    }
  }
  return mesh;
}

// A 12 x 10 x 3 m room holding `count` separate boxes (0.3-0.9 m wide,
// 0.4-2.0 m tall, some floating), one per cell of a grid so none overlap or
// touch, placed by a seeded RNG; the room's sides cut into
// `tiles_per_side`^2 quads (2 triangles each), like a scanned room's.
inline TriangleMesh FurnishedRoom(int count, uint64_t seed, int tiles_per_side = 1) {
  TriangleMesh room = tiles_per_side > 1
                          ? TiledBox({0, 0, 0}, {12, 10, 3}, tiles_per_side, false)
                          : MakeBox({0, 0, 0}, {12, 10, 3}, kRoomSideNames, Facing::kInward);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int columns = 12;
  const int rows = std::max(1, (count + columns - 1) / columns);
  const double cell_x = 11.0 / columns, cell_y = 9.0 / rows;
  for (int k = 0; k < count; ++k) {
    const double x0 = 0.5 + (k % columns) * cell_x, y0 = 0.5 + (k / columns) * cell_y;
    const double wx = std::min(0.3 + 0.6 * unit(rng), 0.8 * cell_x);
    const double wy = std::min(0.3 + 0.6 * unit(rng), 0.8 * cell_y);
    const double z0 = unit(rng) < 0.3 ? 0.3 + 0.8 * unit(rng) : 0.0;
    const double z1 = std::min(z0 + 0.4 + 1.6 * unit(rng), 2.7);
    const double ox = x0 + (cell_x - wx) * 0.9 * unit(rng);
    const double oy = y0 + (cell_y - wy) * 0.9 * unit(rng);
    // Boxes on the floor stand 2 mm above it, so they share no plane with it.
    AppendMesh(room, MakeBox({ox, oy, std::max(z0, 0.002)}, {ox + wx, oy + wy, z1}, "box",
                             Facing::kOutward));
  }
  return room;
}

// A uniform random point of the mesh's air, at least `clearance` from surfaces.
inline Eigen::Vector3d RandomAirPoint(const TriangleMesh& mesh, std::mt19937_64& rng,
                                      double clearance) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::AlignedBox3d bounds = mesh.Bounds();
  for (;;) {
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) p[k] = bounds.min()[k] + unit(rng) * bounds.sizes()[k];
    if (IsInAir(mesh, p, clearance)) return p;
  }
}

}  // namespace rassl::sim::test_rooms
