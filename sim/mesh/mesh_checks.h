// Checks and repairs that make a loaded mesh a room the simulator can use.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sim/mesh/mesh.h"

namespace rassl::sim {

// For every vertex, the lowest index of a vertex at exactly the same
// position, so meshes that repeat vertices per face still share edges.
std::vector<int> WeldedVertexIds(const TriangleMesh& mesh);

// Throws rassl::Error naming `name` if an edge is not shared by exactly two
// triangles: the first such edge (its two vertex positions), how many there
// are, and where the next few run.
void CheckClosed(const TriangleMesh& mesh, const std::string& name);

// Re-winds triangles so every normal (right-hand rule) points into the air:
// into the room for the outer shell (the component with the largest bounding
// box), out of every other closed component (occluders inside the room).
// Components are sets of triangles joined by edges that two triangles share
// (by vertex position); within each, windings are made consistent by a
// breadth-first walk from its lowest-numbered triangle, then the component is
// flipped as a whole if its signed volume has the wrong sign.
void OrientTowardAir(TriangleMesh& mesh);

// Whether p lies in the air: strictly inside the shell, outside every
// occluder, and farther than `clearance` metres from every triangle.
// Inside/outside is the parity of ray crossings with all triangles (so it
// needs no orientation, and assumes occluders do not overlap one another),
// along the first of several fixed directions whose ray passes no triangle
// edge or plane ambiguously; clearance >= 0.
bool IsInAir(const TriangleMesh& mesh, const Eigen::Vector3d& p, double clearance);

}  // namespace rassl::sim
