// Test and benchmark helper: closed-form acoustics of an empty shoebox room
// [0, size] (the image-source lattice of Allen and Berkley, 1979) and ray paths
// traced in it by exact specular reflection on the six planes. Written for the
// tests, independently of core's inverse tracer, so a fault in one does not
// hide in the other.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <vector>

#include "core/localize/ray_path.h"
#include "core/voxel_map.h"

namespace rassl::testing {

struct ImageSource {
  Eigen::Vector3d position;
  int order = 0;  // reflections: |i| + |j| + |k|
};

// The image of coordinate s in [0, length] with lattice index i: even i
// translates, odd i mirrors.
inline double ImageCoordinate(int i, double s, double length) {
  return (i % 2 == 0) ? i * length + s : (i + 1) * length - s;
}

// Every image of `source` with order <= max_order, lowest order first.
inline std::vector<ImageSource> ShoeboxImages(const Eigen::Vector3d& size,
                                              const Eigen::Vector3d& source, int max_order) {
  std::vector<ImageSource> images;
  for (int order = 0; order <= max_order; ++order) {
    for (int i = -order; i <= order; ++i) {
      for (int j = -order; j <= order; ++j) {
        for (int k = -order; k <= order; ++k) {
          if (std::abs(i) + std::abs(j) + std::abs(k) != order) continue;
          images.push_back({Eigen::Vector3d(ImageCoordinate(i, source.x(), size.x()),
                                            ImageCoordinate(j, source.y(), size.y()),
                                            ImageCoordinate(k, source.z(), size.z())),
                            order});
        }
      }
    }
  }
  return images;
}

// A ray from `origin` along unit `direction`, reflected specularly by the
// box's planes, with max_reflections reflections (max_reflections + 1
// segments, the last ending on a wall).
inline RayPath TraceShoebox(const Eigen::Vector3d& size, const Eigen::Vector3d& origin,
                            const Eigen::Vector3d& direction, int max_reflections, int signal = 0) {
  RayPath path;
  path.signal = signal;
  Eigen::Vector3d p = origin;
  Eigen::Vector3d d = direction.normalized();
  double travelled = 0.0;
  for (int order = 0; order <= max_reflections; ++order) {
    // Distance to the first plane ahead, and which axis it bounds.
    double t_exit = std::numeric_limits<double>::infinity();
    int axis = 0;
    for (int a = 0; a < 3; ++a) {
      if (d[a] == 0.0) continue;
      const double t = ((d[a] > 0.0 ? size[a] : 0.0) - p[a]) / d[a];
      if (t < t_exit) {
        t_exit = t;
        axis = a;
      }
    }
    path.segments.push_back(RaySegment{p, d, t_exit, 1.0, order, travelled});
    travelled += t_exit;
    p = p + t_exit * d;
    d[axis] = -d[axis];
  }
  return path;
}

// The box's six walls as one layer of voxels just outside [0, size], so
// their inner faces are the room's planes (size a multiple of resolution).
inline VoxelMap ShoeboxWallMap(const Eigen::Vector3d& size, double resolution) {
  VoxelMap map(resolution);
  const Eigen::Vector3i n = (size / resolution).array().round().cast<int>();
  for (int x = -1; x <= n.x(); ++x) {
    for (int y = -1; y <= n.y(); ++y) {
      for (int z = -1; z <= n.z(); ++z) {
        if (x == -1 || x == n.x() || y == -1 || y == n.y() || z == -1 || z == n.z()) {
          map.Insert({x, y, z});
        }
      }
    }
  }
  return map;
}

}  // namespace rassl::testing
