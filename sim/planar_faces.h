// Planar faces: edge-adjacent coplanar triangles with the same surface merged
// into one reflector, so a wall made of two triangles mirrors one image source.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "sim/mesh.h"

namespace rassl::sim {

struct PlanarFace {
  Eigen::Vector3d normal;      // unit, toward the air side
  double offset = 0.0;         // the plane: normal.dot(x) == offset
  int surface = 0;             // index into TriangleMesh::surface_names
  std::vector<int> triangles;  // the mesh triangles that form the face
};

// Expects a mesh oriented by OrientTowardAir.
std::vector<PlanarFace> MergeCoplanarFaces(const TriangleMesh& mesh);

}  // namespace rassl::sim
