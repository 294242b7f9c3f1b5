// Planar faces: edge-adjacent coplanar triangles merged into one reflector,
// whatever their surfaces, so a wall made of two triangles (or of 972 tiles
// with their own materials) mirrors one image source.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "sim/mesh/mesh.h"

namespace rassl::sim {

struct PlanarFace {
  Eigen::Vector3d normal;      // unit, toward the air side
  double offset = 0.0;         // the plane: normal.dot(x) == offset
  int surface = 0;             // its first triangle's surface; others may differ
  std::vector<int> triangles;  // the mesh triangles that form the face
};

// Expects a mesh oriented by OrientTowardAir.
std::vector<PlanarFace> MergeCoplanarFaces(const TriangleMesh& mesh);

}  // namespace rassl::sim
