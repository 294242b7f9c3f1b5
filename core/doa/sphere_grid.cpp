// Geodesic icosphere (see core/doa/sphere_grid.h): the twelve vertices of the
// icosahedron, (0, +-1, +-phi) and its cyclic permutations, then `level`
// rounds of splitting every triangle into four at its edge midpoints, each
// midpoint normalised onto the sphere and shared by the two faces of its edge.
#include "core/doa/sphere_grid.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>

#include "core/check.h"

namespace rassl {
namespace {

using Face = std::array<int, 3>;

// The icosahedron, faces counter-clockwise seen from outside.
void Icosahedron(std::vector<Eigen::Vector3d>* points, std::vector<Face>* faces) {
  const double phi = 0.5 * (1.0 + std::sqrt(5.0));
  const double v[12][3] = {{-1, phi, 0}, {1, phi, 0}, {-1, -phi, 0}, {1, -phi, 0},
                           {0, -1, phi}, {0, 1, phi}, {0, -1, -phi}, {0, 1, -phi},
                           {phi, 0, -1}, {phi, 0, 1}, {-phi, 0, -1}, {-phi, 0, 1}};
  for (const auto& p : v) points->push_back(Eigen::Vector3d(p[0], p[1], p[2]).normalized());
  *faces = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
            {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
            {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
}

// One round of subdivision; midpoints are keyed by their edge's (low, high)
// vertex pair so that neighbouring faces share them.
std::vector<Face> Subdivide(const std::vector<Face>& faces, std::vector<Eigen::Vector3d>* points) {
  std::map<std::pair<int, int>, int> midpoints;
  auto midpoint = [&](int a, int b) {
    const std::pair<int, int> key(std::min(a, b), std::max(a, b));
    auto [it, inserted] = midpoints.try_emplace(key, static_cast<int>(points->size()));
    if (inserted) points->push_back(((*points)[a] + (*points)[b]).normalized());
    return it->second;
  };
  std::vector<Face> result;
  result.reserve(4 * faces.size());
  for (const Face& f : faces) {
    const int ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]), ca = midpoint(f[2], f[0]);
    result.push_back({f[0], ab, ca});
    result.push_back({f[1], bc, ab});
    result.push_back({f[2], ca, bc});
    result.push_back({ab, bc, ca});
  }
  return result;
}

}  // namespace

double SphereGrid::MaxNeighbourAngle() const {
  double angle = 0.0;
  for (int i = 0; i < size(); ++i) {
    for (int j : neighbours[i]) {
      const double c = std::clamp(points[i].dot(points[j]), -1.0, 1.0);
      angle = std::max(angle, std::acos(c));
    }
  }
  return angle;
}

SphereGrid Icosphere(int level) {
  RASSL_CHECK_MSG(level >= 0 && level <= 7, "icosphere level " << level);
  SphereGrid grid;
  std::vector<Face> faces;
  Icosahedron(&grid.points, &faces);
  for (int l = 0; l < level; ++l) faces = Subdivide(faces, &grid.points);

  // Neighbours: the other two vertices of every face a point belongs to.
  grid.neighbours.assign(grid.points.size(), {});
  for (const Face& f : faces) {
    for (int k = 0; k < 3; ++k) {
      grid.neighbours[f[k]].push_back(f[(k + 1) % 3]);
      grid.neighbours[f[k]].push_back(f[(k + 2) % 3]);
    }
  }
  for (auto& n : grid.neighbours) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  return grid;
}

}  // namespace rassl
