// Checks and repairs that make a loaded mesh a room the simulator can use.
#pragma once

#include <string>

#include <Eigen/Core>

#include "sim/mesh.h"

namespace rassl::sim {

// Throws rassl::Error naming `name` and an offending edge (its two vertex
// positions) if an edge is not shared by exactly two triangles.
void CheckClosed(const TriangleMesh& mesh, const std::string& name);

// Re-winds triangles so every normal (right-hand rule) points into the air:
// into the room for the outer shell (the component with the largest bounding
// box), out of every other closed component (occluders inside the room).
void OrientTowardAir(TriangleMesh& mesh);

// Whether p lies in the air: strictly inside the shell, outside every
// occluder, and farther than `clearance` metres from every triangle.
bool IsInAir(const TriangleMesh& mesh, const Eigen::Vector3d& p, double clearance);

}  // namespace rassl::sim
