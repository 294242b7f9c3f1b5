// Inverse acoustic ray tracing speed: whole paths at order 4 (rays/s), with
// and without edge branches, and the
// DDA traversal alone (voxels stepped/s), in a 7 x 7 x 3 m room voxelized at
// 0.1 m with a box occluder. Inputs are built outside the timed loops.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <random>
#include <vector>

#include "core/localize/inverse_ray_tracer.h"
#include "core/localize/voxel_grid.h"
#include "core/voxel_map.h"

namespace rassl {
namespace {

constexpr double kRes = 0.1;

// The surface voxels of the key box [lo, hi].
void AddBoxSurface(VoxelMap& map, const VoxelKey& lo, const VoxelKey& hi) {
  for (int x = lo.x; x <= hi.x; ++x)
    for (int y = lo.y; y <= hi.y; ++y)
      for (int z = lo.z; z <= hi.z; ++z)
        if (x == lo.x || x == hi.x || y == lo.y || y == hi.y || z == lo.z || z == hi.z)
          map.Insert({x, y, z});
}

// The room (walls, floor, ceiling) and a 1.1 x 1.3 x 1.2 m occluder on the floor.
const VoxelMap& Room() {
  static const VoxelMap map = [] {
    VoxelMap m(kRes);
    AddBoxSurface(m, {0, 0, 0}, {70, 70, 30});
    AddBoxSurface(m, {40, 20, 0}, {51, 33, 12});
    return m;
  }();
  return map;
}

struct Ray {
  Eigen::Vector3d origin, direction;
};

// Seeded rays: from a fixed array position (tracing) or from random free
// points (traversal), in uniformly random directions.
std::vector<Ray> Rays(int count, bool random_origins, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> ux(0.15, 6.95), uz(0.15, 2.95);
  std::vector<Ray> rays;
  while (static_cast<int>(rays.size()) < count) {
    Ray ray{{2.0, 3.5, 1.2}, {normal(rng), normal(rng), normal(rng)}};
    if (random_origins) ray.origin = {ux(rng), ux(rng), uz(rng)};
    if (Room().ContainsPoint(ray.origin) || ray.direction.norm() < 1e-6) continue;
    ray.direction.normalize();
    rays.push_back(ray);
  }
  return rays;
}

// Whole paths at order 4 with up to `state.range(0)` edge branches per ray
// (0: the paper's single path; 3, the default).
void BM_InverseTraceOrder4(benchmark::State& state) {
  InverseTracerOptions options;
  options.max_order = 4;
  options.max_edge_branches = static_cast<int>(state.range(0));
  const InverseRayTracer tracer(Room(), options);
  const std::vector<Ray> rays = Rays(4096, /*random_origins=*/false, 1);
  size_t i = 0;
  int64_t segments = 0, branches = 0;
  for (auto _ : state) {
    const Ray& ray = rays[i++ & 4095];
    const TraceResult r = tracer.TraceWithSummary(ray.origin, ray.direction, 1.0, 4000.0);
    segments += static_cast<int64_t>(r.path.segments.size());
    branches += r.branches;
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations());
  const double n = static_cast<double>(state.iterations());
  state.counters["segments/ray"] = static_cast<double>(segments) / n;
  state.counters["branches/ray"] = static_cast<double>(branches) / n;
}
BENCHMARK(BM_InverseTraceOrder4)->Arg(0)->Arg(3);

void BM_Traversal(benchmark::State& state) {
  const VoxelGrid grid(Room());
  const std::vector<Ray> rays = Rays(4096, /*random_origins=*/true, 2);
  size_t i = 0;
  int64_t steps = 0;
  for (auto _ : state) {
    const Ray& ray = rays[i++ & 4095];
    const std::optional<VoxelHit> hit = grid.FirstOccupied(ray.origin, ray.direction, 50.0);
    // Each DDA step changes one key coordinate by one: the steps taken are the
    // Manhattan distance between the start and hit keys.
    if (hit) {
      const VoxelKey start = grid.KeyOf(ray.origin);
      steps += std::abs(hit->key.x - start.x) + std::abs(hit->key.y - start.y) +
               std::abs(hit->key.z - start.z);
    }
    benchmark::DoNotOptimize(hit);
  }
  state.SetItemsProcessed(steps);
  state.counters["rays/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Traversal);

}  // namespace
}  // namespace rassl
