// The map model: a SLAM-built occupancy map (as RTAB-Map builds from a depth
// camera and a laser scanner, the paper's Sec. V) simulated from the exact
// surface voxels. In order, with every voxel visited in sorted key order so
// the result depends on the seed only (never on hash-set order):
//   1. holes: each surface voxel is dropped with probability hole_rate
//      (dark, glossy or unseen patches);
//   2. jitter: each kept voxel moves with probability jitter to one of its
//      26 neighbours, uniformly (depth noise of about a voxel);
//   3. outliers: each surface voxel spawns, with probability outlier_rate,
//      one stray voxel at a uniform offset in [-kOutlierReachVoxels,
//      kOutlierReachVoxels]^3 voxels, redrawn (up to kOutlierTries times)
//      while it lands on a surface voxel or on a voxel already in the map,
//      so every outlier adds a voxel near a surface (speckle, people
//      passing); so about outlier_rate * N stray voxels are added;
//   4. pose error: one rigid transform, a translation N(0,
//      pose_error_position) per axis and a rotation by N(0,
//      pose_error_angle_deg) about a uniformly random axis through the
//      exact map's centre, moves every voxel centre, which is then
//      re-discretised (a misregistered map; rotation may alias a few voxels
//      of a wall into one, or leave a pinhole).
#include "sim/models/map_model.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <tuple>
#include <vector>

#include "core/check.h"

namespace rassl::sim {
namespace {

// How many times an outlier's offset is redrawn before it is given up.
constexpr int kOutlierTries = 32;

// The keys of a set in sorted (x, y, z) order.
std::vector<VoxelKey> SortedKeys(const VoxelMap::KeySet& set) {
  std::vector<VoxelKey> keys(set.begin(), set.end());
  std::sort(keys.begin(), keys.end(), [](const VoxelKey& p, const VoxelKey& q) {
    return std::tie(p.x, p.y, p.z) < std::tie(q.x, q.y, q.z);
  });
  return keys;
}

// Checks the spec's values: they were validated where they were read.
void CheckSpec(const MapModelSpec& spec) {
  for (double p : {spec.jitter, spec.hole_rate, spec.outlier_rate}) {
    RASSL_CHECK_MSG(p >= 0.0 && p <= 1.0, p);
  }
  for (double sigma : {spec.pose_error_position, spec.pose_error_angle_deg}) {
    RASSL_CHECK_MSG(std::isfinite(sigma) && sigma >= 0.0, sigma);
  }
}

// The 26 neighbours' offsets, in a fixed order.
std::vector<VoxelKey> NeighbourOffsets() {
  std::vector<VoxelKey> offsets;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z)
        if (x != 0 || y != 0 || z != 0) offsets.push_back({x, y, z});
  return offsets;
}

VoxelKey Add(const VoxelKey& p, const VoxelKey& q) { return {p.x + q.x, p.y + q.y, p.z + q.z}; }

// Steps 1 and 2: holes and jitter.
VoxelMap::KeySet HolesAndJitter(const std::vector<VoxelKey>& surface, const MapModelSpec& spec,
                                std::mt19937_64& rng, MapModelSummary& summary) {
  const std::vector<VoxelKey> neighbours = NeighbourOffsets();
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<size_t> pick(0, neighbours.size() - 1);
  VoxelMap::KeySet kept;
  for (const VoxelKey& key : surface) {
    if (spec.hole_rate > 0.0 && unit(rng) < spec.hole_rate) {
      ++summary.holes;
      continue;
    }
    if (spec.jitter > 0.0 && unit(rng) < spec.jitter) {
      ++summary.jittered;
      kept.insert(Add(key, neighbours[pick(rng)]));
      continue;
    }
    kept.insert(key);
  }
  return kept;
}

// Step 3: stray voxels near the surface, added to `map`.
void AddOutliers(const std::vector<VoxelKey>& surface, const VoxelMap& exact, double rate,
                 std::mt19937_64& rng, VoxelMap::KeySet& map, MapModelSummary& summary) {
  if (rate <= 0.0) return;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int> offset(-kOutlierReachVoxels, kOutlierReachVoxels);
  for (const VoxelKey& key : surface) {
    if (unit(rng) >= rate) continue;
    for (int attempt = 0; attempt < kOutlierTries; ++attempt) {
      const int dx = offset(rng), dy = offset(rng), dz = offset(rng);
      const VoxelKey stray = Add(key, {dx, dy, dz});
      if (exact.Contains(stray) || map.count(stray) != 0) continue;
      map.insert(stray);
      ++summary.outliers;
      break;
    }
  }
}

// Step 4: one rigid transform about `center`, every voxel re-discretised.
VoxelMap::KeySet PoseError(const VoxelMap::KeySet& map, double resolution,
                           const Eigen::Vector3d& center, const MapModelSpec& spec,
                           std::mt19937_64& rng) {
  // The transform: translation per axis, then an angle about a random axis.
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  if (spec.pose_error_position > 0.0) {
    std::normal_distribution<double> offset(0.0, spec.pose_error_position);
    for (int i = 0; i < 3; ++i) translation[i] = offset(rng);
  }
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  if (spec.pose_error_angle_deg > 0.0) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const double z = 2.0 * unit(rng) - 1.0;
    const double phi = 2.0 * std::numbers::pi * unit(rng);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const Eigen::Vector3d axis(r * std::cos(phi), r * std::sin(phi), z);
    std::normal_distribution<double> angle_deg(0.0, spec.pose_error_angle_deg);
    rotation = Eigen::AngleAxisd(angle_deg(rng) * std::numbers::pi / 180.0, axis).matrix();
  }

  // Every voxel centre moved and re-discretised.
  const VoxelMap grid(resolution);
  VoxelMap::KeySet moved;
  for (const VoxelKey& key : SortedKeys(map)) {
    const Eigen::Vector3d p = grid.CenterOf(key);
    moved.insert(grid.KeyOf(rotation * (p - center) + center + translation));
  }
  return moved;
}

}  // namespace

MapModelResult ApplyMapModelWithSummary(const VoxelMap& exact, const MapModelSpec& spec,
                                        std::mt19937_64& rng) {
  CheckSpec(spec);
  MapModelResult result{VoxelMap(exact.resolution()), {}};
  MapModelSummary& summary = result.summary;
  const std::vector<VoxelKey> surface = SortedKeys(exact.occupied());
  summary.surface = static_cast<int>(surface.size());

  // Holes, jitter, outliers, then the global pose error.
  VoxelMap::KeySet map = HolesAndJitter(surface, spec, rng, summary);
  AddOutliers(surface, exact, spec.outlier_rate, rng, map, summary);
  if (spec.pose_error_position > 0.0 || spec.pose_error_angle_deg > 0.0) {
    const Eigen::Vector3d center = exact.empty() ? Eigen::Vector3d(Eigen::Vector3d::Zero())
                                                 : Eigen::Vector3d(exact.Bounds().center());
    map = PoseError(map, exact.resolution(), center, spec, rng);
  }

  // Inserted in sorted order, so the set's history is the same every run.
  for (const VoxelKey& key : SortedKeys(map)) result.map.Insert(key);
  summary.result = static_cast<int>(result.map.size());
  return result;
}

VoxelMap ApplyMapModel(const VoxelMap& exact, const MapModelSpec& spec, std::mt19937_64& rng) {
  return ApplyMapModelWithSummary(exact, spec, rng).map;
}

}  // namespace rassl::sim
