// Polygons in a plane: the convex hull, shared by the image-source solver's
// beams (a face's outline) and the face index (whether a face is one convex
// polygon, which it then locates points on by its boundary lines alone), and
// the signed area (also the mesh builders' orientation of a floor plan).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace rassl::sim {

// Indices into `points` of their convex hull, counter-clockwise, without
// collinear points (Andrew's monotone chain). Fewer than three for points
// that are all on one line.
std::vector<int> ConvexHull2(const std::vector<Eigen::Vector2d>& points);

// Twice the signed area of a polygon (counter-clockwise: > 0).
double TwiceSignedArea(const std::vector<Eigen::Vector2d>& polygon);

}  // namespace rassl::sim
