// Point location on a planar face by a uniform grid in the face's 2D frame
// (the bucket grid of computational geometry, e.g. Akman, Franklin et al.,
// "Geometric computing and uniform grid technique", 1989): each triangle and
// each boundary edge is binned into the cells its bounding box, grown by the
// edge band, meets; a query tests only its cell's items. With about one
// triangle per cell this is O(1) per query for a wall of 10k triangles, where
// a scan was O(triangles).
//
// Boundary edges and their kind. An edge of a face's triangle that no other
// triangle of the face shares is on the face's boundary. Across it lies a
// triangle of another face; the edge is interior (a concave, inside corner:
// the room's floor meeting a wall) if that triangle rises on this face's air
// side, exterior (convex: the top edge of a box) otherwise. A specular path
// may meet an interior edge (the limit of paths reflecting on both faces); one
// meeting an exterior edge is diffraction, not a specular path.
#include "sim/mesh/face_index.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "core/check.h"
#include "sim/mesh/convex_hull.h"
#include "sim/mesh/mesh_checks.h"

namespace rassl::sim {
namespace {

// A face whose triangles' areas add up to its hull's within this share is one
// convex polygon (a concave face, an L-shaped floor, falls short by its notch).
constexpr double kConvexAreaTolerance = 1e-9;

double Cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Distance from q to the segment [a, b].
double SegmentDistance(const Eigen::Vector2d& q, const Eigen::Vector2d& a,
                       const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double length2 = ab.squaredNorm();
  const double t = length2 > 0.0 ? std::clamp((q - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (q - (a + t * ab)).norm();
}

// q's barycentric coordinates in t (opposite a, b, c). Inline: Locate's
// inner loop, a few times per reflection point.
inline Eigen::Vector3d Barycentric(const FaceIndex::Triangle2& t, const Eigen::Vector2d& q) {
  const double l0 = Cross2(t.b - q, t.c - q) * t.inverse_area2;
  const double l1 = Cross2(t.c - q, t.a - q) * t.inverse_area2;
  return {l0, l1, 1.0 - l0 - l1};
}

uint64_t EdgeKey(int a, int b) {
  const auto lo = static_cast<uint64_t>(std::min(a, b));
  const auto hi = static_cast<uint64_t>(std::max(a, b));
  return (hi << 32) | lo;
}

// Items binned by box into a grid, as compressed rows (start per cell).
// Cells are found as FaceIndex::Cell finds them, by the inverse cell size.
template <typename BoxOf>
void BinItems(int count, const BoxOf& box_of, const Eigen::Vector2d& lo,
              const Eigen::Vector2d& inverse_cell, int nx, int ny, std::vector<int>& start,
              std::vector<int>& items) {
  const auto cell_range = [&](double x0, double x1, double origin, double inverse, int n) {
    const int i0 = std::clamp(static_cast<int>(std::floor((x0 - origin) * inverse)), 0, n - 1);
    const int i1 = std::clamp(static_cast<int>(std::floor((x1 - origin) * inverse)), 0, n - 1);
    return std::pair<int, int>(i0, i1);
  };
  std::vector<int> counts(static_cast<size_t>(nx) * ny + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      start.assign(counts.size(), 0);
      for (size_t c = 1; c < counts.size(); ++c) start[c] = start[c - 1] + counts[c - 1];
      items.assign(static_cast<size_t>(start.back()), -1);
      std::fill(counts.begin(), counts.end(), 0);
    }
    for (int i = 0; i < count; ++i) {
      const Eigen::AlignedBox2d b = box_of(i);
      const auto [x0, x1] = cell_range(b.min().x(), b.max().x(), lo.x(), inverse_cell.x(), nx);
      const auto [y0, y1] = cell_range(b.min().y(), b.max().y(), lo.y(), inverse_cell.y(), ny);
      for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) {
          const int c = y * nx + x;
          if (pass == 1) items[static_cast<size_t>(start[c] + counts[c])] = i;
          ++counts[c];
        }
      }
    }
  }
}

}  // namespace

void FaceIndex::Bin() {
  // The grid covers every triangle grown by the band, about one triangle per cell.
  Eigen::AlignedBox2d bounds;
  for (const Triangle2& t : triangles_) {
    bounds.extend(t.a);
    bounds.extend(t.b);
    bounds.extend(t.c);
  }
  const Eigen::Vector2d grow = Eigen::Vector2d::Constant(2.0 * edge_band_);
  lo_ = bounds.min() - grow;
  const Eigen::Vector2d size = bounds.max() + grow - lo_;
  const double n = static_cast<double>(triangles_.size());
  const double aspect = size.x() / size.y();
  nx_ = std::clamp(static_cast<int>(std::lround(std::sqrt(n * aspect))), 1, 512);
  ny_ = std::clamp(static_cast<int>(std::lround(std::sqrt(n / aspect))), 1, 512);
  inverse_cell_ = Eigen::Vector2d(nx_ / size.x(), ny_ / size.y());

  // Triangles and edges into the cells their grown boxes meet.
  const double band = edge_band_;
  BinItems(
      static_cast<int>(triangles_.size()),
      [&](int i) {
        Eigen::AlignedBox2d b;
        b.extend(triangles_[i].a);
        b.extend(triangles_[i].b);
        b.extend(triangles_[i].c);
        return Eigen::AlignedBox2d(b.min().array() - band, b.max().array() + band);
      },
      lo_, inverse_cell_, nx_, ny_, triangle_start_, triangle_items_);
  BinItems(
      static_cast<int>(edges_.size()),
      [&](int i) {
        Eigen::AlignedBox2d b;
        b.extend(edges_[i].a);
        b.extend(edges_[i].b);
        return Eigen::AlignedBox2d(b.min().array() - band, b.max().array() + band);
      },
      lo_, inverse_cell_, nx_, ny_, edge_start_, edge_items_);
}

FaceIndex::Side FaceIndex::ConvexSide(const Eigen::Vector2d& q) const {
  // NaN compares false both ways: kNear, for the general way to refuse.
  bool inside = true;
  for (const Line2& line : convex_boundary_) {
    const double d = line.normal.dot(q) - line.offset;
    if (d < -edge_band_) return Side::kOutside;
    if (!(d > edge_band_)) inside = false;
  }
  return inside ? Side::kInside : Side::kNear;
}

FaceLocation FaceIndex::Locate(const Eigen::Vector3d& p) const {
  FaceLocation location;
  const Eigen::Vector2d q = ToFace(p);
  if (!convex_boundary_.empty()) {
    switch (ConvexSide(q)) {
      case Side::kInside:
        location.kind = FaceLocation::Kind::kInside;
        location.triangle = triangles_.front().mesh_triangle;  // all of one surface
        return location;
      case Side::kOutside:
        return location;
      case Side::kNear:
        break;
    }
  }
  const int cell = Cell(q);
  if (cell < 0) return location;

  // The triangle holding q (barycentric, with relative slack).
  const double slack = barycentric_tolerance_;
  for (int k = triangle_start_[cell]; k < triangle_start_[cell + 1]; ++k) {
    const Triangle2& t = triangles_[triangle_items_[k]];
    const Eigen::Vector3d l = Barycentric(t, q);
    if (l.minCoeff() >= -slack) {
      location.triangle = t.mesh_triangle;
      // Farther than the band from the triangle's edges: no boundary is near.
      if ((l.array() > t.band_coordinate.array()).all()) {
        location.kind = FaceLocation::Kind::kInside;
        return location;
      }
      break;
    }
  }

  // The boundary edges within the band: any exterior one puts q off the face.
  int near = 0;
  int nearest_triangle = -1;
  double nearest = edge_band_;
  for (int k = edge_start_[cell]; k < edge_start_[cell + 1]; ++k) {
    const Edge2& e = edges_[edge_items_[k]];
    const double distance = SegmentDistance(q, e.a, e.b);
    if (distance > edge_band_) continue;
    if (!e.interior) return FaceLocation{};
    if (distance <= nearest) {
      nearest = distance;
      nearest_triangle = e.mesh_triangle;
    }
    const auto end = location.neighbour_faces.begin() + near;
    if (near < 3 && std::find(location.neighbour_faces.begin(), end, e.neighbour_face) == end) {
      location.neighbour_faces[near++] = e.neighbour_face;
    }
  }
  if (near == 0) {
    location.kind =
        location.triangle >= 0 ? FaceLocation::Kind::kInside : FaceLocation::Kind::kOutside;
    return location;
  }
  location.kind = FaceLocation::Kind::kOnInteriorEdge;
  if (location.triangle < 0) location.triangle = nearest_triangle;
  return location;
}

FaceIndex::Contact FaceIndex::ContactAt(const Eigen::Vector3d& p) const {
  // The grid covers every triangle grown by twice the band: outside it, off.
  const Eigen::Vector2d q = ToFace(p);
  if (!convex_boundary_.empty()) {
    switch (ConvexSide(q)) {
      case Side::kInside:
        return Contact::kOn;
      case Side::kOutside:
        return Contact::kOff;
      case Side::kNear:
        break;
    }
  }
  const int cell = Cell(q);
  if (cell < 0) return Contact::kOff;
  for (int k = edge_start_[cell]; k < edge_start_[cell + 1]; ++k) {
    const Edge2& e = edges_[edge_items_[k]];
    if (SegmentDistance(q, e.a, e.b) <= edge_band_) return Contact::kNearBoundary;
  }
  const double slack = barycentric_tolerance_;
  for (int k = triangle_start_[cell]; k < triangle_start_[cell + 1]; ++k) {
    if (Barycentric(triangles_[triangle_items_[k]], q).minCoeff() >= -slack) return Contact::kOn;
  }
  return Contact::kOff;
}

std::vector<FaceIndex> BuildFaceIndices(const TriangleMesh& mesh,
                                        const std::vector<PlanarFace>& faces, double edge_band,
                                        double barycentric_tolerance) {
  RASSL_CHECK_MSG(std::isfinite(edge_band) && edge_band > 0.0, "edge band " << edge_band);
  const int num_triangles = static_cast<int>(mesh.triangles.size());

  // Which face each triangle is in, and the triangles around each welded edge.
  std::vector<int> triangle_face(num_triangles, -1);
  for (size_t f = 0; f < faces.size(); ++f) {
    for (int t : faces[f].triangles) triangle_face[t] = static_cast<int>(f);
  }
  const std::vector<int> welded = WeldedVertexIds(mesh);
  std::unordered_map<uint64_t, std::vector<int>> edge_triangles;
  for (int t = 0; t < num_triangles; ++t) {
    const Eigen::Vector3i& tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      edge_triangles[EdgeKey(welded[tri[k]], welded[tri[(k + 1) % 3]])].push_back(t);
    }
  }

  std::vector<FaceIndex> indices(faces.size());
  for (size_t f = 0; f < faces.size(); ++f) {
    const PlanarFace& face = faces[f];
    FaceIndex& index = indices[f];
    index.edge_band_ = edge_band;
    index.barycentric_tolerance_ = barycentric_tolerance;

    // The face's frame: u along its first triangle's first edge, v = n x u.
    const Eigen::Vector3i& first = mesh.triangles[face.triangles.at(0)];
    index.origin_ = mesh.vertices[first[0]];
    const Eigen::Vector3d e = mesh.vertices[first[1]] - index.origin_;
    index.u_ = (e - e.dot(face.normal) * face.normal).normalized();
    index.v_ = face.normal.cross(index.u_);

    for (int t : face.triangles) {
      // The triangle in 2D, counter-clockwise about the face's normal.
      const Eigen::Vector3i& tri = mesh.triangles[t];
      FaceIndex::Triangle2 t2;
      t2.a = index.ToFace(mesh.vertices[tri[0]]);
      t2.b = index.ToFace(mesh.vertices[tri[1]]);
      t2.c = index.ToFace(mesh.vertices[tri[2]]);
      double area2 = Cross2(t2.b - t2.a, t2.c - t2.a);
      if (area2 < 0.0) {
        std::swap(t2.b, t2.c);
        area2 = -area2;
      }
      RASSL_CHECK_MSG(area2 > 0.0, "triangle " << t << " of face " << f << " has no area");
      t2.inverse_area2 = 1.0 / area2;
      t2.band_coordinate =
          Eigen::Vector3d((t2.c - t2.b).norm(), (t2.a - t2.c).norm(), (t2.b - t2.a).norm()) *
          (edge_band / area2);
      t2.mesh_triangle = t;
      index.triangles_.push_back(t2);

      // Its edges that no other triangle of the face shares, with their kind.
      for (int k = 0; k < 3; ++k) {
        const int a = welded[tri[k]], b = welded[tri[(k + 1) % 3]];
        const std::vector<int>& around = edge_triangles.at(EdgeKey(a, b));
        const bool shared_in_face = std::any_of(around.begin(), around.end(), [&](int n) {
          return n != t && triangle_face[n] == static_cast<int>(f);
        });
        if (shared_in_face) continue;
        FaceIndex::Edge2 edge;
        edge.a = index.ToFace(mesh.vertices[tri[k]]);
        edge.b = index.ToFace(mesh.vertices[tri[(k + 1) % 3]]);
        edge.mesh_triangle = t;
        for (int n : around) {
          if (n == t) continue;
          // The neighbour's vertex off the edge: above this face's plane is concave.
          const Eigen::Vector3i& other = mesh.triangles[n];
          double height = 0.0;
          for (int j = 0; j < 3; ++j) {
            const int w = welded[other[j]];
            if (w == a || w == b) continue;
            height = face.normal.dot(mesh.vertices[other[j]]) - face.offset;
          }
          edge.neighbour_face = triangle_face[n];
          edge.interior = height > -edge_band;
          break;
        }
        index.edges_.push_back(edge);
      }
    }
    index.Bin();

    // One convex polygon of one surface: its triangles fill their hull.
    std::vector<Eigen::Vector2d> corners;
    double triangles_area2 = 0.0;
    bool one_surface = true;
    for (const FaceIndex::Triangle2& t : index.triangles_) {
      corners.insert(corners.end(), {t.a, t.b, t.c});
      triangles_area2 += 1.0 / t.inverse_area2;
      one_surface = one_surface && mesh.triangle_surfaces[t.mesh_triangle] ==
                                       mesh.triangle_surfaces[index.triangles_[0].mesh_triangle];
    }
    std::vector<Eigen::Vector2d> hull;
    for (int i : ConvexHull2(corners)) hull.push_back(corners[i]);
    const double hull_area2 = hull.size() >= 3 ? TwiceSignedArea(hull) : 0.0;
    if (one_surface && hull_area2 > 0.0 &&
        std::abs(triangles_area2 - hull_area2) <= kConvexAreaTolerance * hull_area2) {
      for (size_t i = 0; i < hull.size(); ++i) {
        const Eigen::Vector2d edge = hull[(i + 1) % hull.size()] - hull[i];
        const Eigen::Vector2d inward = Eigen::Vector2d(-edge.y(), edge.x()).normalized();
        index.convex_boundary_.push_back({inward, inward.dot(hull[i])});
      }
    }
  }
  return indices;
}

}  // namespace rassl::sim
