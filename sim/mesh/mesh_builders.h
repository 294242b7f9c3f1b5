// Small mesh builders for tests and the shipped scenes: boxes, extruded
// polygons (rooms that are not boxes), rigid motions and scaling, and an OBJ
// writer, so every scene file is generated from code and can be checked
// against it.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "sim/mesh/mesh.h"

namespace rassl::sim {

// Which way the triangle normals (right-hand rule) of a closed builder mesh
// point: into it (a room, air inside) or out of it (an occluder).
enum class Facing { kInward, kOutward };

// The six sides of an axis-aligned box, in the order MakeBox takes names.
enum BoxSide { kXMin = 0, kXMax = 1, kYMin = 2, kYMax = 3, kZMin = 4, kZMax = 5 };

// The names the shipped rooms use for the sides of a box room, in BoxSide
// order: x = 0 is west, y = 0 is south, z = 0 is the floor.
inline const std::array<std::string, 6> kRoomSideNames = {"wall_west",  "wall_east", "wall_south",
                                                          "wall_north", "floor",     "ceiling"};

// A closed box [min, max], two triangles per side, sides named in BoxSide
// order. Requires min < max in every coordinate.
TriangleMesh MakeBox(const Eigen::Vector3d& min, const Eigen::Vector3d& max,
                     const std::array<std::string, 6>& side_surfaces, Facing facing);

// A closed box whose six sides all have one surface name.
TriangleMesh MakeBox(const Eigen::Vector3d& min, const Eigen::Vector3d& max,
                     const std::string& surface, Facing facing);

// Appends `other` to `mesh`: its vertices and triangles, its surfaces merged
// with those of the same name.
void AppendMesh(TriangleMesh& mesh, const TriangleMesh& other);

// A simple polygon in the xy plane (either winding, no repeated vertex, no
// three consecutive collinear vertices) extruded from z0 to z1 as a closed
// mesh: floor at z0 and ceiling at z1 triangulated by ear clipping, one wall
// (two triangles) per polygon edge. `wall_surfaces` holds one name for every
// wall or one per edge (edge i runs from polygon[i] to polygon[i + 1]).
TriangleMesh MakeExtrudedPolygon(const std::vector<Eigen::Vector2d>& polygon, double z0, double z1,
                                 const std::string& floor_surface,
                                 const std::string& ceiling_surface,
                                 const std::vector<std::string>& wall_surfaces, Facing facing);

// The mesh moved by a rigid motion: vertices mapped by world_T_mesh. A
// transform with a reflection (negative determinant) also re-winds every
// triangle, so normals keep pointing the same way relative to the geometry.
TriangleMesh Transform(const TriangleMesh& mesh, const Eigen::Isometry3d& world_T_mesh);

// The mesh scaled by s > 0 about the origin.
TriangleMesh Scale(const TriangleMesh& mesh, double s);

// Writes the mesh as Wavefront OBJ at `obj_path` (one `g`/`usemtl` group per
// surface, vertices in the shortest decimal form that reads back to the same
// double) and a material library beside it with the same stem and ".mtl".
// Each file is written atomically. Throws rassl::Error if it cannot write.
void WriteObj(const TriangleMesh& mesh, const std::filesystem::path& obj_path);

}  // namespace rassl::sim
