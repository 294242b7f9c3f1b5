// Where a frame of `rassl simulate` goes (issue 13, "simulate overhead"), on
// the stationary classroom benchmark (scenes/classroom/stationary.toml, order
// 4, the `paper` front end), one thread: the image sources alone (the frame's
// image tree reused, as Simulator::Run does for a still source), a whole
// simulated frame (image sources, path energies, the front-end model), and
// writing the frame's truth and observation lines as `rassl simulate` does.
// Since a still source heard by a still array has its paths found once for
// all frames, the stationary frames no longer pay for image sources; the
// moving benchmark (scenes/classroom/moving.toml: the source walks, every
// frame's paths are new) measures the same three there.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/formats/observation_io.h"
#include "core/formats/truth_io.h"
#include "sim/image_sources.h"
#include "sim/mesh_loader.h"
#include "sim/scenario.h"
#include "sim/simulator.h"
#include "sim/trajectory.h"

namespace rassl::sim {
namespace {

const std::string kScenario = std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/stationary.toml";
const std::string kMoving = std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/moving.toml";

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
  for (auto _ : state) {
    std::ostringstream out;
    for (const SimulatedFrame& frame : frames) {
      WriteTruthLine(out, frame.truth);
      WriteObservationLine(out, frame.observation);
    }
    benchmark::DoNotOptimize(out.tellp());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(frames.size()));
  state.counters["us/frame"] = benchmark::Counter(
      static_cast<double>(state.iterations() * static_cast<int64_t>(frames.size())),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_StationaryJsonLines)->Unit(benchmark::kMillisecond);

// The moving benchmark: every active frame's image sources from scratch (its
// source moves between frames), then whole frames and their lines; us/frame
// over the same active frames in all three.
void BM_MovingImageSources(benchmark::State& state) {
  const Scenario scenario = LoadScenario(kMoving);
  const ImageSourceSolver solver(LoadMesh(scenario.mesh));
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> frames;
  const int64_t count = static_cast<int64_t>(std::ceil(scenario.duration * scenario.frame_rate));
  for (int64_t k = 0; k < count; ++k) {
    const double t = static_cast<double>(k) / scenario.frame_rate;
    if (!IsActive(scenario.sources[0].schedule, t)) continue;
    frames.emplace_back(PositionAt(scenario.sources[0].trajectory, t),
                        PoseAt(scenario.array, t).position);
  }
  int64_t found = 0;
  for (auto _ : state) {
    for (const auto& [source, array] : frames) {
      std::vector<SpecularPath> paths = solver.FindPaths(source, array, scenario.max_order);
      found += static_cast<int64_t>(paths.size());
      benchmark::DoNotOptimize(paths.data());
    }
  }
  const double runs = static_cast<double>(state.iterations() * frames.size());
  state.counters["paths"] = static_cast<double>(found) / runs;
  state.counters["us/frame"] =
      benchmark::Counter(runs, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_MovingImageSources)->Unit(benchmark::kMillisecond);

// Simulator::Run on one thread; us/frame over the active frames.
void BM_MovingSimulatedFrames(benchmark::State& state) {
  const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  const Simulator simulator(LoadScenario(kMoving));
  int64_t active = 0, paths = 0;
  for (const SimulatedFrame& frame : simulator.Run(1)) {
    active += frame.truth.sources[0].active;
    paths += static_cast<int64_t>(frame.truth.paths.size());
  }
  state.counters["paths"] = static_cast<double>(paths) / static_cast<double>(active);
  for (auto _ : state) {
    std::vector<SimulatedFrame> frames = simulator.Run(1);
    benchmark::DoNotOptimize(frames.data());
  }
  state.counters["us/frame"] =
      benchmark::Counter(static_cast<double>(state.iterations() * active),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_MovingSimulatedFrames)->Unit(benchmark::kMillisecond);

void BM_MovingJsonLines(benchmark::State& state) {
  const Simulator simulator(LoadScenario(kMoving));
  const std::vector<SimulatedFrame> frames = simulator.Run(1);
  int64_t active = 0;
  for (const SimulatedFrame& frame : frames) active += frame.truth.sources[0].active;
  for (auto _ : state) {
    std::ostringstream out;
    for (const SimulatedFrame& frame : frames) {
      WriteTruthLine(out, frame.truth);
      WriteObservationLine(out, frame.observation);
    }
    benchmark::DoNotOptimize(out.tellp());
  }
  state.counters["us/frame"] =
      benchmark::Counter(static_cast<double>(state.iterations() * active),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_MovingJsonLines)->Unit(benchmark::kMillisecond);

// The three of the moving benchmark interleaved in every iteration, so that
// a shared machine's drift (10-20% between runs of the three above) cancels
// in their ratio: ratio = (whole frames + their lines) / image sources, the
// issue's "a frame's total cost <= 1.5x its image-source time".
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
  double image_sources = 0.0, frames = 0.0, lines = 0.0;  // s
  for (auto _ : state) {
    const auto t0 = Clock::now();
    for (const auto& [source, array] : positions) {
      std::vector<SpecularPath> paths = solver.FindPaths(source, array, scenario.max_order);
      benchmark::DoNotOptimize(paths.data());
    }
    const auto t1 = Clock::now();
    const std::vector<SimulatedFrame> run = simulator.Run(1);
    const auto t2 = Clock::now();
    std::ostringstream out;
    for (const SimulatedFrame& frame : run) {
      WriteTruthLine(out, frame.truth);
      WriteObservationLine(out, frame.observation);
    }
    benchmark::DoNotOptimize(out.tellp());
    const auto t3 = Clock::now();
    image_sources += std::chrono::duration<double>(t1 - t0).count();
    frames += std::chrono::duration<double>(t2 - t1).count();
    lines += std::chrono::duration<double>(t3 - t2).count();
  }
  const double per_frame = 1e6 / static_cast<double>(state.iterations() * positions.size());
  state.counters["image_sources_us"] = image_sources * per_frame;
  state.counters["frame_us"] = frames * per_frame;
  state.counters["lines_us"] = lines * per_frame;
  state.counters["ratio"] = (frames + lines) / image_sources;
}
BENCHMARK(BM_MovingFrameCostRatio)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rassl::sim
