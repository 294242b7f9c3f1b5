// Room-mesh checks and repairs. Closedness is the edge-count test of a
// 2-manifold; orientation is made consistent by breadth-first propagation
// over shared edges and fixed per component by the sign of the enclosed
// volume (divergence theorem, sum of signed tetrahedra); point-in-air is
// the Jordan ray-parity test with Moller-Trumbore intersection (Moller and
// Trumbore 1997) in double, and the clearance uses the closest point on a
// triangle from Ericson, "Real-Time Collision Detection", 5.1.5.
#include "sim/mesh/mesh_checks.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <queue>
#include <sstream>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "core/check.h"
#include "core/error.h"

namespace rassl::sim {
namespace {

// An undirected edge between two welded vertex ids, as one key.
uint64_t EdgeKey(int a, int b) {
  const auto lo = static_cast<uint64_t>(std::min(a, b));
  const auto hi = static_cast<uint64_t>(std::max(a, b));
  return (hi << 32) | lo;
}

// The welded corners of triangle t.
std::array<int, 3> WeldedCorners(const TriangleMesh& mesh, const std::vector<int>& welded, int t) {
  const Eigen::Vector3i& tri = mesh.triangles[t];
  return {welded[tri[0]], welded[tri[1]], welded[tri[2]]};
}

// Every undirected edge and the triangles that use it, in triangle order.
std::unordered_map<uint64_t, std::vector<int>> EdgeTriangles(const TriangleMesh& mesh,
                                                             const std::vector<int>& welded) {
  std::unordered_map<uint64_t, std::vector<int>> edges;
  for (int t = 0; t < static_cast<int>(mesh.triangles.size()); ++t) {
    const std::array<int, 3> w = WeldedCorners(mesh, welded, t);
    for (int k = 0; k < 3; ++k) edges[EdgeKey(w[k], w[(k + 1) % 3])].push_back(t);
  }
  return edges;
}

// Whether triangle t walks the directed edge a -> b.
bool HasDirectedEdge(const std::array<int, 3>& w, int a, int b) {
  for (int k = 0; k < 3; ++k) {
    if (w[k] == a && w[(k + 1) % 3] == b) return true;
  }
  return false;
}

std::string FormatPoint(const Eigen::Vector3d& p) {
  std::ostringstream out;
  out.precision(17);
  out << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return out.str();
}

// Six times the signed volume enclosed by the triangles, about `origin`
// (positive when the normals point outward).
double SixSignedVolume(const TriangleMesh& mesh, const std::vector<int>& triangles,
                       const Eigen::Vector3d& origin) {
  double volume = 0.0;
  for (const int t : triangles) {
    const Eigen::Vector3i& tri = mesh.triangles[t];
    const Eigen::Vector3d a = mesh.vertices[tri[0]] - origin;
    const Eigen::Vector3d b = mesh.vertices[tri[1]] - origin;
    const Eigen::Vector3d c = mesh.vertices[tri[2]] - origin;
    volume += a.dot(b.cross(c));
  }
  return volume;
}

// The closest point to p on triangle abc (Ericson 5.1.5, by Voronoi regions).
Eigen::Vector3d ClosestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a;
  const Eigen::Vector3d ac = c - a;
  const Eigen::Vector3d ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + ab * (d1 / (d1 - d3));
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  }
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// How a ray meets one triangle: not at all, through its interior, or too
// close to an edge or to its plane for the parity to be trusted.
enum class Crossing { kMiss, kHit, kAmbiguous };

// Barycentric margin below which a hit counts as on an edge (dimensionless).
constexpr double kEdgeMargin = 1e-9;
// |sin| of the ray-plane angle below which a ray counts as parallel.
constexpr double kParallelSine = 1e-12;

Crossing RayCrossing(const Eigen::Vector3d& origin, const Eigen::Vector3d& d,
                     const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d e1 = b - a;
  const Eigen::Vector3d e2 = c - a;
  const Eigen::Vector3d pvec = d.cross(e2);
  const double det = e1.dot(pvec);
  const double scale = e1.cross(e2).norm();  // |det| = scale * |sin(angle)| for unit d
  if (scale == 0.0) return Crossing::kMiss;  // a degenerate triangle encloses nothing
  // A ray (nearly) parallel to the plane: ambiguous only if it runs in the plane.
  if (std::abs(det) <= kParallelSine * scale) {
    const double height = std::abs((origin - a).dot(e1.cross(e2))) / scale;
    return height <= kEdgeMargin * std::sqrt(scale) ? Crossing::kAmbiguous : Crossing::kMiss;
  }
  const double inv_det = 1.0 / det;
  const Eigen::Vector3d tvec = origin - a;
  const double u = tvec.dot(pvec) * inv_det;
  const Eigen::Vector3d qvec = tvec.cross(e1);
  const double v = d.dot(qvec) * inv_det;
  const double t = e2.dot(qvec) * inv_det;
  const double w = 1.0 - u - v;
  if (t <= 0.0) return Crossing::kMiss;
  // Outside by more than the margin: a miss; inside by more: a hit; else unsure.
  const double least = std::min({u, v, w});
  if (least < -kEdgeMargin) return Crossing::kMiss;
  if (least > kEdgeMargin) return Crossing::kHit;
  return Crossing::kAmbiguous;
}

// Fixed ray directions spread over the sphere (a golden-angle spiral), none
// along an axis, so axis-aligned rooms never see a ray along a wall.
std::vector<Eigen::Vector3d> ParityDirections() {
  constexpr int kCount = 16;
  constexpr double kGoldenAngle = 2.399963229728653;
  std::vector<Eigen::Vector3d> directions;
  for (int k = 0; k < kCount; ++k) {
    const double z = 1.0 - (2.0 * k + 1.0) / kCount;
    const double r = std::sqrt(1.0 - z * z);
    const double phi = kGoldenAngle * k + 0.3;
    directions.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
  }
  return directions;
}

}  // namespace

std::vector<int> WeldedVertexIds(const TriangleMesh& mesh) {
  std::map<std::array<double, 3>, int> first;
  std::vector<int> welded(mesh.vertices.size());
  for (int i = 0; i < static_cast<int>(mesh.vertices.size()); ++i) {
    const Eigen::Vector3d& v = mesh.vertices[i];
    welded[i] = first.emplace(std::array<double, 3>{v.x(), v.y(), v.z()}, i).first->second;
  }
  return welded;
}

void CheckClosed(const TriangleMesh& mesh, const std::string& name) {
  const std::vector<int> welded = WeldedVertexIds(mesh);
  const auto edges = EdgeTriangles(mesh, welded);
  if (mesh.triangles.empty()) throw Error(name, 0, "the mesh has no triangles, so no room");
  // Every edge, in triangle order, not shared by exactly two: the first in
  // full, then how many there are and where the next few run (open scans are
  // common; the list says where the holes are).
  constexpr int kListed = 8;
  std::string first, others;
  int bad = 0;
  std::unordered_set<uint64_t> seen;
  for (int t = 0; t < static_cast<int>(mesh.triangles.size()); ++t) {
    const std::array<int, 3> w = WeldedCorners(mesh, welded, t);
    for (int k = 0; k < 3; ++k) {
      const int a = w[k];
      const int b = w[(k + 1) % 3];
      const size_t count = edges.at(EdgeKey(a, b)).size();
      if (count == 2 || !seen.insert(EdgeKey(a, b)).second) continue;
      const std::string edge =
          FormatPoint(mesh.vertices[a]) + " - " + FormatPoint(mesh.vertices[b]);
      if (bad == 0) {
        first = "edge " + edge + " of triangle " + std::to_string(t) + " is shared by " +
                std::to_string(count) + " triangle(s), not exactly 2";
      } else if (bad <= kListed) {
        others += (bad == 1 ? "" : "; ") + edge + " (" + std::to_string(count) + ")";
      }
      ++bad;
    }
  }
  if (bad == 0) return;
  std::string message = "the room is not closed: " + first;
  if (bad > 1) {
    message += "; " + std::to_string(bad) + " such edges in all (" +
               (bad - 1 > kListed ? "the next " + std::to_string(kListed) : "the others") +
               ", with their triangle counts: " + others + ")";
  }
  throw Error(name, 0, message);
}

void OrientTowardAir(TriangleMesh& mesh) {
  const int num_triangles = static_cast<int>(mesh.triangles.size());
  if (num_triangles == 0) return;
  const std::vector<int> welded = WeldedVertexIds(mesh);
  const auto edges = EdgeTriangles(mesh, welded);

  // Components by breadth-first walks over manifold edges, each neighbour
  // re-wound to walk the shared edge opposite to the triangle it came from.
  std::vector<int> component(num_triangles, -1);
  std::vector<std::vector<int>> components;
  for (int seed = 0; seed < num_triangles; ++seed) {
    if (component[seed] >= 0) continue;
    const int id = static_cast<int>(components.size());
    components.emplace_back();
    std::queue<int> queue;
    component[seed] = id;
    queue.push(seed);
    while (!queue.empty()) {
      const int t = queue.front();
      queue.pop();
      components[id].push_back(t);
      const std::array<int, 3> w = WeldedCorners(mesh, welded, t);
      for (int k = 0; k < 3; ++k) {
        const int a = w[k];
        const int b = w[(k + 1) % 3];
        const std::vector<int>& users = edges.at(EdgeKey(a, b));
        if (users.size() != 2) continue;  // open or non-manifold: no orientation to pass on
        const int n = users[0] == t ? users[1] : users[0];
        if (n == t || component[n] >= 0) continue;
        if (HasDirectedEdge(WeldedCorners(mesh, welded, n), a, b)) {
          std::swap(mesh.triangles[n][1], mesh.triangles[n][2]);
        }
        component[n] = id;
        queue.push(n);
      }
    }
  }

  // The outer shell: the component with the largest bounding-box diagonal.
  std::vector<Eigen::AlignedBox3d> boxes(components.size());
  int shell = 0;
  for (int c = 0; c < static_cast<int>(components.size()); ++c) {
    for (const int t : components[c]) {
      for (int k = 0; k < 3; ++k) boxes[c].extend(mesh.vertices[mesh.triangles[t][k]]);
    }
    if (boxes[c].diagonal().norm() > boxes[shell].diagonal().norm()) shell = c;
  }

  // Flip whole components: the shell to enclose negative volume (normals
  // inward), every other one positive (normals outward, into the room).
  for (int c = 0; c < static_cast<int>(components.size()); ++c) {
    const double volume = SixSignedVolume(mesh, components[c], boxes[c].center());
    const bool flip = (c == shell) ? volume > 0.0 : volume < 0.0;
    if (!flip) continue;
    for (const int t : components[c]) std::swap(mesh.triangles[t][1], mesh.triangles[t][2]);
  }
}

bool IsInAir(const TriangleMesh& mesh, const Eigen::Vector3d& p, double clearance) {
  RASSL_CHECK_MSG(p.allFinite(), "point " << p.transpose());
  RASSL_CHECK_MSG(clearance >= 0.0, "clearance " << clearance);
  if (mesh.triangles.empty()) return false;

  // Clearance: strictly farther than `clearance` from every triangle.
  for (const Eigen::Vector3i& tri : mesh.triangles) {
    const Eigen::Vector3d q = ClosestPointOnTriangle(p, mesh.vertices[tri[0]],
                                                     mesh.vertices[tri[1]], mesh.vertices[tri[2]]);
    if ((q - p).norm() <= clearance) return false;
  }

  // Parity along the first direction with no ambiguous crossing; should all
  // be ambiguous (a point placed on purpose at many edges), a majority vote.
  int odd_votes = 0;
  int votes = 0;
  for (const Eigen::Vector3d& d : ParityDirections()) {
    int crossings = 0;
    bool ambiguous = false;
    for (const Eigen::Vector3i& tri : mesh.triangles) {
      const Crossing crossing =
          RayCrossing(p, d, mesh.vertices[tri[0]], mesh.vertices[tri[1]], mesh.vertices[tri[2]]);
      if (crossing == Crossing::kHit) ++crossings;
      if (crossing == Crossing::kAmbiguous) {
        ambiguous = true;
        ++crossings;  // counted for the vote only
      }
    }
    if (!ambiguous) return crossings % 2 == 1;
    odd_votes += crossings % 2;
    ++votes;
  }
  return 2 * odd_votes > votes;
}

}  // namespace rassl::sim
