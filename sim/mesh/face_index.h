// Where a point of a planar face's plane lies on the face: in which of its
// triangles, and whether it is on the face's boundary, at an interior
// (concave, seen from the air) or an exterior (convex) edge. A uniform 2D grid
// per face replaces a scan of its triangles (method: sim/mesh/face_index.cpp).
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "sim/mesh/mesh.h"
#include "sim/mesh/planar_faces.h"

namespace rassl::sim {

struct FaceLocation {
  enum class Kind {
    kOutside,         // off the face, or within the edge band of an exterior edge or an open one
    kInside,          // on the face, farther than the edge band from its boundary
    kOnInteriorEdge,  // within the edge band of interior edges only (a room's inside corner)
  };
  Kind kind = Kind::kOutside;
  // A mesh triangle of the face at the point (kInside, kOnInteriorEdge): what
  // the point's material is read from. On a convex face of one surface, any
  // of its triangles for a point inside (all have the same surface).
  int triangle = -1;
  // The faces across the interior edges near the point, -1 for none (kOnInteriorEdge).
  std::array<int, 3> neighbour_faces = {-1, -1, -1};
};

class FaceIndex {
 public:
  // What Locate needs of one face: its triangles and boundary edges in the
  // face's own 2D frame, binned in a grid (built by BuildFaceIndices).
  struct Triangle2 {
    Eigen::Vector2d a, b, c;
    double inverse_area2 = 0.0;  // 1 / twice the signed area (counter-clockwise: > 0)
    // Per vertex, the barycentric coordinate above which the point is farther
    // than the edge band from the opposite edge (band * |edge| / twice the area).
    Eigen::Vector3d band_coordinate = Eigen::Vector3d::Zero();
    int mesh_triangle = -1;
  };
  struct Edge2 {
    Eigen::Vector2d a, b;
    int mesh_triangle = -1;   // the face's triangle that has this edge
    int neighbour_face = -1;  // the face across it, -1 if the edge is open
    bool interior = false;    // the neighbour rises on this face's air side (concave)
  };

  // Where p (a point on the face's plane, within rounding) lies on the face.
  FaceLocation Locate(const Eigen::Vector3d& p) const;

  // Whether p (on the face's plane, within rounding) is on the face, off it,
  // or within the edge band of its boundary, whatever the edge's kind: what a
  // segment crossing the plane at p meets (sim/acoustics/image_sources.cpp's exact
  // visibility, which leaves the band's points to Embree).
  enum class Contact { kOff, kOn, kNearBoundary };
  Contact ContactAt(const Eigen::Vector3d& p) const;

  int triangle_count() const { return static_cast<int>(triangles_.size()); }
  // Whether the face is one convex polygon of one surface, located by its
  // boundary lines where it is not near them (below).
  bool convex_of_one_surface() const { return !convex_boundary_.empty(); }

 private:
  friend std::vector<FaceIndex> BuildFaceIndices(const TriangleMesh&,
                                                 const std::vector<PlanarFace>&, double, double);
  // Defined here to be inlined: each query makes one of each.
  Eigen::Vector2d ToFace(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - origin_;
    return {d.dot(u_), d.dot(v_)};
  }
  // The cell holding q, -1 outside the grid (or NaN). Truncation is the floor
  // here, for the coordinates are not negative once the test has passed.
  int Cell(const Eigen::Vector2d& q) const {
    const double x = (q.x() - lo_.x()) * inverse_cell_.x();
    const double y = (q.y() - lo_.y()) * inverse_cell_.y();
    if (!(x >= 0.0 && y >= 0.0 && x < nx_ && y < ny_)) return -1;
    return static_cast<int>(y) * nx_ + static_cast<int>(x);
  }
  void Bin();

  // A face that is one convex polygon of one surface (a rectangular wall of
  // two triangles): its boundary lines, unit normals inward, inside where
  // normal.dot(q) >= offset. A point farther than the band inside all of
  // them is inside, one farther than the band outside one of them is off:
  // no grid, triangle or edge is looked at (the rest goes the general way).
  struct Line2 {
    Eigen::Vector2d normal;
    double offset = 0.0;
  };
  enum class Side { kInside, kOutside, kNear };
  Side ConvexSide(const Eigen::Vector2d& q) const;
  std::vector<Line2> convex_boundary_;  // empty: not such a face

  Eigen::Vector3d origin_;
  Eigen::Vector3d u_, v_;  // orthonormal, in the face's plane
  std::vector<Triangle2> triangles_;
  std::vector<Edge2> edges_;
  double edge_band_ = 0.0;
  double barycentric_tolerance_ = 0.0;
  // The grid: nx_ by ny_ cells from lo_, each 1 / inverse_cell_ in size (a
  // query multiplies: no division); per cell, the triangles and edges whose
  // boxes (grown by the edge band) meet it.
  Eigen::Vector2d lo_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d inverse_cell_ = Eigen::Vector2d::Ones();
  int nx_ = 1, ny_ = 1;
  std::vector<int> triangle_start_, triangle_items_;
  std::vector<int> edge_start_, edge_items_;
};

// One index per face. `edge_band` (m): a point this close to a face's
// boundary is on that boundary; `barycentric_tolerance`: the relative slack of
// the point-in-triangle test. The mesh must be oriented toward the air.
std::vector<FaceIndex> BuildFaceIndices(const TriangleMesh& mesh,
                                        const std::vector<PlanarFace>& faces, double edge_band,
                                        double barycentric_tolerance);

}  // namespace rassl::sim
