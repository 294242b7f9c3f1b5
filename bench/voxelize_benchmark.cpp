// Voxelization of the classroom (7 x 7 x 3 m with its lectern and the
// obstacle of the moving-source scenario) at 5 and 10 cm: triangles/s and
// occupied voxels/s. Also the slam map model on the resulting map.
#include <benchmark/benchmark.h>

#include <random>

#include "sim/mesh/mesh_builders.h"
#include "sim/models/map_model.h"
#include "sim/models/voxelizer.h"
#include "sim/scenario/presets.h"

namespace rassl::sim {
namespace {

// A closed axis-aligned box of 12 triangles, appended to the mesh.
void AddBox(TriangleMesh& mesh, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  AppendMesh(mesh, MakeBox(lo, hi, "surface", Facing::kInward));
}

// The classroom: room, lectern and obstacle (36 triangles).
TriangleMesh Classroom() {
  TriangleMesh mesh;
  AddBox(mesh, {0, 0, 0}, {7, 7, 3});
  AddBox(mesh, {5.0, 5.6, 0.002}, {5.6, 6.1, 1.1});
  AddBox(mesh, {2.0, 2.6, 0.002}, {2.2, 4.4, 2.0});
  return mesh;
}

// Argument: the resolution in mm.
void BM_VoxelizeClassroom(benchmark::State& state) {
  const TriangleMesh mesh = Classroom();
  const double resolution = static_cast<double>(state.range(0)) / 1000.0;
  size_t voxels = 0;
  for (auto _ : state) {
    const VoxelMap map = Voxelize(mesh, resolution);
    voxels = map.size();
    benchmark::DoNotOptimize(voxels);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(mesh.triangles.size()));
  state.counters["voxels"] = static_cast<double>(voxels);
  state.counters["voxels/s"] =
      benchmark::Counter(static_cast<double>(voxels) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_VoxelizeClassroom)->Arg(50)->Arg(100)->Unit(benchmark::kMillisecond);

// The slam map model on the classroom's exact map; items are surface voxels.
void BM_SlamMapModelClassroom(benchmark::State& state) {
  const double resolution = static_cast<double>(state.range(0)) / 1000.0;
  const VoxelMap exact = Voxelize(Classroom(), resolution);
  const MapModelSpec spec = *MapModelPreset("slam");
  std::mt19937_64 rng(1);
  for (auto _ : state) {
    const VoxelMap map = ApplyMapModel(exact, spec, rng);
    benchmark::DoNotOptimize(map.size());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(exact.size()));
}
BENCHMARK(BM_SlamMapModelClassroom)->Arg(50)->Arg(100)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rassl::sim
