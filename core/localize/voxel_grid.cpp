// Dense bit grid and Amanatides-Woo 3D DDA (Amanatides and Woo, "A fast voxel
// traversal algorithm for ray tracing", Eurographics 1987): t_max holds, per
// axis, the ray parameter of the next voxel boundary, t_delta the parameter
// step between boundaries; each step crosses the nearest boundary.
#include "core/localize/voxel_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/check.h"

namespace rassl {
namespace {

// Where the ray meets the box: entry and exit parameters and the entry axis.
struct Slab {
  double t_near = -std::numeric_limits<double>::infinity();
  double t_far = std::numeric_limits<double>::infinity();
  int near_axis = 0;
};

std::optional<Slab> IntersectBox(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& o,
                                 const Eigen::Vector3d& d) {
  Slab slab;
  for (int i = 0; i < 3; ++i) {
    // A ray parallel to a slab misses unless it runs inside it.
    if (d[i] == 0.0) {
      if (o[i] < box.min()[i] || o[i] > box.max()[i]) return std::nullopt;
      continue;
    }
    const double t1 = (box.min()[i] - o[i]) / d[i];
    const double t2 = (box.max()[i] - o[i]) / d[i];
    const double near = std::min(t1, t2), far = std::max(t1, t2);
    if (near > slab.t_near) {
      slab.t_near = near;
      slab.near_axis = i;
    }
    slab.t_far = std::min(slab.t_far, far);
  }
  if (slab.t_far < std::max(slab.t_near, 0.0)) return std::nullopt;
  return slab;
}

int32_t Clamp(int64_t k, int32_t lo, int32_t hi) {
  return static_cast<int32_t>(std::clamp<int64_t>(k, lo, hi));
}

}  // namespace

VoxelGrid::VoxelGrid(const VoxelMap& map) : resolution_(map.resolution()) {
  RASSL_CHECK_MSG(!map.empty(), "a VoxelGrid needs at least one occupied voxel");
  RASSL_CHECK_MSG(std::isfinite(resolution_) && resolution_ > 0.0, "resolution " << resolution_);

  // The occupied key range and its box.
  map_min_key_ = map_max_key_ = *map.occupied().begin();
  for (const VoxelKey& k : map.occupied()) {
    map_min_key_ = {std::min(map_min_key_.x, k.x), std::min(map_min_key_.y, k.y),
                    std::min(map_min_key_.z, k.z)};
    map_max_key_ = {std::max(map_max_key_.x, k.x), std::max(map_max_key_.y, k.y),
                    std::max(map_max_key_.z, k.z)};
  }
  bounds_ = Eigen::AlignedBox3d(
      Eigen::Vector3d(map_min_key_.x, map_min_key_.y, map_min_key_.z) * resolution_,
      (Eigen::Vector3d(map_max_key_.x, map_max_key_.y, map_max_key_.z) + Eigen::Vector3d::Ones()) *
          resolution_);

  // The grid: the key range plus one voxel on every side.
  min_key_ = {map_min_key_.x - 1, map_min_key_.y - 1, map_min_key_.z - 1};
  size_[0] = int64_t{map_max_key_.x} - map_min_key_.x + 3;
  size_[1] = int64_t{map_max_key_.y} - map_min_key_.y + 3;
  size_[2] = int64_t{map_max_key_.z} - map_min_key_.z + 3;
  const double cells = static_cast<double>(size_[0]) * size_[1] * size_[2];
  if (cells > static_cast<double>(kMaxDenseCells)) {
    keys_ = map.occupied();
    return;
  }

  // Fill the bits.
  bits_.assign((static_cast<uint64_t>(cells) + 63) / 64, 0);
  for (const VoxelKey& k : map.occupied()) {
    const uint64_t i = Index(k.x, k.y, k.z);
    bits_[i >> 6] |= uint64_t{1} << (i & 63);
  }
}

bool VoxelGrid::InGrid(int64_t x, int64_t y, int64_t z) const {
  return x >= min_key_.x && y >= min_key_.y && z >= min_key_.z && x < min_key_.x + size_[0] &&
         y < min_key_.y + size_[1] && z < min_key_.z + size_[2];
}

uint64_t VoxelGrid::Index(int64_t x, int64_t y, int64_t z) const {
  return static_cast<uint64_t>(((z - min_key_.z) * size_[1] + (y - min_key_.y)) * size_[0] +
                               (x - min_key_.x));
}

bool VoxelGrid::Occupied(const VoxelKey& key) const {
  if (!InGrid(key.x, key.y, key.z)) return false;
  if (bits_.empty()) return keys_.count(key) != 0;
  const uint64_t i = Index(key.x, key.y, key.z);
  return (bits_[i >> 6] >> (i & 63)) & 1;
}

VoxelKey VoxelGrid::KeyOf(const Eigen::Vector3d& p) const {
  return {static_cast<int32_t>(std::floor(p.x() / resolution_)),
          static_cast<int32_t>(std::floor(p.y() / resolution_)),
          static_cast<int32_t>(std::floor(p.z() / resolution_))};
}

Eigen::Vector3d VoxelGrid::CenterOf(const VoxelKey& key) const {
  return (Eigen::Vector3d(key.x, key.y, key.z) + Eigen::Vector3d::Constant(0.5)) * resolution_;
}

std::optional<double> VoxelGrid::ExitDistance(const Eigen::Vector3d& origin,
                                              const Eigen::Vector3d& direction) const {
  const std::optional<Slab> slab = IntersectBox(bounds_, origin, direction);
  if (!slab) return std::nullopt;
  return slab->t_far;
}

std::optional<VoxelHit> VoxelGrid::FirstOccupied(const Eigen::Vector3d& origin,
                                                 const Eigen::Vector3d& direction,
                                                 double max_length, const Surface* surface) const {
  RASSL_CHECK_MSG(origin.allFinite() && direction.allFinite(),
                  "origin " << origin.transpose() << " direction " << direction.transpose());
  RASSL_CHECK_MSG(std::abs(direction.norm() - 1.0) < 1e-6,
                  "direction not unit: " << direction.transpose());
  RASSL_CHECK_MSG(max_length >= 0.0, "max_length " << max_length);

  // Clip the ray to the map's box.
  const std::optional<Slab> slab = IntersectBox(bounds_, origin, direction);
  if (!slab) return std::nullopt;
  const bool starts_inside = slab->t_near <= 0.0;
  const double t_enter = std::max(slab->t_near, 0.0);
  const double t_end = std::min(slab->t_far, max_length);
  if (t_enter > t_end) return std::nullopt;

  // The start voxel (clamped into the key range against rounding on the box).
  const Eigen::Vector3d start = origin + t_enter * direction;
  const VoxelKey raw = KeyOf(start);
  int32_t key[3] = {Clamp(raw.x, map_min_key_.x, map_max_key_.x),
                    Clamp(raw.y, map_min_key_.y, map_max_key_.y),
                    Clamp(raw.z, map_min_key_.z, map_max_key_.z)};
  const int32_t lo[3] = {map_min_key_.x, map_min_key_.y, map_min_key_.z};
  const int32_t hi[3] = {map_max_key_.x, map_max_key_.y, map_max_key_.z};

  // Per axis: step sign, parameter of the next boundary, parameter per voxel.
  int step[3];
  double t_max[3], t_delta[3];
  for (int i = 0; i < 3; ++i) {
    step[i] = direction[i] > 0.0 ? 1 : (direction[i] < 0.0 ? -1 : 0);
    if (step[i] == 0) {
      t_max[i] = t_delta[i] = std::numeric_limits<double>::infinity();
      continue;
    }
    const double border = (static_cast<double>(key[i]) + (step[i] > 0 ? 1.0 : 0.0)) * resolution_;
    t_max[i] = (border - origin[i]) / direction[i];
    t_delta[i] = resolution_ / std::abs(direction[i]);
  }

  // A hit on entering voxel `key` across the face normal to `axis` at t.
  const auto make_hit = [&](int axis, double t) {
    VoxelHit hit;
    hit.key = {key[0], key[1], key[2]};
    hit.t = t;
    hit.point = origin + t * direction;
    hit.axis = axis;
    hit.face_normal = Eigen::Vector3d::Zero();
    hit.face_normal[axis] = direction[axis] > 0.0 ? -1.0 : 1.0;
    return hit;
  };

  // Whether an occupied voxel of the start run may be skipped: any, or only
  // those of the surface the ray reflects from.
  const auto skippable = [&]() {
    if (!surface) return true;
    const Eigen::Vector3d c = CenterOf({key[0], key[1], key[2]});
    return std::abs((c - surface->point).dot(surface->normal)) <= surface->half_thickness;
  };

  // A ray from outside hits the voxel where it enters; one from inside skips
  // the occupied run it starts in.
  bool skipping = false;
  if (Occupied({key[0], key[1], key[2]})) {
    if (!starts_inside) return make_hit(slab->near_axis, t_enter);
    skipping = true;
  }

  // Step to the nearest boundary until a hit or the end of the ray. A start
  // run that reaches the edge of the map's box went through a surface the
  // ray grazed (a reflection next to a wall, in its corner voxels): the last
  // voxel of the run is the hit, rather than letting the ray out of the map.
  int entry_axis = slab->near_axis;  // how the ray entered the current voxel
  double entry_t = t_enter;
  const bool box_ends_ray = slab->t_far <= max_length;
  while (true) {
    const int axis = (t_max[0] <= t_max[1] && t_max[0] <= t_max[2]) ? 0
                     : (t_max[1] <= t_max[2])                       ? 1
                                                                    : 2;
    const double t = t_max[axis];
    const int32_t next = key[axis] + step[axis];
    if (t > t_end || next < lo[axis] || next > hi[axis]) {
      if (skipping && (box_ends_ray || t <= t_end)) return make_hit(entry_axis, entry_t);
      return std::nullopt;
    }
    key[axis] = next;
    t_max[axis] += t_delta[axis];
    entry_axis = axis;
    entry_t = t;
    if (Occupied({key[0], key[1], key[2]})) {
      if (!skipping || !skippable()) return make_hit(axis, t);
    } else {
      skipping = false;
    }
  }
}

}  // namespace rassl
