// Meshes as users have them: many assets are y-up (glTF's convention, the
// Cornell box, most scans) and many scans are in millimetres or centimetres,
// while rassl's world is z-up metres. A MeshFrame says how to bring a mesh
// there; MeshFrameHint says when a mesh looks as if it needs one.
#pragma once

#include <optional>
#include <string>

#include "sim/mesh/mesh.h"

namespace rassl::sim {

struct MeshFrame {
  char up = 'z';            // the mesh's up axis: 'x', 'y' or 'z'
  double unit_scale = 1.0;  // metres per mesh unit (0.001 for millimetres)

  bool IsValid() const;
};

// The mesh in rassl's world: rotated so its up axis becomes +z (a proper
// rotation: y-up maps (x, y, z) to (x, -z, y), x-up to (y, z, x)), then scaled.
TriangleMesh ToWorldFrame(const TriangleMesh& mesh, const MeshFrame& frame);

// A suggestion when the mesh (in rassl's frame) looks lying on its side (its
// z extent the largest and over twice its smallest) or 1000x or 100x too big
// (a bounding-box diagonal over 2 km or 200 m), naming the scenario keys
// mesh_up and mesh_unit_scale; nullopt when it looks like a room in metres.
std::optional<std::string> MeshFrameHint(const TriangleMesh& mesh);

}  // namespace rassl::sim
