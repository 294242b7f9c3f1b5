// Tests of the map model: each effect's measured rate matches its configured
// value, the result depends on the seed only, and "ideal" changes nothing.
#include "sim/models/map_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <random>
#include <tuple>
#include <vector>

#include "sim/models/voxelizer.h"
#include "sim/scenario/presets.h"

namespace rassl::sim {
namespace {

std::vector<VoxelKey> Sorted(const VoxelMap& map) {
  std::vector<VoxelKey> keys(map.occupied().begin(), map.occupied().end());
  std::sort(keys.begin(), keys.end(), [](const VoxelKey& p, const VoxelKey& q) {
    return std::tie(p.x, p.y, p.z) < std::tie(q.x, q.y, q.z);
  });
  return keys;
}

int Chebyshev(const VoxelKey& p, const VoxelKey& q) {
  return std::max({std::abs(p.x - q.x), std::abs(p.y - q.y), std::abs(p.z - q.z)});
}

// Voxels 4 apart on a 50 x 50 x 4 lattice (10,000): a jittered voxel's 26
// neighbours never reach another's, so each result voxel has one origin.
VoxelMap SparseLattice() {
  VoxelMap map(0.05);
  for (int x = 0; x < 50; ++x)
    for (int y = 0; y < 50; ++y)
      for (int z = 0; z < 4; ++z) map.Insert({4 * x, 4 * y, 4 * z});
  return map;
}

// A flat wall of 100 x 100 voxels (10,000).
VoxelMap Wall() {
  VoxelMap map(0.05);
  for (int x = 0; x < 100; ++x)
    for (int y = 0; y < 100; ++y) map.Insert({x, y, 0});
  return map;
}

// The classroom's surfaces at 0.1 m, from the voxelizer.
VoxelMap ClassroomMap() {
  TriangleMesh room;
  const Eigen::Vector3d lo(0, 0, 0), hi(7, 7, 3);
  for (int i = 0; i < 8; ++i) {
    room.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                               i & 4 ? hi.z() : lo.z());
  }
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    room.triangles.emplace_back(q[0], q[1], q[2]);
    room.triangles.emplace_back(q[0], q[2], q[3]);
  }
  room.triangle_surfaces.assign(room.triangles.size(), 0);
  room.surface_names = {"wall"};
  return Voxelize(room, 0.1);
}

// 5 standard deviations of a binomial fraction: the tolerance of a rate.
double RateTolerance(double p, int n) { return 5.0 * std::sqrt(p * (1.0 - p) / n); }

TEST(MapModel, MeasuredHoleRateMatchesConfigured) {
  const VoxelMap exact = SparseLattice();
  MapModelSpec spec;
  spec.hole_rate = 0.2;
  std::mt19937_64 rng(1);
  const VoxelMap map = ApplyMapModel(exact, spec, rng);
  const int n = static_cast<int>(exact.size());
  for (const VoxelKey& key : map.occupied()) EXPECT_TRUE(exact.Contains(key));
  EXPECT_NEAR(1.0 - static_cast<double>(map.size()) / n, spec.hole_rate,
              RateTolerance(spec.hole_rate, n));
}

TEST(MapModel, MeasuredJitterRateMatchesConfiguredOverAllNeighbours) {
  const VoxelMap exact = SparseLattice();
  MapModelSpec spec;
  spec.jitter = 0.3;
  std::mt19937_64 rng(2);
  const VoxelMap map = ApplyMapModel(exact, spec, rng);
  const int n = static_cast<int>(exact.size());
  ASSERT_EQ(map.size(), exact.size());  // no two jittered voxels can meet here

  // Each result voxel is its origin or one of its 26 neighbours.
  int moved = 0;
  std::vector<int> offset_counts(27, 0);
  for (const VoxelKey& key : map.occupied()) {
    const VoxelKey origin{4 * static_cast<int>(std::lround(key.x / 4.0)),
                          4 * static_cast<int>(std::lround(key.y / 4.0)),
                          4 * static_cast<int>(std::lround(key.z / 4.0))};
    ASSERT_TRUE(exact.Contains(origin)) << key.x << " " << key.y << " " << key.z;
    ASSERT_LE(Chebyshev(key, origin), 1);
    if (!(key == origin)) {
      ++moved;
      ++offset_counts[(key.x - origin.x + 1) * 9 + (key.y - origin.y + 1) * 3 +
                      (key.z - origin.z + 1)];
    }
  }
  EXPECT_NEAR(static_cast<double>(moved) / n, spec.jitter, RateTolerance(spec.jitter, n));
  // Every neighbour is used, each about moved / 26 times (about 115; the
  // binomial standard deviation is about 10.5: tolerance 5 of those).
  for (int i = 0; i < 27; ++i) {
    if (i == 13) continue;  // the origin itself
    EXPECT_NEAR(offset_counts[i], moved / 26.0, 5.0 * std::sqrt(moved / 26.0)) << "offset " << i;
  }
}

TEST(MapModel, MeasuredOutlierRateMatchesConfiguredNearTheSurface) {
  const VoxelMap exact = Wall();
  MapModelSpec spec;
  spec.outlier_rate = 0.05;
  std::mt19937_64 rng(3);
  const MapModelResult result = ApplyMapModelWithSummary(exact, spec, rng);
  const int n = static_cast<int>(exact.size());
  // Every surface voxel stays; the added ones are strays near it.
  for (const VoxelKey& key : exact.occupied()) EXPECT_TRUE(result.map.Contains(key));
  const int added = static_cast<int>(result.map.size()) - n;
  EXPECT_EQ(added, result.summary.outliers);
  EXPECT_NEAR(static_cast<double>(added) / n, spec.outlier_rate,
              RateTolerance(spec.outlier_rate, n));
  for (const VoxelKey& key : result.map.occupied()) {
    if (exact.Contains(key)) continue;
    // Within reach of the nearest wall voxel (the wall is 0..99 in x, y).
    const VoxelKey nearest{std::clamp(key.x, 0, 99), std::clamp(key.y, 0, 99), 0};
    EXPECT_LE(Chebyshev(key, nearest), kOutlierReachVoxels)
        << key.x << " " << key.y << " " << key.z;
  }
}

TEST(MapModel, MeasuredPoseErrorMatchesConfiguredDeviations) {
  // Probes 1000 voxels (1 m) from the centre along +-x, +-y, +-z at 1 mm.
  // Translation: every probe moves by the offset rounded to the voxel; over
  // 400 seeds x 3 axes the standard deviation of N(0, 2 cm) has a relative
  // standard error of 1/sqrt(2 * 1200) = 2%: tolerance 10%. Rotation by
  // theta about a random axis turns probe e_i by an angle a_i with
  // sum_i a_i^2 = 2 theta^2 (small angles), so sigma^2 = E[sum a_i^2] / 2;
  // theta^2 / sigma^2 is chi-square(1) (relative sd sqrt 2), over 1000 seeds
  // a 4.5% standard error: tolerance 20%.
  VoxelMap exact(0.001);
  for (int i = 0; i < 3; ++i) {
    for (int sign : {-1, 1}) {
      Eigen::Vector3i k = Eigen::Vector3i::Zero();
      k[i] = sign * 1000;
      exact.Insert({k.x(), k.y(), k.z()});
    }
  }
  // The exact map's centre is at (0.5, 0.5, 0.5) mm: the probes' centres
  // are (k + 0.5) mm, symmetric about it.
  const Eigen::Vector3d center = exact.Bounds().center();

  MapModelSpec shift;
  shift.pose_error_position = 0.02;
  double sum_squares = 0.0;
  int samples = 0;
  for (uint64_t seed = 0; seed < 400; ++seed) {
    std::mt19937_64 rng(seed);
    const VoxelMap map = ApplyMapModel(exact, shift, rng);
    ASSERT_EQ(map.size(), exact.size());
    // All probes move by the same key offset: read it from the +x probe's
    // nearest result voxel.
    const Eigen::Vector3d before = exact.CenterOf({1000, 0, 0});
    double best = 1e9;
    Eigen::Vector3d moved = before;
    for (const VoxelKey& key : map.occupied()) {
      const double d = (map.CenterOf(key) - before).norm();
      if (d < best) best = d, moved = map.CenterOf(key);
    }
    for (int i = 0; i < 3; ++i) sum_squares += std::pow(moved[i] - before[i], 2), ++samples;
  }
  EXPECT_NEAR(std::sqrt(sum_squares / samples), shift.pose_error_position,
              0.1 * shift.pose_error_position);

  MapModelSpec turn;
  turn.pose_error_angle_deg = 2.0;
  double sum_angle_squares = 0.0;
  constexpr int kSeeds = 1000;
  for (uint64_t seed = 0; seed < kSeeds; ++seed) {
    std::mt19937_64 rng(seed);
    const VoxelMap map = ApplyMapModel(exact, turn, rng);
    ASSERT_EQ(map.size(), exact.size());
    for (int i = 0; i < 3; ++i) {
      Eigen::Vector3i k = Eigen::Vector3i::Zero();
      k[i] = 1000;
      const Eigen::Vector3d before = exact.CenterOf({k.x(), k.y(), k.z()}) - center;
      double best = 1e9;
      Eigen::Vector3d after = before;
      for (const VoxelKey& key : map.occupied()) {
        const Eigen::Vector3d p = map.CenterOf(key) - center;
        if ((p - before).norm() < best) best = (p - before).norm(), after = p;
      }
      sum_angle_squares += std::pow(std::atan2(before.cross(after).norm(), before.dot(after)), 2);
    }
  }
  const double sigma = turn.pose_error_angle_deg * std::numbers::pi / 180.0;
  EXPECT_NEAR(std::sqrt(sum_angle_squares / kSeeds / 2.0), sigma, 0.2 * sigma);
}

TEST(MapModel, SameSeedSameMapWhateverTheInsertionOrder) {
  // The exact map built in two insertion orders: the same set with a
  // different hash-set history. The model must not depend on it.
  const VoxelMap forward = ClassroomMap();
  std::vector<VoxelKey> keys = Sorted(forward);
  std::reverse(keys.begin(), keys.end());
  VoxelMap backward(forward.resolution());
  for (const VoxelKey& key : keys) backward.Insert(key);

  const MapModelSpec slam = *MapModelPreset("slam");
  std::mt19937_64 rng_a(5), rng_b(5), rng_c(6);
  const std::vector<VoxelKey> a = Sorted(ApplyMapModel(forward, slam, rng_a));
  const std::vector<VoxelKey> b = Sorted(ApplyMapModel(backward, slam, rng_b));
  const std::vector<VoxelKey> c = Sorted(ApplyMapModel(forward, slam, rng_c));
  EXPECT_TRUE(a == b) << a.size() << " vs " << b.size() << " voxels";
  EXPECT_FALSE(a == c) << "another seed gave the same map";
}

TEST(MapModel, SlamPresetRatesShowInTheClassroom) {
  // With the slam preset the summary's counts follow the configured rates
  // (binomial tolerances as above), and the map keeps nearly all voxels.
  const VoxelMap exact = ClassroomMap();
  const MapModelSpec slam = *MapModelPreset("slam");
  std::mt19937_64 rng(7);
  const MapModelResult result = ApplyMapModelWithSummary(exact, slam, rng);
  const int n = static_cast<int>(exact.size());
  const MapModelSummary& s = result.summary;
  EXPECT_EQ(s.surface, n);
  EXPECT_NEAR(static_cast<double>(s.holes) / n, slam.hole_rate, RateTolerance(slam.hole_rate, n));
  EXPECT_NEAR(static_cast<double>(s.jittered) / (n - s.holes), slam.jitter,
              RateTolerance(slam.jitter, n - s.holes));
  EXPECT_NEAR(static_cast<double>(s.outliers) / n, slam.outlier_rate,
              RateTolerance(slam.outlier_rate, n));
  EXPECT_EQ(s.result, static_cast<int>(result.map.size()));
  EXPECT_GT(result.map.size(), 0.9 * n);
}

TEST(MapModel, IdealPresetLeavesTheMapUnchanged) {
  const VoxelMap exact = ClassroomMap();
  const MapModelSpec ideal = *MapModelPreset("ideal");
  std::mt19937_64 rng(8);
  const VoxelMap map = ApplyMapModel(exact, ideal, rng);
  EXPECT_EQ(map.resolution(), exact.resolution());
  EXPECT_TRUE(Sorted(map) == Sorted(exact));
}

}  // namespace
}  // namespace rassl::sim
