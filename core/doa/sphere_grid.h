// Direction grids on the unit sphere: the geodesic icosphere (an icosahedron
// whose faces are split into four, level times, with the new vertices pushed
// onto the sphere), with each point's neighbours along the mesh's edges. The
// points are almost uniform: level 3 has 642 points, neighbours at most 9.5
// degrees apart; each level halves the spacing (10 * 4^level + 2 points).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace rassl {

struct SphereGrid {
  std::vector<Eigen::Vector3d> points;       // unit vectors
  std::vector<std::vector<int>> neighbours;  // per point, the points sharing an edge, ascending

  int size() const { return static_cast<int>(points.size()); }
  // The largest angle between a point and one of its neighbours, rad: twice
  // it bounds the distance from any direction to its nearest grid point.
  double MaxNeighbourAngle() const;
};

// The icosphere of the given level (0 .. 7); the same level gives the same
// points in the same order.
SphereGrid Icosphere(int level);

}  // namespace rassl
