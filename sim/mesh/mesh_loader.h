// Reads a room mesh with assimp (the only file that includes assimp) and
// checks it as shared/spec/bad-input.md says.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

#include "sim/mesh/mesh.h"
#include "sim/mesh/mesh_frame.h"

namespace rassl::sim {

// Documented caps (shared/spec/bad-input.md "sizes"): a room model of more
// than 2^21 (2.1 million) triangles, or a file of more than 128 MiB, is
// refused before assimp builds it; the image-source search is out of reach
// far below that anyway (README, "Limits").
inline constexpr uint64_t kMaxMeshTriangles = uint64_t{1} << 21;
inline constexpr uintmax_t kMaxMeshFileBytes = uintmax_t{128} << 20;

// Loads any format assimp reads, in metres with no unit scaling or axis swap,
// identical vertices joined. Surfaces are named by material name, else by
// object (node) name. Degenerate triangles (relative to their own size) are
// dropped. Throws rassl::Error naming the file (and the element and value)
// if the file is missing, empty, larger than kMaxMeshFileBytes, not a mesh,
// has no triangles or more than kMaxMeshTriangles, a non-finite vertex, a
// face index out of range, or an absurd size.
//
// Details: node transforms are applied; identical positions are joined across
// meshes (so CheckClosed works on files that repeat vertices per face);
// polygons are triangulated; points and lines are ignored. A triangle is
// degenerate when |cross(b - a, c - a)| < 1e-10 * (longest edge)^2. The size
// is absurd when the bounding-box diagonal is outside [0.05, 1000] m. The
// surface name is the material name unless it is empty or assimp's
// "DefaultMaterial", else the node's name, else the mesh's, else the file's
// stem. assimp stores coordinates as float: expect ~1e-7 relative rounding.
// OBJ, OFF, PLY and ASCII STL text is checked by rassl before assimp reads it
// (assimp 5.2 hides bad values, hangs or reads out of bounds on some broken
// files); OFF, PLY and ASCII STL strictly, so an unusual but legal variant
// (say, an upper-case STL keyword) is refused rather than risked.
TriangleMesh LoadMesh(const std::filesystem::path& path);

// The same, brought into rassl's z-up metres by `frame` (the scenario's
// mesh_up and mesh_unit_scale): the size check applies after the scale.
TriangleMesh LoadMesh(const std::filesystem::path& path, const MeshFrame& frame);

// The files beside a mesh that its reader also reads, as inputs that an
// output may not replace: an OBJ's material libraries (its mtllib lines,
// each name and the whole rest of the line, as assimp may take it), those
// that exist; none for other formats. A `voxelize --out` naming the .mtl
// replaced it (found by a hostile sweep).
std::vector<std::filesystem::path> MeshCompanionFiles(const std::filesystem::path& path);

// The same from the bytes of a mesh file in memory (what the fuzzer drives:
// no temporary file per input); `name` is used in messages and its
// extension picks the format. An OBJ read this way finds no .mtl file, so
// its surfaces are named by object.
TriangleMesh ParseMesh(std::string_view bytes, const std::filesystem::path& name);

}  // namespace rassl::sim
