// Image sources per frame on issue 13's rooms, one thread: the shoebox, the L
// room, a room with a box obstacle, the L room at order 6, walls of 10k
// coplanar triangles, 972 and 10k tiles with their own materials, 20 boxes at
// order 4 and 100 boxes at order 3. Each room runs with the exhaustive search
// (the reference, "before"), the beam-pruned one with exact visibility (the
// default, "after") and the beam-pruned one with Embree's, reporting the
// time per frame, candidates per second and the path count; setup (merging
// faces, indexing them, building Embree) is outside the timed loop and
// reported as its own benchmark.
#include <benchmark/benchmark.h>

#include <chrono>
#include <functional>
#include <random>

#include "sim/acoustics/image_sources.h"
#include "sim/mesh/mesh_builders.h"
#include "tests/sim/image_source_rooms.h"

namespace rassl::sim {
namespace {

struct Row {
  const char* name;
  std::function<TriangleMesh()> room;
  int order;
};

const Row kRows[] = {
    {"shoebox", test_rooms::Shoebox, 4},
    {"l_room", test_rooms::LRoom, 4},
    {"box_obstacle", test_rooms::RoomWithBox, 4},
    {"l_room_order6", test_rooms::LRoom, 6},
    {"tiled_10k_one_surface",
     [] {
       return test_rooms::TiledBox({0, 0, 0}, {7, 7, 3}, 29, false);
     },
     4},
    {"tiles_972_own_surfaces",
     [] {
       return test_rooms::TiledBox({0, 0, 0}, {7, 7, 3}, 9, true);
     },
     3},
    {"tiles_10k_own_surfaces",
     [] {
       return test_rooms::TiledBox({0, 0, 0}, {7, 7, 3}, 29, true);
     },
     3},
    {"boxes_20_order4", [] { return test_rooms::FurnishedRoom(20, 7); }, 4},
    {"boxes_100_order3", [] { return test_rooms::FurnishedRoom(100, 7); }, 3},
    // About 100k triangles: walls of 6 x 91^2 x 2 tiles and 100 boxes.
    {"furnished_100k_order3", [] { return test_rooms::FurnishedRoom(100, 7, 91); }, 3},
};

// The searches compared: 0 the default (beam, exact visibility), 1 the
// exhaustive reference with Embree for every leg ("before"), 2 the beam with
// Embree for every leg (the default until 2026-12-23).
enum Search { kDefault = 0, kReference = 1, kBeamEmbree = 2 };

ImageSourceOptions Options(int search) {
  ImageSourceOptions options;
  options.search = search == kReference ? ImageSearch::kExhaustive : ImageSearch::kBeam;
  options.exact_visibility = search == kDefault;
  return options;
}

const char* SearchName(int search) {
  return search == kDefault ? " beam" : search == kReference ? " exhaustive" : " beam, Embree";
}

// A fixed source and receiver in the room's air (seeded).
std::pair<Eigen::Vector3d, Eigen::Vector3d> Endpoints(const TriangleMesh& room) {
  std::mt19937_64 rng(13);
  const Eigen::Vector3d source = test_rooms::RandomAirPoint(room, rng, 0.3);
  const Eigen::Vector3d receiver = test_rooms::RandomAirPoint(room, rng, 0.3);
  return {source, receiver};
}

// range(0): row; range(1): the search (Search).
void BM_ImageSourcesPerFrame(benchmark::State& state) {
  const Row& row = kRows[state.range(0)];
  const int search = static_cast<int>(state.range(1));
  const TriangleMesh room = row.room();
  const ImageSourceSolver solver(room, Options(search));
  const auto [source, receiver] = Endpoints(room);
  state.SetLabel(std::string(row.name) + SearchName(search));
  ImageSourceStats stats;
  int64_t candidates = 0;
  for (auto _ : state) {
    std::vector<SpecularPath> paths = solver.FindPaths(source, receiver, row.order, &stats);
    benchmark::DoNotOptimize(paths.data());
    candidates += stats.candidates;
  }
  state.counters["candidates/s"] =
      benchmark::Counter(static_cast<double>(candidates), benchmark::Counter::kIsRate);
  state.counters["candidates"] = static_cast<double>(stats.candidates);
  state.counters["paths"] = static_cast<double>(stats.valid);
  state.counters["embree_queries"] = static_cast<double>(stats.embree_queries);
  state.counters["faces"] = static_cast<double>(solver.faces().size());
  state.counters["triangles"] = static_cast<double>(room.triangles.size());
}

// Rows 0-9 with each search; the exhaustive 10k-tile row at order 3 takes
// minutes per frame and is left out.
void Rows(benchmark::internal::Benchmark* b) {
  for (int search : {kDefault, kReference, kBeamEmbree}) {
    for (int row = 0; row < static_cast<int>(std::size(kRows)); ++row) {
      if (search == kReference && row == 6) continue;
      b->Args({row, search});
    }
  }
}
BENCHMARK(BM_ImageSourcesPerFrame)->Apply(Rows)->Unit(benchmark::kMillisecond)->MinTime(0.2);

// A frame whose source stood still: the image tree built once (outside the
// loop), only the receiver's paths traced (`rassl simulate` does this for
// every source position that frames share).
void BM_ImageSourcesReusedTree(benchmark::State& state) {
  const Row& row = kRows[state.range(0)];
  const TriangleMesh room = row.room();
  const ImageSourceSolver solver(room);
  const auto [source, receiver] = Endpoints(room);
  const ImageTree tree = solver.BuildImageTree(source, row.order);
  state.SetLabel(std::string(row.name) + " beam, tree reused");
  ImageSourceStats stats;
  int64_t candidates = 0;
  for (auto _ : state) {
    std::vector<SpecularPath> paths = solver.FindPaths(tree, receiver, &stats);
    benchmark::DoNotOptimize(paths.data());
    candidates += stats.candidates;
  }
  state.counters["candidates/s"] =
      benchmark::Counter(static_cast<double>(candidates), benchmark::Counter::kIsRate);
  state.counters["candidates"] = static_cast<double>(stats.candidates);
  state.counters["paths"] = static_cast<double>(stats.valid);
}
BENCHMARK(BM_ImageSourcesReusedTree)->DenseRange(0, 9)->Unit(benchmark::kMillisecond)->MinTime(0.2);

// A frame whose array stood still while its source moved: the tree built
// at the receiver once (outside the loop), the source's paths traced along
// the sequences it allows (ImageSourceSolver::FindPathsToTreeSource, as
// `rassl simulate` does for every array position that frames share).
void BM_ImageSourcesArrayTree(benchmark::State& state) {
  const Row& row = kRows[state.range(0)];
  const TriangleMesh room = row.room();
  const ImageSourceSolver solver(room);
  const auto [source, receiver] = Endpoints(room);
  const ImageTree tree = solver.BuildImageTree(receiver, row.order);
  state.SetLabel(std::string(row.name) + " beam, the receiver's tree");
  ImageSourceStats stats;
  for (auto _ : state) {
    std::vector<SpecularPath> paths = solver.FindPathsToTreeSource(source, tree, &stats);
    benchmark::DoNotOptimize(paths.data());
  }
  state.counters["traced"] = static_cast<double>(stats.traced);
  state.counters["paths"] = static_cast<double>(stats.valid);
}
BENCHMARK(BM_ImageSourcesArrayTree)->DenseRange(0, 9)->Unit(benchmark::kMillisecond)->MinTime(0.2);

// What a frame's result costs by itself: a copy of the paths the default
// search returns (allocating each path's three vectors) and its destruction,
// the least any search returning std::vector<SpecularPath> pays per frame.
void BM_PathRecordsCopy(benchmark::State& state) {
  const Row& row = kRows[state.range(0)];
  const TriangleMesh room = row.room();
  const ImageSourceSolver solver(room);
  const auto [source, receiver] = Endpoints(room);
  const std::vector<SpecularPath> found = solver.FindPaths(source, receiver, row.order);
  state.SetLabel(std::string(row.name) + " result copied");
  for (auto _ : state) {
    std::vector<SpecularPath> paths = found;
    benchmark::DoNotOptimize(paths.data());
  }
  state.counters["paths"] = static_cast<double>(found.size());
}
BENCHMARK(BM_PathRecordsCopy)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->MinTime(0.2);

// The 7 x 7 x 3 m classroom, its lectern and the obstacle beside the array
// (issue 2, section 9; README's speed table): orders 1-4, range(1) as above.
TriangleMesh Classroom() {
  TriangleMesh room = MakeBox({0, 0, 0}, {7, 7, 3}, kRoomSideNames, Facing::kInward);
  AppendMesh(room, MakeBox({5.0, 5.6, 0.002}, {5.6, 6.1, 1.1}, "lectern", Facing::kOutward));
  AppendMesh(room, MakeBox({2.0, 2.6, 0.002}, {2.2, 4.4, 2.0}, "obstacle", Facing::kOutward));
  return room;
}

void BM_ClassroomImageSources(benchmark::State& state) {
  const int max_order = static_cast<int>(state.range(0));
  const int search = static_cast<int>(state.range(1));
  const ImageSourceSolver solver(Classroom(), Options(search));
  const Eigen::Vector3d source(1.0, 3.5, 1.3);
  const Eigen::Vector3d receiver(3.0, 3.5, 0.6);
  state.SetLabel(SearchName(search) + 1);
  ImageSourceStats stats;
  int64_t candidates = 0;
  for (auto _ : state) {
    std::vector<SpecularPath> paths = solver.FindPaths(source, receiver, max_order, &stats);
    benchmark::DoNotOptimize(paths.data());
    candidates += stats.candidates;
  }
  state.counters["candidates/s"] =
      benchmark::Counter(static_cast<double>(candidates), benchmark::Counter::kIsRate);
  state.counters["candidates"] = static_cast<double>(stats.candidates);
  state.counters["paths"] = static_cast<double>(stats.valid);
  state.counters["faces"] = static_cast<double>(solver.faces().size());
}
BENCHMARK(BM_ClassroomImageSources)
    ->ArgsProduct({{1, 2, 3, 4}, {kDefault, kReference, kBeamEmbree}})
    ->Unit(benchmark::kMicrosecond);

// The solver's setup per room (faces, face indices, Embree).
void BM_ImageSourcesSetup(benchmark::State& state) {
  const Row& row = kRows[state.range(0)];
  const TriangleMesh room = row.room();
  state.SetLabel(row.name);
  for (auto _ : state) {
    const ImageSourceSolver solver(room);
    benchmark::DoNotOptimize(&solver);
  }
}
BENCHMARK(BM_ImageSourcesSetup)->DenseRange(4, 9)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rassl::sim
