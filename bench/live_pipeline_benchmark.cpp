// The live pipeline's own latency (issue 14: <= 10 ms median beyond the
// localizer's time): the real `rassl` program on pipes, fed one frame at a
// time, each answer awaited before the next frame is sent, as a robot's
// front end would. Per frame, the wall time from writing the input to reading
// the estimate, minus the estimate's latency_ms (the localizer's own time),
// is the pipeline's overhead: parsing, writing, flushing, the pipes and, for
// the ODAS chain, the import and a second process.
//   BM_LocalizeStream:  observation line -> localize --observations - --out -
//   BM_OdasPipeline:    the closing hop -> import-odas - | localize ... -
// Counters: the median and 90th percentile of the overhead, ms.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "core/formats/estimate_io.h"
#include "core/formats/observation_io.h"
#include "core/formats/octomap_io.h"
#include "tests/core/localize/shoebox_paths.h"
#include "tests/tools/cli_test_support.h"
#include "tests/tools/live_process.h"

namespace rassl {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const Eigen::Vector3d kRoom(7.0, 7.0, 3.0);
const Eigen::Vector3d kArray(2.0, 3.0, 1.2);
const Eigen::Vector3d kSource(5.0, 4.5, 1.5);

std::vector<Eigen::Vector3d> Directions() {
  std::vector<Eigen::Vector3d> d;
  for (const auto& image : testing::ShoeboxImages(kRoom, kSource, 1)) {
    d.push_back((image.position - kArray).normalized());
  }
  return d;
}

double LatencyMs(const std::string& line) {
  std::istringstream in(line + "\n");
  EstimateReader reader(in, "stdout");
  const auto e = reader.Next();
  return e ? e->latency_ms : 0.0;
}

void Report(benchmark::State& state, std::vector<double> overhead) {
  if (overhead.empty()) return;
  std::sort(overhead.begin(), overhead.end());
  state.counters["median_overhead_ms"] = overhead[overhead.size() / 2];
  state.counters["p90_overhead_ms"] = overhead[overhead.size() * 9 / 10];
  state.counters["frames"] = static_cast<double>(overhead.size());
}

fs::path MapFile() {
  static const fs::path dir = testing::MakeTempDir("live-bench");
  const fs::path map = dir / "map.bt";
  if (!fs::exists(map)) WriteOccupancyMap(testing::ShoeboxWallMap(kRoom, 0.1), map);
  return map;
}

void BM_LocalizeStream(benchmark::State& state) {
  testing::LiveProcess rassl(
      RASSL_BINARY, {"localize", "--map", MapFile().string(), "--observations", "-", "--out", "-"},
      "/dev/null");
  const auto directions = Directions();
  std::vector<double> overhead;
  int64_t frame = 0;
  for (auto _ : state) {
    Observation o;
    o.frame = frame;
    o.time = 0.25 * static_cast<double>(frame);
    o.world_T_array.position = kArray;
    for (const auto& d : directions) o.signals.push_back({d, 1.0, 1000.0});
    std::ostringstream line;
    WriteObservationLine(line, o);
    const auto start = Clock::now();
    if (!rassl.Write(line.str())) state.SkipWithError("write failed");
    const auto answer = rassl.ReadLine(std::chrono::seconds(30));
    const double wall = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    if (!answer) state.SkipWithError("no estimate");
    overhead.push_back(wall - LatencyMs(*answer));
    ++frame;
  }
  Report(state, overhead);
}
BENCHMARK(BM_LocalizeStream)->Iterations(200)->Unit(benchmark::kMillisecond);

std::string Hop(uint64_t stamp, const Eigen::Vector3d& d) {
  char text[300];
  std::snprintf(text, sizeof text,
                "{\n    \"timeStamp\": %llu,\n    \"src\": [\n        { \"x\": %1.3f, \"y\": "
                "%1.3f, \"z\": %1.3f, \"E\": 0.500 }\n    ]\n}\n",
                static_cast<unsigned long long>(stamp), d.x(), d.y(), d.z());
  return text;
}

void BM_OdasPipeline(benchmark::State& state) {
  const std::string pipeline = std::string("'") + RASSL_BINARY +
                               "' import-odas - --position 2 3 1.2 --max-signals 8 --out - | '" +
                               RASSL_BINARY + "' localize --map '" + MapFile().string() +
                               "' --observations - --out -";
  testing::LiveProcess shell("/bin/sh", {"-c", pipeline}, "/dev/null");
  const auto directions = Directions();
  std::vector<double> overhead;
  uint64_t stamp = 1;
  int frame = 0;
  auto frame_of = [](uint64_t k) {
    return static_cast<int>(std::floor(((k - 1) * 128.0 + 128.0) / 16000.0 * 4.0));
  };
  for (auto _ : state) {
    // All of this frame's hops but the first of the next, which closes it.
    while (frame_of(stamp) == frame) {
      shell.Write(Hop(stamp, directions[stamp % directions.size()]));
      ++stamp;
    }
    const auto start = Clock::now();
    if (!shell.Write(Hop(stamp, directions[stamp % directions.size()]))) {
      state.SkipWithError("write failed");
    }
    ++stamp;
    const auto answer = shell.ReadLine(std::chrono::seconds(30));
    const double wall = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    if (!answer) state.SkipWithError("no estimate");
    overhead.push_back(wall - LatencyMs(*answer));
    ++frame;
  }
  Report(state, overhead);
}
BENCHMARK(BM_OdasPipeline)->Iterations(100)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rassl
