// Planar faces by region growing: from the lowest-numbered unassigned
// triangle, a breadth-first walk over shared edges (by vertex position)
// collects neighbours that lie in the seed triangle's plane, whatever their
// surface: a wall of tiles with their own materials is one reflector (one
// image source), and a reflection takes the material of the triangle it hits
// (sim/acoustics/image_sources.cpp). Comparing against the seed, not the last triangle reached,
// keeps a gently curved surface from being merged by drift along a chain.
//
// Coplanarity tolerance, relative to the mesh size D (its bounding-box
// diagonal): every vertex of a joining triangle lies within 1e-6 D of the
// seed plane (about 9 um in a 7 x 7 x 3 m room: far above the rounding of
// float or 6-digit files, far below any real step in a wall), and its normal
// is within 1e-3 rad of the seed's (the distance test alone would let a tiny
// triangle tilt by a large angle).
#include "sim/mesh/planar_faces.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <queue>
#include <unordered_map>

#include "core/check.h"
#include "sim/mesh/mesh_checks.h"

namespace rassl::sim {
namespace {

constexpr double kRelativePlaneDistance = 1e-6;
constexpr double kMaxNormalAngle = 1e-3;  // rad

uint64_t EdgeKey(int a, int b) {
  const auto lo = static_cast<uint64_t>(std::min(a, b));
  const auto hi = static_cast<uint64_t>(std::max(a, b));
  return (hi << 32) | lo;
}

// The area-weighted normal of triangle t: its right-hand-rule cross product.
Eigen::Vector3d AreaNormal(const TriangleMesh& mesh, int t) {
  const Eigen::Vector3i& tri = mesh.triangles[t];
  const Eigen::Vector3d& a = mesh.vertices[tri[0]];
  return (mesh.vertices[tri[1]] - a).cross(mesh.vertices[tri[2]] - a);
}

}  // namespace

std::vector<PlanarFace> MergeCoplanarFaces(const TriangleMesh& mesh) {
  const int num_triangles = static_cast<int>(mesh.triangles.size());
  RASSL_CHECK_EQ(mesh.triangle_surfaces.size(), mesh.triangles.size());
  const double tolerance = kRelativePlaneDistance * mesh.Bounds().diagonal().norm();
  const double min_cos = std::cos(kMaxNormalAngle);

  // Unit normals, and the triangles around every edge.
  const std::vector<int> welded = WeldedVertexIds(mesh);
  std::vector<Eigen::Vector3d> normals(num_triangles);
  std::unordered_map<uint64_t, std::vector<int>> edges;
  for (int t = 0; t < num_triangles; ++t) {
    const Eigen::Vector3d n = AreaNormal(mesh, t);
    RASSL_CHECK_MSG(n.norm() > 0.0, "triangle " << t << " is degenerate");
    normals[t] = n.normalized();
    const Eigen::Vector3i& tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k)
      edges[EdgeKey(welded[tri[k]], welded[tri[(k + 1) % 3]])].push_back(t);
  }

  std::vector<bool> assigned(num_triangles, false);
  std::vector<PlanarFace> faces;
  for (int seed = 0; seed < num_triangles; ++seed) {
    if (assigned[seed]) continue;
    const Eigen::Vector3d& seed_normal = normals[seed];
    const double seed_offset = seed_normal.dot(mesh.vertices[mesh.triangles[seed][0]]);
    const int surface = mesh.triangle_surfaces[seed];

    // Whether triangle n may join the seed's face.
    const auto joins = [&](int n) {
      if (assigned[n]) return false;
      if (normals[n].dot(seed_normal) < min_cos) return false;
      for (int k = 0; k < 3; ++k) {
        const double height = seed_normal.dot(mesh.vertices[mesh.triangles[n][k]]) - seed_offset;
        if (std::abs(height) > tolerance) return false;
      }
      return true;
    };

    // Grow the face over shared edges.
    PlanarFace face;
    face.surface = surface;
    std::queue<int> queue;
    assigned[seed] = true;
    queue.push(seed);
    while (!queue.empty()) {
      const int t = queue.front();
      queue.pop();
      face.triangles.push_back(t);
      const Eigen::Vector3i& tri = mesh.triangles[t];
      for (int k = 0; k < 3; ++k) {
        for (const int n : edges.at(EdgeKey(welded[tri[k]], welded[tri[(k + 1) % 3]]))) {
          if (!joins(n)) continue;
          assigned[n] = true;
          queue.push(n);
        }
      }
    }
    std::sort(face.triangles.begin(), face.triangles.end());

    // The face's plane: area-weighted normal, area-weighted height of the centroids.
    Eigen::Vector3d area_normal = Eigen::Vector3d::Zero();
    for (const int t : face.triangles) area_normal += AreaNormal(mesh, t);
    face.normal = area_normal.normalized();
    double weighted_offset = 0.0;
    double total_area = 0.0;
    for (const int t : face.triangles) {
      const Eigen::Vector3i& tri = mesh.triangles[t];
      const Eigen::Vector3d centroid =
          (mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3.0;
      const double area = AreaNormal(mesh, t).norm();
      weighted_offset += area * face.normal.dot(centroid);
      total_area += area;
    }
    face.offset = weighted_offset / total_area;
    faces.push_back(std::move(face));
  }
  return faces;
}

}  // namespace rassl::sim
