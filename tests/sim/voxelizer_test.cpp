// Tests of the voxelizer: no gaps (every surface point lies in an occupied
// voxel), no excess (every occupied voxel touches the surface), the exact
// overlap test against an independent polygon-clipping oracle, and refusal
// of bad resolutions.
#include "sim/models/voxelizer.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "core/error.h"
#include "sim/mesh/mesh_builders.h"

namespace rassl::sim {
namespace {

// A closed axis-aligned box of 12 triangles.
void AddBox(TriangleMesh& mesh, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  AppendMesh(mesh, MakeBox(lo, hi, "wall", Facing::kOutward));
}

void AddTriangle(TriangleMesh& mesh, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                 const Eigen::Vector3d& c) {
  const int base = static_cast<int>(mesh.vertices.size());
  mesh.vertices.insert(mesh.vertices.end(), {a, b, c});
  mesh.triangles.emplace_back(base, base + 1, base + 2);
  mesh.triangle_surfaces.push_back(0);
  if (mesh.surface_names.empty()) mesh.surface_names.push_back("wall");
}

Eigen::Matrix3d RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  return Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng))
      .normalized()
      .toRotationMatrix();
}

// The test meshes: the classroom box, a rotated box, a tilted plane, a thin
// sliver and a random triangle soup.
std::vector<std::pair<std::string, TriangleMesh>> TestMeshes(std::mt19937_64& rng) {
  std::vector<std::pair<std::string, TriangleMesh>> meshes;
  TriangleMesh room;
  AddBox(room, {0, 0, 0}, {7, 7, 3});
  meshes.emplace_back("classroom box", room);

  TriangleMesh rotated;
  AddBox(rotated, {-1.3, -0.7, -0.4}, {1.1, 0.9, 0.6});
  const Eigen::Matrix3d r = RandomRotation(rng);
  for (Eigen::Vector3d& v : rotated.vertices) v = r * v + Eigen::Vector3d(2.0, -1.0, 0.5);
  meshes.emplace_back("rotated box", rotated);

  TriangleMesh plane;
  const Eigen::Matrix3d tilt = RandomRotation(rng);
  const Eigen::Vector3d corners[4] = {{-2, -1.5, 0}, {2, -1.5, 0}, {2, 1.5, 0}, {-2, 1.5, 0}};
  Eigen::Vector3d p[4];
  for (int i = 0; i < 4; ++i) p[i] = tilt * corners[i] + Eigen::Vector3d(0.3, 0.2, 0.1);
  AddTriangle(plane, p[0], p[1], p[2]);
  AddTriangle(plane, p[0], p[2], p[3]);
  meshes.emplace_back("tilted plane", plane);

  // A sliver 3 m long and 3 mm wide, tilted: thinner than any voxel.
  TriangleMesh sliver;
  const Eigen::Matrix3d s = RandomRotation(rng);
  AddTriangle(sliver, s * Eigen::Vector3d(0, 0, 0), s * Eigen::Vector3d(3, 0.003, 0),
              s * Eigen::Vector3d(3, -0.003, 0.001));
  meshes.emplace_back("thin sliver", sliver);

  // A needle 1.7 m long and 1e-8 m wide along a body diagonal: its normal
  // is too small for the column walk, so it visits its whole bounding box.
  TriangleMesh needle;
  AddTriangle(needle, {0.01, 0.02, 0.03}, {1.0, 1.01, 0.99}, {1.0 + 1e-8, 1.01, 0.99});
  meshes.emplace_back("needle", needle);

  TriangleMesh soup;
  std::uniform_real_distribution<double> coordinate(-1.5, 1.5);
  for (int i = 0; i < 12; ++i) {
    const Eigen::Vector3d a(coordinate(rng), coordinate(rng), coordinate(rng));
    const Eigen::Vector3d b(coordinate(rng), coordinate(rng), coordinate(rng));
    const Eigen::Vector3d c(coordinate(rng), coordinate(rng), coordinate(rng));
    AddTriangle(soup, a, b, c);
  }
  meshes.emplace_back("triangle soup", soup);
  return meshes;
}

// The closest point of triangle (a, b, c) to p (Ericson, Real-Time Collision
// Detection, 5.1.5), written independently of the voxelizer.
Eigen::Vector3d ClosestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

double DistanceToMesh(const Eigen::Vector3d& p, const TriangleMesh& mesh) {
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d q =
        ClosestPointOnTriangle(p, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]);
    best = std::min(best, (p - q).norm());
  }
  return best;
}

TEST(Voxelizer, EverySampledSurfacePointLiesInAnOccupiedVoxel) {
  constexpr int kSamplesPerTriangle = 400;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const auto& [name, mesh] : TestMeshes(rng)) {
    for (double resolution : {0.03, 0.05, 0.1, 0.2, 0.5}) {
      const VoxelMap map = Voxelize(mesh, resolution);
      int missing = 0;
      for (const Eigen::Vector3i& t : mesh.triangles) {
        const Eigen::Vector3d a = mesh.vertices[t[0]], b = mesh.vertices[t[1]],
                              c = mesh.vertices[t[2]];
        // Random barycentric points, and the corners and edge midpoints.
        std::vector<Eigen::Vector3d> points = {a, b, c, (a + b) / 2, (b + c) / 2, (c + a) / 2};
        for (int i = 0; i < kSamplesPerTriangle; ++i) {
          double u = unit(rng), v = unit(rng);
          if (u + v > 1.0) std::tie(u, v) = std::make_pair(1.0 - u, 1.0 - v);
          points.push_back(a + u * (b - a) + v * (c - a));
        }
        for (const Eigen::Vector3d& p : points) {
          if (!map.ContainsPoint(p)) {
            if (++missing <= 3) {
              ADD_FAILURE() << name << " at " << resolution << " m: point " << p.transpose()
                            << " is in no occupied voxel";
            }
          }
        }
      }
      EXPECT_EQ(missing, 0) << name << " at " << resolution << " m";
    }
  }
}

TEST(Voxelizer, NoOccupiedVoxelFartherThanHalfADiagonalFromTheSurface) {
  // A voxel overlapping the surface has its centre within half a diagonal
  // of it; candidate boxes are padded by 1e-6 of the resolution, so the
  // bound carries that much slack.
  constexpr double kSlack = 1e-5;
  std::mt19937_64 rng(2);
  for (const auto& [name, mesh] : TestMeshes(rng)) {
    for (double resolution : {0.03, 0.05, 0.1, 0.2, 0.5}) {
      if (name == "classroom box" && resolution < 0.1) continue;  // brute force is slow there
      const VoxelMap map = Voxelize(mesh, resolution);
      ASSERT_FALSE(map.empty()) << name;
      const double bound = (0.5 * std::sqrt(3.0) + kSlack) * resolution;
      int far = 0;
      for (const VoxelKey& key : map.occupied()) {
        const double d = DistanceToMesh(map.CenterOf(key), mesh);
        if (d > bound && ++far <= 3) {
          ADD_FAILURE() << name << " at " << resolution << " m: voxel (" << key.x << ", " << key.y
                        << ", " << key.z << ") is " << d << " m from the surface";
        }
      }
      EXPECT_EQ(far, 0) << name << " at " << resolution << " m";
    }
  }
}

TEST(Voxelizer, PlaneInsideOneVoxelLayerCoversExactlyItsCells) {
  // A square [0.01, 0.99]^2 at z = 0.3 with 0.125 m voxels (exact in
  // binary) covers cells 0..7 in x and y of layer 2: exactly 64 voxels.
  TriangleMesh mesh;
  AddTriangle(mesh, {0.01, 0.01, 0.3}, {0.99, 0.01, 0.3}, {0.99, 0.99, 0.3});
  AddTriangle(mesh, {0.01, 0.01, 0.3}, {0.99, 0.99, 0.3}, {0.01, 0.99, 0.3});
  const VoxelMap map = Voxelize(mesh, 0.125);
  EXPECT_EQ(map.size(), 64u);
  for (const VoxelKey& key : map.occupied()) {
    EXPECT_EQ(key.z, 2);
    EXPECT_TRUE(key.x >= 0 && key.x <= 7 && key.y >= 0 && key.y <= 7) << key.x << " " << key.y;
  }
}

TEST(Voxelizer, WallOnAVoxelBoundaryIsOneVoxelThick) {
  // The floor z = 0 lies on the boundary between layers -1 and 0; its
  // points' keys are floor(0 / res) = 0, so only layer 0 is occupied.
  TriangleMesh room;
  AddBox(room, {0, 0, 0}, {7, 7, 3});
  for (double resolution : {0.05, 0.1, 0.25}) {
    const VoxelMap map = Voxelize(room, resolution);
    int min_z = std::numeric_limits<int>::max();
    for (const VoxelKey& key : map.occupied()) min_z = std::min(min_z, key.z);
    EXPECT_EQ(min_z, 0) << resolution;
  }
}

// Clips a convex polygon to the half-space n . p <= d (Sutherland-Hodgman).
std::vector<Eigen::Vector3d> Clip(const std::vector<Eigen::Vector3d>& polygon,
                                  const Eigen::Vector3d& n, double d) {
  std::vector<Eigen::Vector3d> out;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector3d& p = polygon[i];
    const Eigen::Vector3d& q = polygon[(i + 1) % polygon.size()];
    const double sp = n.dot(p) - d, sq = n.dot(q) - d;
    if (sp <= 0) out.push_back(p);
    if ((sp < 0 && sq > 0) || (sp > 0 && sq < 0)) out.push_back(p + sp / (sp - sq) * (q - p));
  }
  return out;
}

TEST(TriangleOverlapsBox, AgreesWithPolygonClipping) {
  // The triangle overlaps the box iff clipping it to the box's six
  // half-spaces leaves something. Random configurations almost never touch
  // exactly, where the two could disagree by rounding.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> coordinate(-2.0, 2.0);
  std::uniform_real_distribution<double> size(0.05, 1.5);
  int overlaps = 0;
  constexpr int kTrials = 50000;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Eigen::Vector3d lo(coordinate(rng) * 0.3, coordinate(rng) * 0.3, coordinate(rng) * 0.3);
    const Eigen::AlignedBox3d box(lo, lo + Eigen::Vector3d(size(rng), size(rng), size(rng)));
    const Eigen::Vector3d a(coordinate(rng), coordinate(rng), coordinate(rng));
    const Eigen::Vector3d b(coordinate(rng), coordinate(rng), coordinate(rng));
    const Eigen::Vector3d c(coordinate(rng), coordinate(rng), coordinate(rng));
    std::vector<Eigen::Vector3d> polygon = {a, b, c};
    for (int i = 0; i < 3 && !polygon.empty(); ++i) {
      polygon = Clip(polygon, Eigen::Vector3d::Unit(i), box.max()[i]);
      if (!polygon.empty()) polygon = Clip(polygon, -Eigen::Vector3d::Unit(i), -box.min()[i]);
    }
    const bool expected = !polygon.empty();
    overlaps += expected;
    ASSERT_EQ(TriangleOverlapsBox(box, a, b, c), expected)
        << "trial " << trial << ": box " << box.min().transpose() << " .. " << box.max().transpose()
        << ", triangle " << a.transpose() << " / " << b.transpose() << " / " << c.transpose();
  }
  // Both outcomes occur often, so the comparison means something.
  EXPECT_GT(overlaps, kTrials / 10);
  EXPECT_LT(overlaps, kTrials * 9 / 10);
}

TEST(Voxelizer, SameMeshSameKeysInSameOrder) {
  std::mt19937_64 rng(4);
  const auto meshes = TestMeshes(rng);
  const VoxelMap a = Voxelize(meshes[1].second, 0.05);
  const VoxelMap b = Voxelize(meshes[1].second, 0.05);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(std::equal(a.occupied().begin(), a.occupied().end(), b.occupied().begin()));
}

TEST(Voxelizer, BadResolutionIsRefused) {
  TriangleMesh room;
  AddBox(room, {0, 0, 0}, {7, 7, 3});
  for (double resolution : {0.0, -0.1, std::numeric_limits<double>::quiet_NaN(),
                            std::numeric_limits<double>::infinity()}) {
    EXPECT_THROW(Voxelize(room, resolution), Error) << resolution;
  }
  // Absurdly fine: 7e4 x 7e4 columns per wall is beyond kMaxVoxelColumns.
  EXPECT_THROW(Voxelize(room, 1e-4), Error);
  // Keys beyond 2^30: a small triangle 20,000 km from the origin at 1 cm
  // (2e9 voxels out), though its columns are few.
  TriangleMesh far;
  AddTriangle(far, {2e7, 0, 0}, {2e7 + 1, 0, 0}, {2e7, 1, 0});
  EXPECT_THROW(Voxelize(far, 1e-2), Error);
  EXPECT_NO_THROW(Voxelize(far, 0.1));
}

}  // namespace
}  // namespace rassl::sim
