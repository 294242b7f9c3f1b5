// Where a frame of `rassl simulate` goes (issue 13, "simulate overhead"), on
// the stationary classroom benchmark (scenes/classroom/stationary.toml, order
// 4, the `paper` front end), one thread: the image sources alone (the frame's
// image tree reused, as Simulator::Run does for a still source), a whole
// simulated frame (image sources, path energies, the front-end model), and
// writing the frame's truth and observation lines as `rassl simulate` does.
// Since a still source heard by a still array has its paths found once for
// all frames, the stationary frames no longer pay for image sources; the
// moving benchmark (scenes/classroom/moving.toml: the source walks, every
// frame's paths are new) measures the same three there, interleaved.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/check.h"
#include "core/formats/observation_io.h"
#include "core/formats/truth_io.h"
#include "sim/acoustics/image_sources.h"
#include "sim/mesh/mesh_loader.h"
#include "sim/scenario/scenario.h"
#include "sim/scenario/trajectory.h"
#include "sim/simulator.h"

namespace rassl::sim {
namespace {

const std::string kScenario = std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/stationary.toml";
const std::string kMoving = std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/moving.toml";

// The frames' truth.jsonl and observations.jsonl lines, as `rassl simulate`
// writes them; their length.
std::streamoff WriteLines(const std::vector<SimulatedFrame>& frames) {
  std::ostringstream out;
  for (const SimulatedFrame& frame : frames) {
    WriteTruthLine(out, frame.truth);
    WriteObservationLine(out, frame.observation);
  }
  return out.tellp();
}

void BM_StationaryImageSources(benchmark::State& state) {
  const Scenario scenario = LoadScenario(kScenario);
  const ImageSourceSolver solver(LoadMesh(scenario.mesh));
  const Eigen::Vector3d source = PositionAt(scenario.sources[0].trajectory, 0.0);
  const Eigen::Vector3d array = PoseAt(scenario.array, 0.0).position;
  const ImageTree tree = solver.BuildImageTree(source, scenario.max_order);
  for (auto _ : state) {
    std::vector<SpecularPath> paths = solver.FindPaths(tree, array);
    benchmark::DoNotOptimize(paths.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_StationaryImageSources)->Unit(benchmark::kMicrosecond);

void BM_StationaryFreshImageSources(benchmark::State& state) {
  const Scenario scenario = LoadScenario(kScenario);
  const ImageSourceSolver solver(LoadMesh(scenario.mesh));
  const Eigen::Vector3d source = PositionAt(scenario.sources[0].trajectory, 0.0);
  const Eigen::Vector3d array = PoseAt(scenario.array, 0.0).position;
  for (auto _ : state) {
    std::vector<SpecularPath> paths = solver.FindPaths(source, array, scenario.max_order);
    benchmark::DoNotOptimize(paths.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_StationaryFreshImageSources)->Unit(benchmark::kMicrosecond);

// Simulator::Run on one thread; items are frames.
void BM_StationarySimulatedFrames(benchmark::State& state) {
  const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  const Simulator simulator(LoadScenario(kScenario));
  for (auto _ : state) {
    std::vector<SimulatedFrame> frames = simulator.Run(1);
    benchmark::DoNotOptimize(frames.data());
  }
  state.SetItemsProcessed(state.iterations() * simulator.FrameCount());
  state.counters["us/frame"] =
      benchmark::Counter(static_cast<double>(state.iterations() * simulator.FrameCount()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_StationarySimulatedFrames)->Unit(benchmark::kMillisecond);

// truth.jsonl and observations.jsonl lines of the simulated frames.
void BM_StationaryJsonLines(benchmark::State& state) {
  const Simulator simulator(LoadScenario(kScenario));
  const std::vector<SimulatedFrame> frames = simulator.Run(1);
  for (auto _ : state) benchmark::DoNotOptimize(WriteLines(frames));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(frames.size()));
  state.counters["us/frame"] = benchmark::Counter(
      static_cast<double>(state.iterations() * static_cast<int64_t>(frames.size())),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_StationaryJsonLines)->Unit(benchmark::kMillisecond);

// The moving benchmark's image sources as Simulator::Run finds them (the
// source moves, the array stands still: the array's image tree built once,
// its cost shared by the active frames, and each frame's paths traced
// through it), whole frames and their lines, the three interleaved in every
// iteration so that a shared machine's drift (10-20% between separate
// benchmarks) cancels in their ratio: (whole frames + their lines) / image
// sources, the issue's "a frame's total cost <= 1.5x its image-source
// time"; the parts in us per active frame, and a fresh search per frame
// (the simulator's way before 2026-12-23) for comparison.
void BM_MovingFrameCostRatio(benchmark::State& state) {
  using Clock = std::chrono::steady_clock;
  const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  const Scenario scenario = LoadScenario(kMoving);
  const Simulator simulator(scenario);
  const ImageSourceSolver solver(LoadMesh(scenario.mesh));
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> positions;
  for (const SimulatedFrame& frame : simulator.Run(1)) {
    if (!frame.truth.sources[0].active) continue;
    positions.emplace_back(frame.truth.sources[0].position, frame.truth.world_T_array.position);
  }
  const Eigen::Vector3d array = positions.front().second;
  for (const auto& [source, a] : positions) RASSL_CHECK(a == array);   // a still array
  double image_sources = 0.0, fresh = 0.0, frames = 0.0, lines = 0.0;  // s
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const ImageTree tree = solver.BuildImageTree(array, scenario.max_order);
    for (const auto& [source, a] : positions) {
      std::vector<SpecularPath> paths = solver.FindPathsToTreeSource(source, tree);
      benchmark::DoNotOptimize(paths.data());
    }
    const auto t1 = Clock::now();
    const std::vector<SimulatedFrame> run = simulator.Run(1);
    const auto t2 = Clock::now();
    benchmark::DoNotOptimize(WriteLines(run));
    const auto t3 = Clock::now();
    for (const auto& [source, a] : positions) {
      std::vector<SpecularPath> paths = solver.FindPaths(source, a, scenario.max_order);
      benchmark::DoNotOptimize(paths.data());
    }
    const auto t4 = Clock::now();
    image_sources += std::chrono::duration<double>(t1 - t0).count();
    frames += std::chrono::duration<double>(t2 - t1).count();
    lines += std::chrono::duration<double>(t3 - t2).count();
    fresh += std::chrono::duration<double>(t4 - t3).count();
  }
  const double per_frame = 1e6 / static_cast<double>(state.iterations() * positions.size());
  state.counters["image_sources_us"] = image_sources * per_frame;
  state.counters["fresh_search_us"] = fresh * per_frame;
  state.counters["frame_us"] = frames * per_frame;
  state.counters["lines_us"] = lines * per_frame;
  state.counters["ratio"] = (frames + lines) / image_sources;
}
BENCHMARK(BM_MovingFrameCostRatio)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rassl::sim
