// An occupancy map as a set of occupied voxels at one resolution: the value
// type that crosses from map files (core/formats/octomap_io.h) and the voxelizer
// (sim/) into the localizer. Voxel keys follow OctoMap's discretisation:
// key = floor(p / resolution), centre = (key + 0.5) * resolution.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <unordered_set>

namespace rassl {

struct VoxelKey {
  int32_t x = 0;
  int32_t y = 0;
  int32_t z = 0;
  friend bool operator==(const VoxelKey&, const VoxelKey&) = default;
};

struct VoxelKeyHash {
  size_t operator()(const VoxelKey& k) const {
    // Large odd multipliers mix the three coordinates (Teschner et al. 2003).
    return static_cast<size_t>(static_cast<uint32_t>(k.x) * 73856093u ^
                               static_cast<uint32_t>(k.y) * 19349663u ^
                               static_cast<uint32_t>(k.z) * 83492791u);
  }
};

class VoxelMap {
 public:
  using KeySet = std::unordered_set<VoxelKey, VoxelKeyHash>;

  explicit VoxelMap(double resolution) : resolution_(resolution) {}

  double resolution() const { return resolution_; }
  size_t size() const { return occupied_.size(); }
  bool empty() const { return occupied_.empty(); }
  const KeySet& occupied() const { return occupied_; }

  void Insert(const VoxelKey& key) { occupied_.insert(key); }
  void Erase(const VoxelKey& key) { occupied_.erase(key); }
  bool Contains(const VoxelKey& key) const { return occupied_.count(key) != 0; }
  bool ContainsPoint(const Eigen::Vector3d& p) const { return Contains(KeyOf(p)); }

  VoxelKey KeyOf(const Eigen::Vector3d& p) const {
    return {static_cast<int32_t>(std::floor(p.x() / resolution_)),
            static_cast<int32_t>(std::floor(p.y() / resolution_)),
            static_cast<int32_t>(std::floor(p.z() / resolution_))};
  }
  Eigen::Vector3d CenterOf(const VoxelKey& key) const {
    return (Eigen::Vector3d(key.x, key.y, key.z) + Eigen::Vector3d::Constant(0.5)) * resolution_;
  }

  // The axis-aligned box covering every occupied voxel (empty box if none).
  Eigen::AlignedBox3d Bounds() const {
    Eigen::AlignedBox3d box;
    const Eigen::Vector3d half = Eigen::Vector3d::Constant(0.5 * resolution_);
    for (const VoxelKey& key : occupied_) {
      const Eigen::Vector3d c = CenterOf(key);
      box.extend(c - half);
      box.extend(c + half);
    }
    return box;
  }

 private:
  double resolution_;
  KeySet occupied_;
};

}  // namespace rassl
