// Voxelization of the classroom (7 x 7 x 3 m with its lectern and the
// obstacle of the moving-source scenario) at 5 and 10 cm: triangles/s and
// occupied voxels/s. Also the slam map model on the resulting map.
#include <benchmark/benchmark.h>

#include <random>

#include "sim/map_model.h"
#include "sim/presets.h"
#include "sim/voxelizer.h"

namespace rassl::sim {
namespace {

// A closed axis-aligned box of 12 triangles, appended to the mesh.
void AddBox(TriangleMesh& mesh, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const int base = static_cast<int>(mesh.vertices.size());
  for (int i = 0; i < 8; ++i) {
    mesh.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                               i & 4 ? hi.z() : lo.z());
  }
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    mesh.triangles.emplace_back(base + q[0], base + q[1], base + q[2]);
    mesh.triangles.emplace_back(base + q[0], base + q[2], base + q[3]);
    mesh.triangle_surfaces.push_back(0);
    mesh.triangle_surfaces.push_back(0);
  }
}

// The classroom: room, lectern and obstacle (36 triangles).
TriangleMesh Classroom() {
  TriangleMesh mesh;
  mesh.surface_names = {"surface"};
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
