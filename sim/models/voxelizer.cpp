// Surface voxelization by exact triangle-box overlap: the separating-axis
// test of T. Akenine-Moller, "Fast 3D Triangle-Box Overlap Testing" (Journal
// of Graphics Tools, 2001), written in double. Each triangle visits only the
// voxels its plane can reach: along the axis where its normal is largest,
// each column of its bounding box holds a few candidate voxels (the plane's
// range over the column), and each candidate is decided by the exact test.
// Candidate boxes are padded by kPadding (relative to the resolution) so that
// rounding in floor(p / res) never leaves a surface point's voxel out.
#include "sim/models/voxelizer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <tuple>
#include <vector>

#include "core/check.h"
#include "core/error.h"

namespace rassl::sim {
namespace {

// Padding of candidate boxes, relative to the resolution: far above the
// rounding of coordinates up to kMaxVoxelKey voxels from the origin
// (2^30 * 2^-52 = 2.4e-7), far below anything a map can resolve.
constexpr double kPadding = 1e-6;

// A triangle's vertices.
struct Triangle {
  Eigen::Vector3d a, b, c;
};

// The voxel keys of a triangle's bounding box, per axis, inclusive.
struct KeyRange {
  Eigen::Vector3i lo, hi;
};

int KeyOf(double x, double resolution) { return static_cast<int>(std::floor(x / resolution)); }

KeyRange KeyBounds(const Triangle& t, double resolution) {
  KeyRange range;
  for (int i = 0; i < 3; ++i) {
    range.lo[i] = KeyOf(std::min({t.a[i], t.b[i], t.c[i]}), resolution);
    range.hi[i] = KeyOf(std::max({t.a[i], t.b[i], t.c[i]}), resolution);
  }
  return range;
}

// The axis along which the triangle's normal is largest.
int DominantAxis(const Eigen::Vector3d& normal) {
  int axis = 0;
  normal.cwiseAbs().maxCoeff(&axis);
  return axis;
}

// True if the triangle's normal is too small, relative to its edges, for
// the column walk (a needle or a point): such a triangle visits its whole
// bounding box instead.
bool IsNeedle(const Triangle& t, const Eigen::Vector3d& normal) {
  const double longest =
      std::max({(t.b - t.a).squaredNorm(), (t.c - t.b).squaredNorm(), (t.a - t.c).squaredNorm()});
  return !(normal.norm() > 1e-6 * longest);
}

// The columns a triangle visits: the bounding box across the dominant axis.
long long ColumnCount(const KeyRange& range, int axis) {
  long long count = 1;
  for (int i = 0; i < 3; ++i) {
    if (i != axis) count *= static_cast<long long>(range.hi[i]) - range.lo[i] + 1;
  }
  return count;
}

// True if the box [-half, half] is separated from the triangle (v0, v1, v2)
// along the axis (not necessarily unit; a zero axis separates nothing).
bool SeparatedAlong(const Eigen::Vector3d& axis, const Eigen::Vector3d& half,
                    const Eigen::Vector3d& v0, const Eigen::Vector3d& v1,
                    const Eigen::Vector3d& v2) {
  const double p0 = axis.dot(v0), p1 = axis.dot(v1), p2 = axis.dot(v2);
  const double r = half.dot(axis.cwiseAbs());
  return std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r;
}

// Adds the keys of every voxel of the triangle that overlaps it.
void VoxelizeTriangle(const Triangle& t, double resolution, std::vector<VoxelKey>& keys) {
  const KeyRange range = KeyBounds(t, resolution);
  const Eigen::Vector3d normal = (t.b - t.a).cross(t.c - t.a);
  const double pad = kPadding * resolution;

  // Tests one voxel and keeps it if it overlaps.
  auto visit = [&](const Eigen::Vector3i& key) {
    const Eigen::Vector3d lo = key.cast<double>() * resolution;
    const Eigen::AlignedBox3d box(lo - Eigen::Vector3d::Constant(pad),
                                  lo + Eigen::Vector3d::Constant(resolution + pad));
    if (TriangleOverlapsBox(box, t.a, t.b, t.c)) keys.push_back({key.x(), key.y(), key.z()});
  };

  // A needle: every voxel of its bounding box is a candidate.
  if (IsNeedle(t, normal)) {
    for (int x = range.lo.x(); x <= range.hi.x(); ++x)
      for (int y = range.lo.y(); y <= range.hi.y(); ++y)
        for (int z = range.lo.z(); z <= range.hi.z(); ++z) visit({x, y, z});
    return;
  }

  // Otherwise walk the columns across the dominant axis c; in each, the
  // candidates are the keys of the plane's range over the column's cell,
  // n_c p_c = n . a - n_u p_u - n_v p_v, clamped to the bounding box.
  const int c = DominantAxis(normal);
  const int u = (c + 1) % 3, v = (c + 2) % 3;
  const double offset = normal.dot(t.a);
  for (int i = range.lo[u]; i <= range.hi[u]; ++i) {
    for (int j = range.lo[v]; j <= range.hi[v]; ++j) {
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (int corner = 0; corner < 4; ++corner) {
        const double pu = (i + (corner & 1)) * resolution;
        const double pv = (j + (corner >> 1)) * resolution;
        const double pc = (offset - normal[u] * pu - normal[v] * pv) / normal[c];
        lo = std::min(lo, pc);
        hi = std::max(hi, pc);
      }
      const int k_lo = std::max(range.lo[c], KeyOf(lo - pad, resolution));
      const int k_hi = std::min(range.hi[c], KeyOf(hi + pad, resolution));
      for (int k = k_lo; k <= k_hi; ++k) {
        Eigen::Vector3i key;
        key[c] = k;
        key[u] = i;
        key[v] = j;
        visit(key);
      }
    }
  }
}

// Refuses a resolution that is not finite and positive.
void CheckResolution(double resolution) {
  if (!(std::isfinite(resolution) && resolution > 0.0)) {
    std::ostringstream message;
    message << "voxelize: resolution must be finite and > 0 m, got " << resolution;
    throw Error(message.str());
  }
}

// The mesh's triangles; checks the mesh's invariants and the grid's size.
std::vector<Triangle> Triangles(const TriangleMesh& mesh, double resolution) {
  const int n = static_cast<int>(mesh.vertices.size());
  std::vector<Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& index : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      RASSL_CHECK_MSG(index[k] >= 0 && index[k] < n, index.transpose() << " of " << n);
      RASSL_CHECK_MSG(mesh.vertices[index[k]].allFinite(), mesh.vertices[index[k]].transpose());
    }
    triangles.push_back(
        {mesh.vertices[index[0]], mesh.vertices[index[1]], mesh.vertices[index[2]]});
  }

  // The keys must fit in int32, and the columns under the cap.
  const Eigen::AlignedBox3d bounds = mesh.Bounds();
  if (!mesh.vertices.empty()) {
    const double extent =
        std::max(bounds.min().cwiseAbs().maxCoeff(), bounds.max().cwiseAbs().maxCoeff());
    if (extent / resolution >= kMaxVoxelKey) {
      std::ostringstream message;
      message << "voxelize: resolution " << resolution << " m is too fine for a mesh reaching "
              << extent << " m from the origin (keys beyond 2^30)";
      throw Error(message.str());
    }
  }
  long long columns = 0;
  for (const Triangle& t : triangles) {
    const KeyRange range = KeyBounds(t, resolution);
    const Eigen::Vector3d normal = (t.b - t.a).cross(t.c - t.a);
    columns += IsNeedle(t, normal)
                   ? ColumnCount(range, 0) * (static_cast<long long>(range.hi[0]) - range.lo[0] + 1)
                   : ColumnCount(range, DominantAxis(normal));
    if (columns > kMaxVoxelColumns) {
      std::ostringstream message;
      message << "voxelize: resolution " << resolution << " m would visit more than "
              << kMaxVoxelColumns << " voxel columns for a mesh of " << bounds.sizes().x() << " x "
              << bounds.sizes().y() << " x " << bounds.sizes().z() << " m; use a coarser one";
      throw Error(message.str());
    }
  }
  return triangles;
}

}  // namespace

bool TriangleOverlapsBox(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // The triangle relative to the box's centre.
  const Eigen::Vector3d center = box.center();
  const Eigen::Vector3d half = 0.5 * box.sizes();
  const Eigen::Vector3d v0 = a - center, v1 = b - center, v2 = c - center;
  const std::array<Eigen::Vector3d, 3> edges = {v1 - v0, v2 - v1, v0 - v2};

  // The box's face normals: the triangle's bounding box against the box.
  for (int i = 0; i < 3; ++i) {
    if (std::min({v0[i], v1[i], v2[i]}) > half[i] || std::max({v0[i], v1[i], v2[i]}) < -half[i])
      return false;
  }

  // The triangle's normal: the plane against the box.
  if (SeparatedAlong(edges[0].cross(edges[1]), half, v0, v1, v2)) return false;

  // The nine cross products of a box axis and a triangle edge.
  for (int i = 0; i < 3; ++i) {
    for (const Eigen::Vector3d& edge : edges) {
      if (SeparatedAlong(Eigen::Vector3d::Unit(i).cross(edge), half, v0, v1, v2)) return false;
    }
  }
  return true;
}

void CheckVoxelizable(const TriangleMesh& mesh, double resolution) {
  CheckResolution(resolution);
  Triangles(mesh, resolution);
}

VoxelMap Voxelize(const TriangleMesh& mesh, double resolution) {
  CheckResolution(resolution);
  const std::vector<Triangle> triangles = Triangles(mesh, resolution);

  // The overlapping voxels of every triangle, sorted and without repeats.
  std::vector<VoxelKey> keys;
  for (const Triangle& t : triangles) VoxelizeTriangle(t, resolution, keys);
  auto less = [](const VoxelKey& p, const VoxelKey& q) {
    return std::tie(p.x, p.y, p.z) < std::tie(q.x, q.y, q.z);
  };
  std::sort(keys.begin(), keys.end(), less);
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());

  // Inserted in sorted order, so the set's history is the same every run.
  VoxelMap map(resolution);
  for (const VoxelKey& key : keys) map.Insert(key);
  return map;
}

}  // namespace rassl::sim
