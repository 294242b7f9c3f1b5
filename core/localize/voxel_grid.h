// A traversal structure over an occupancy map: a dense bit grid covering the
// map's occupied bounds plus a margin of one voxel, walked by the 3D DDA of
// Amanatides and Woo ("A fast voxel traversal algorithm for ray tracing",
// Eurographics 1987). OctoMap's castRay walks the tree from the root at every
// step; this visits each voxel in O(1). Keys follow core/voxel_map.h.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/voxel_map.h"

namespace rassl {

struct VoxelHit {
  VoxelKey key;           // the occupied voxel
  double t = 0.0;         // m along the ray where it enters the voxel
  Eigen::Vector3d point;  // origin + t * direction, on the voxel's entry face
  int axis = 0;           // the entry face is normal to this axis (0 x, 1 y, 2 z)
  // The entry face's outward normal (pointing back toward the ray): the
  // fallback surface normal when no plane can be fitted.
  Eigen::Vector3d face_normal;
};

class VoxelGrid {
 public:
  // Grids above this many cells (128 MiB of bits) fall back to hash lookups in
  // the map's key set: a map with two far-apart voxels must not allocate
  // terabytes. The traversal is the same, only slower per step.
  static constexpr uint64_t kMaxDenseCells = uint64_t{1} << 30;

  // The map must not be empty; its keys are copied.
  explicit VoxelGrid(const VoxelMap& map);

  double resolution() const { return resolution_; }
  // The box of the map's occupied voxels (without the margin): rays end
  // where they leave it.
  const Eigen::AlignedBox3d& bounds() const { return bounds_; }
  bool dense() const { return !bits_.empty(); }

  bool Occupied(const VoxelKey& key) const;
  VoxelKey KeyOf(const Eigen::Vector3d& p) const;
  Eigen::Vector3d CenterOf(const VoxelKey& key) const;

  // The first occupied voxel that the ray origin + t * direction enters for
  // 0 < t <= max_length, or nullopt if it leaves bounds() (or passes
  // max_length) first. direction must be a finite unit vector.
  //
  // A ray that starts inside occupied voxels (as a reflected ray does: it
  // starts on or inside the surface it reflects from) skips the run of
  // occupied voxels it starts in and reports the first occupied voxel after
  // it has crossed at least one free voxel. A ray starting outside bounds()
  // is clipped to the box first; the voxel where it enters is then a hit if
  // occupied. Ties on exact voxel boundaries (a ray through an edge or corner)
  // step x before y before z, unlike OctoMap, which may pick another axis.
  //
  // With a `surface` (a reflected ray: the plane it reflects from), only the
  // occupied voxels of the start run whose centres lie within
  // surface->half_thickness of that plane are skipped; another occupied
  // voxel in the run is a hit. Without it, a ray that reflects off a floor
  // next to a wall would tunnel through the wall and leave the map. For the
  // same reason a start run that reaches the edge of bounds() ends in a hit
  // on its last voxel (possibly the start voxel, at t = 0) instead of nullopt.
  struct Surface {
    Eigen::Vector3d point;   // on the plane
    Eigen::Vector3d normal;  // unit
    double half_thickness = 0.0;
  };
  std::optional<VoxelHit> FirstOccupied(const Eigen::Vector3d& origin,
                                        const Eigen::Vector3d& direction, double max_length,
                                        const Surface* surface = nullptr) const;

  // The distance along the ray to where it leaves bounds(), or nullopt if it
  // never meets the box for t >= 0.
  std::optional<double> ExitDistance(const Eigen::Vector3d& origin,
                                     const Eigen::Vector3d& direction) const;

 private:
  bool InGrid(int64_t x, int64_t y, int64_t z) const;
  uint64_t Index(int64_t x, int64_t y, int64_t z) const;

  double resolution_;
  Eigen::AlignedBox3d bounds_;
  VoxelKey min_key_;                    // lowest key of the grid (bounds minus the margin)
  int64_t size_[3] = {};                // grid cells per axis
  VoxelKey map_min_key_, map_max_key_;  // occupied key range
  std::vector<uint64_t> bits_;          // dense occupancy, x fastest
  VoxelMap::KeySet keys_;               // sparse fallback when the grid is too large
};

}  // namespace rassl
