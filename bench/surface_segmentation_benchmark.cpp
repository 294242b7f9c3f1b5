// Planar segmentation of the classroom with its obstacle
// (scenes/classroom/classroom_obstacle.obj, 7 x 7 x 3 m, a lectern and a
// 0.2 m thick free-standing panel) voxelized at 0.1 m, exactly and through
// the slam map model (with and without its registration error): voxels/s,
// and as counters the surfaces found, the share of voxels in them, the bytes
// the segmentation holds, and the normal error against the mesh (per
// surface, the angle to the normal of the mesh triangle nearest its
// centroid; mean weighted by voxels, and max), beside the error of the
// inverse tracer's local fits on the same voxels. Also SurfaceOf lookups/s,
// the query the inverse tracer makes per hit.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "core/localize/inverse_ray_tracer.h"
#include "core/localize/surface_normals.h"
#include "core/localize/surface_segmentation.h"
#include "core/localize/voxel_grid.h"
#include "sim/mesh/mesh_loader.h"
#include "sim/models/map_model.h"
#include "sim/models/voxelizer.h"
#include "sim/scenario/presets.h"

namespace rassl {
namespace {

constexpr double kResolution = 0.1;
constexpr uint64_t kMapSeed = 1;

const sim::TriangleMesh& Classroom() {
  static const sim::TriangleMesh mesh =
      sim::LoadMesh(RASSL_SOURCE_DIR "/scenes/classroom/classroom_obstacle.obj");
  return mesh;
}

// The classroom's map: 0 exact, 1 through the slam map model (seeded), 2
// the slam model without its registration error (jitter, holes and stray
// voxels only), which separates the segmentation's error from the map's
// rotation.
enum MapKind { kExact = 0, kSlam = 1, kSlamRegistered = 2 };
const char* const kMapNames[] = {"exact", "slam", "slam without pose error"};

VoxelMap ClassroomMap(int kind) {
  const VoxelMap exact = sim::Voxelize(Classroom(), kResolution);
  if (kind == kExact) return exact;
  sim::MapModelSpec spec = *sim::MapModelPreset("slam");
  if (kind == kSlamRegistered) spec.pose_error_position = spec.pose_error_angle_deg = 0.0;
  std::mt19937_64 rng(kMapSeed);
  return sim::ApplyMapModel(exact, spec, rng);
}

// The closest point to p on triangle abc (Ericson, Real-Time Collision
// Detection, 5.1.5, by Voronoi regions).
Eigen::Vector3d ClosestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// The normal of the mesh triangle nearest p.
Eigen::Vector3d NearestTriangleNormal(const Eigen::Vector3d& p, const sim::TriangleMesh& mesh) {
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]],
                          &c = mesh.vertices[t[2]];
    const double d = (ClosestPointOnTriangle(p, a, b, c) - p).norm();
    if (d < best) {
      best = d;
      normal = (b - a).cross(c - a).normalized();
    }
  }
  return normal;
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.dot(b)))) * 180.0 / std::numbers::pi;
}

struct NormalError {
  double mean_deg = 0.0;  // weighted by the surfaces' voxels
  double max_deg = 0.0;
  // The same voxels' normals by the inverse tracer's local fit (adaptive
  // cube of InverseTracerOptions' defaults) against the same triangles.
  double local_mean_deg = 0.0;
  double local_p95_deg = 0.0;
};

// Per surface, the angle between its normal and the normal of the triangle
// nearest its centroid; and per voxel in a surface, the local fit's angle to it.
NormalError MeshNormalError(const VoxelMap& map, const SurfaceSegmentation& seg,
                            const sim::TriangleMesh& mesh) {
  NormalError error;
  double weight = 0.0;
  std::vector<Eigen::Vector3d> truth;
  for (const PlanarSurface& s : seg.surfaces()) {
    truth.push_back(NearestTriangleNormal(s.centroid, mesh));
    const double angle_deg = AngleDeg(truth.back(), s.normal);
    error.mean_deg += angle_deg * s.voxels;
    error.max_deg = std::max(error.max_deg, angle_deg);
    weight += s.voxels;
  }
  if (weight > 0.0) error.mean_deg /= weight;

  // The local fits of the voxels in surfaces.
  const InverseTracerOptions tracer;
  const VoxelGrid grid(map);
  std::vector<double> local;
  for (const VoxelKey& key : map.occupied()) {
    const PlanarSurface* s = seg.SurfaceOf(key);
    if (s == nullptr) continue;
    const auto fit = FitSurfaceAdaptive(grid, key, tracer.normal_half_width, tracer.max_planarity);
    if (fit) local.push_back(AngleDeg(truth[s - seg.surfaces().data()], fit->normal));
  }
  std::sort(local.begin(), local.end());
  for (const double e : local) error.local_mean_deg += e / local.size();
  if (!local.empty()) error.local_p95_deg = local[static_cast<size_t>(0.95 * (local.size() - 1))];
  return error;
}

void BM_SegmentClassroom(benchmark::State& state) {
  const VoxelMap map = ClassroomMap(static_cast<int>(state.range(0)));
  SegmentationSummary summary;
  for (auto _ : state) {
    const SurfaceSegmentation seg = SurfaceSegmentation::Segment(map);
    summary = seg.summary();
    benchmark::DoNotOptimize(summary.surfaces);
  }
  // The counters, from one more run outside the timed loop.
  const SurfaceSegmentation seg = SurfaceSegmentation::Segment(map);
  const NormalError error = MeshNormalError(map, seg, Classroom());
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(map.size()));
  state.counters["voxels/s"] =
      benchmark::Counter(static_cast<double>(map.size()) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
  state.counters["voxels"] = static_cast<double>(map.size());
  state.counters["surfaces"] = summary.surfaces;
  state.counters["in_surfaces"] =
      static_cast<double>(summary.voxels_in_surfaces) / static_cast<double>(map.size());
  state.counters["bytes"] = static_cast<double>(summary.bytes);
  state.counters["normal_err_mean_deg"] = error.mean_deg;
  state.counters["normal_err_max_deg"] = error.max_deg;
  state.counters["local_err_mean_deg"] = error.local_mean_deg;
  state.counters["local_err_p95_deg"] = error.local_p95_deg;
  state.SetLabel(kMapNames[state.range(0)]);
}
BENCHMARK(BM_SegmentClassroom)
    ->Arg(kExact)
    ->Arg(kSlam)
    ->Arg(kSlamRegistered)
    ->Unit(benchmark::kMillisecond);

// SurfaceOf over every occupied voxel of the slam map, in hash order.
void BM_SurfaceOf(benchmark::State& state) {
  const VoxelMap map = ClassroomMap(kSlam);
  const SurfaceSegmentation seg = SurfaceSegmentation::Segment(map);
  const std::vector<VoxelKey> keys(map.occupied().begin(), map.occupied().end());
  for (auto _ : state) {
    int found = 0;
    for (const VoxelKey& key : keys) found += seg.SurfaceOf(key) != nullptr;
    benchmark::DoNotOptimize(found);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(keys.size()));
}
BENCHMARK(BM_SurfaceOf)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace rassl
