// Image sources per frame in the classroom with its obstacle (issue 2,
// section 9): one FindPaths call per iteration at orders 1-4, reporting
// candidates/s, valid paths/s and the time per frame, on one thread.
#include <benchmark/benchmark.h>

#include "sim/image_sources.h"
#include "sim/mesh_builders.h"

namespace rassl::sim {
namespace {

// The 7 x 7 x 3 m classroom, its lectern and the obstacle beside the array.
TriangleMesh Classroom() {
  TriangleMesh room = MakeBox({0, 0, 0}, {7, 7, 3}, kRoomSideNames, Facing::kInward);
  AppendMesh(room, MakeBox({5.0, 5.6, 0.002}, {5.6, 6.1, 1.1}, "lectern", Facing::kOutward));
  AppendMesh(room, MakeBox({2.0, 2.6, 0.002}, {2.2, 4.4, 2.0}, "obstacle", Facing::kOutward));
  return room;
}

void BM_ClassroomImageSources(benchmark::State& state) {
  const int max_order = static_cast<int>(state.range(0));
  const ImageSourceSolver solver(Classroom());
  const Eigen::Vector3d source(1.0, 3.5, 1.3);
  const Eigen::Vector3d receiver(3.0, 3.5, 0.6);
  ImageSourceStats stats;
  int64_t candidates = 0, valid = 0, queries = 0;
  for (auto _ : state) {
    std::vector<SpecularPath> paths = solver.FindPaths(source, receiver, max_order, &stats);
    benchmark::DoNotOptimize(paths.data());
    candidates += stats.candidates;
    valid += stats.valid;
    queries += stats.embree_queries;
  }
  state.SetItemsProcessed(candidates);
  state.counters["candidates/s"] =
      benchmark::Counter(static_cast<double>(candidates), benchmark::Counter::kIsRate);
  state.counters["paths/s"] =
      benchmark::Counter(static_cast<double>(valid), benchmark::Counter::kIsRate);
  state.counters["embree_queries/s"] =
      benchmark::Counter(static_cast<double>(queries), benchmark::Counter::kIsRate);
  state.counters["candidates"] = static_cast<double>(stats.candidates);
  state.counters["paths"] = static_cast<double>(stats.valid);
  state.counters["faces"] = static_cast<double>(solver.faces().size());
}
BENCHMARK(BM_ClassroomImageSources)->DenseRange(1, 4)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace rassl::sim
