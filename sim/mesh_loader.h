// Reads a room mesh with assimp (the only file that includes assimp) and
// checks it as shared/spec/bad-input.md says.
#pragma once

#include <filesystem>

#include "sim/mesh.h"

namespace rassl::sim {

// Loads any format assimp reads, in metres with no unit scaling or axis swap,
// identical vertices joined. Surfaces are named by material name, else by
// object (node) name. Degenerate triangles (relative to their own size) are
// dropped. Throws rassl::Error naming the file (and the element and value)
// if the file is missing, empty, not a mesh, has no triangles, a non-finite
// vertex, a face index out of range, or an absurd size.
TriangleMesh LoadMesh(const std::filesystem::path& path);

}  // namespace rassl::sim
