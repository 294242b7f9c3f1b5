// How well the inverse tracer's paths reach their source (issue 9, item 1):
// every true specular path of the shipped scenes (exact directions, from the
// simulator's truth) traced back through the `slam` map with as many
// reflections as it has, with the segmented surfaces' planes and with the local
// SVD fit alone; printed per order, the share of traced paths that pass within
// 0.3 m of the source and their median miss. Not a speed benchmark: it prints
// a table and times one tracer construction per map (the segmentation's cost).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <map>
#include <vector>

#include "core/localize/inverse_ray_tracer.h"
#include "sim/scenario/scenario.h"
#include "sim/simulator.h"

namespace rassl {
namespace {

constexpr double kNearSource = 0.3;  // m, the threshold
constexpr int kMaxOrder = 4;
const char* const kScenes[] = {"scenes/classroom/stationary.toml", "scenes/classroom/hidden.toml",
                               "scenes/classroom/moving.toml", "scenes/l_room/around_corner.toml",
                               "scenes/hidden/behind_partition.toml"};

// The closest approach of a traced path to a point.
double Miss(const RayPath& path, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const RaySegment& s : path.segments) {
    const double t = std::clamp((p - s.origin).dot(s.direction), 0.0, s.length);
    best = std::min(best, (s.origin + t * s.direction - p).norm());
  }
  return best;
}

struct Tally {
  int paths = 0, near = 0, trapped = 0;
  std::vector<double> misses;
};

// Per order: the paths of every 4th frame of every scene, seed 1 of each.
std::map<int, Tally> Measure(bool planar_surfaces) {
  std::map<int, Tally> by_order;
  for (const char* file : kScenes) {
    const sim::Scenario scenario = sim::LoadScenario(std::string(RASSL_SOURCE_DIR) + "/" + file);
    const sim::Simulator simulator(scenario);
    const uint64_t seed = scenario.seed;
    const VoxelMap map = simulator.RenderMap(seed);
    const std::vector<sim::SimulatedFrame> frames = simulator.Run(seed);
    for (int order = 0; order <= kMaxOrder; ++order) {
      InverseTracerOptions options;
      options.max_order = order;
      options.planar_surfaces = planar_surfaces;
      // The ray itself: edge branches hedge a direction's error, and these
      // directions are exact.
      options.max_edge_branches = 0;
      const InverseRayTracer tracer(map, options);
      Tally& tally = by_order[order];
      for (size_t f = 0; f < frames.size(); f += 4) {
        const TruthFrame& truth = frames[f].truth;
        for (const PathTruth& path : truth.paths) {
          if (path.order != order) continue;
          const Eigen::Vector3d d = truth.world_T_array.DirectionToWorld(path.direction_array);
          const TraceResult traced =
              tracer.TraceWithSummary(truth.world_T_array.position, d, 1.0, path.frequency);
          const double miss = Miss(traced.path, path.points.back());
          tally.trapped += traced.stop == TraceStop::kTrapped;
          ++tally.paths;
          tally.near += miss <= kNearSource;
          tally.misses.push_back(miss);
        }
      }
    }
  }
  return by_order;
}

void PrintTable() {
  const std::map<int, Tally> surfaces = Measure(true), local = Measure(false);
  std::printf("\nExact directions on the slam map (%zu scenes, seed 1, every 4th frame)\n",
              std::size(kScenes));
  std::printf(
      "order  paths   within 0.3 m: planes / local fit   median miss: planes / local   "
      "trapped at a corner: planes / local\n");
  for (const auto& [order, a] : surfaces) {
    const Tally& b = local.at(order);
    auto median = [](std::vector<double> v) {
      if (v.empty()) return 0.0;
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      return v[v.size() / 2];
    };
    std::printf("%5d %6d   %15.1f%% / %5.1f%%   %14.3f m / %.3f m   %18.1f%% / %.1f%%\n", order,
                a.paths, 100.0 * a.near / std::max(1, a.paths),
                100.0 * b.near / std::max(1, b.paths), median(a.misses), median(b.misses),
                100.0 * a.trapped / std::max(1, a.paths), 100.0 * b.trapped / std::max(1, b.paths));
  }
  std::printf("\n");
}

// The tracer's construction on the classroom's slam map: the segmentation.
void BM_TracerWithSurfaces(benchmark::State& state) {
  const sim::Scenario scenario =
      sim::LoadScenario(std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/hidden.toml");
  const VoxelMap map = sim::Simulator(scenario).RenderMap(scenario.seed);
  InverseTracerOptions options;
  options.planar_surfaces = state.range(0) != 0;
  for (auto _ : state) {
    InverseRayTracer tracer(map, options);
    benchmark::DoNotOptimize(tracer);
  }
  state.counters["voxels"] = static_cast<double>(map.size());
}
BENCHMARK(BM_TracerWithSurfaces)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rassl

int main(int argc, char** argv) {
  rassl::PrintTable();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
