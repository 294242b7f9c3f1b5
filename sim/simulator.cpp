// The forward simulation of a scenario (issue 2, "Outputs"): trajectories,
// image-source paths and their energies, the front-end model and the map
// model, composed frame by frame. The geometry lives in sim/acoustics/image_sources;
// this file only assembles it and keeps the physics of a path's energy:
//   E = power * prod_reflections (1 - alpha_s(f)) * exp(-m(f) L) / (4 pi L^2)
// (spherical spreading of a point source, ISO 9613-1 air attenuation).
// A source position that several frames share has its image tree built once
// (ImageSourceSolver::BuildImageTree) and traced for each frame's array
// position; an array position that several frames share while their
// sources move has its own tree, traced for each source position (a path is
// the same both ways: the moving benchmarks); a source and array position
// that several frames share have their paths found once (a still source
// heard by a still array: every frame of the stationary benchmarks), each
// frame making its own records of them (the array may turn in place).
#include "sim/simulator.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "core/check.h"
#include "core/error.h"
#include "core/formats/microphone_array.h"
#include "sim/acoustics/image_sources.h"
#include "sim/mesh/mesh_checks.h"
#include "sim/mesh/mesh_frame.h"
#include "sim/mesh/mesh_loader.h"
#include "sim/models/front_end_model.h"
#include "sim/models/map_model.h"
#include "sim/models/voxelizer.h"
#include "sim/scenario/seed_sequence.h"
#include "sim/scenario/trajectory.h"

namespace rassl::sim {
namespace {

// A source or the array nearer than this to a surface counts as on it.
constexpr double kSurfaceClearance = 0.01;  // m

// RNG streams: frames use their index; the map uses this one.
constexpr uint64_t kMapStream = 0xFFFFFFFFull;

// A source at one position: frames that share it share its image tree.
using TreeKey = std::pair<size_t, std::array<double, 3>>;
using ImageTrees = std::map<TreeKey, ImageTree>;

TreeKey MakeTreeKey(size_t source, const Eigen::Vector3d& p) {
  return {source, {p.x(), p.y(), p.z()}};
}

// An array position: frames that share it while their sources move share
// its image tree.
using ArrayKey = std::array<double, 3>;
using ArrayTrees = std::map<ArrayKey, ImageTree>;

ArrayKey MakeArrayKey(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

// A source at one position heard at one array position: frames that share
// both share their paths (and the candidates tried to find them, counted
// once).
using PathsKey = std::pair<TreeKey, std::array<double, 3>>;
struct FoundPaths {
  std::vector<SpecularPath> paths;
  int64_t candidates = 0;
};
using SharedPaths = std::map<PathsKey, FoundPaths>;

PathsKey MakePathsKey(size_t source, const Eigen::Vector3d& p_source,
                      const Eigen::Vector3d& p_array) {
  return {MakeTreeKey(source, p_source), {p_array.x(), p_array.y(), p_array.z()}};
}

// The values of the keys that `uses` counts at least twice, each computed
// once by compute(key), in parallel.
template <typename Key, typename Value, typename Compute>
std::map<Key, Value> ComputeShared(const std::map<Key, int>& uses, const Compute& compute) {
  std::map<Key, Value> shared;
  std::vector<typename std::map<Key, Value>::iterator> slots;
  for (const auto& [key, count] : uses) {
    if (count >= 2) slots.push_back(shared.emplace(key, Value{}).first);
  }
  tbb::parallel_for(size_t{0}, slots.size(),
                    [&](size_t k) { slots[k]->second = compute(slots[k]->first); });
  return shared;
}

std::mt19937_64 StreamRng(uint64_t seed, uint64_t stream) {
  return SeededEngine({static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32),
                       static_cast<uint32_t>(stream), static_cast<uint32_t>(stream >> 32)});
}

}  // namespace

struct Simulator::Impl {
  Scenario scenario;
  TriangleMesh mesh;                                      // oriented toward the air
  std::vector<std::array<double, 7>> surface_absorption;  // octave bands, per mesh surface
  std::unique_ptr<ImageSourceSolver> solver;
  double speed_of_sound = 343.0;
  int64_t frame_count = 0;

  // Per source, at its frequency: each surface's 1 - alpha and the air's
  // attenuation (1/m), the same for every path of every frame.
  struct SourceLosses {
    std::vector<double> reflected;
    double air = 0.0;
  };
  std::vector<SourceLosses> source_losses;

  void ComputeSourceLosses() {
    for (const SourceSpec& source : scenario.sources) {
      SourceLosses& losses = source_losses.emplace_back();
      for (const auto& bands : surface_absorption) {
        losses.reflected.push_back(1.0 - AbsorptionAt(bands, source.frequency));
      }
      losses.air = AirAttenuation(source.frequency, scenario.air.conditions);
    }
  }

  // Every mesh surface needs an absorption: by name, else the default.
  void AssignMaterials() {
    for (const std::string& surface : mesh.surface_names) {
      const auto bands = FindAbsorption(scenario, surface);
      if (!bands) {
        throw Error(scenario.file.string(), 0,
                    "materials: no absorption for surface \"" + surface + "\" of " +
                        scenario.mesh.string() + " (and no materials.default)");
      }
      surface_absorption.push_back(*bands);
    }
  }

  // The array and every source must be strictly in the air at every frame.
  void CheckPositions() const {
    auto check = [&](const Eigen::Vector3d& p, const std::string& what, double t) {
      if (!IsInAir(mesh, p, kSurfaceClearance)) {
        // A mesh in another frame puts every position outside: say which keys fix it.
        const std::optional<std::string> hint = MeshFrameHint(mesh);
        throw Error(scenario.file.string(), 0,
                    fmt::format("{} at t = {:g} s is at ({:g}, {:g}, {:g}), not strictly inside "
                                "the room's air (outside it, inside an occluder, or within "
                                "{:g} m of a surface){}",
                                what, t, p.x(), p.y(), p.z(), kSurfaceClearance,
                                hint ? "; " + *hint : std::string()));
      }
    };
    for (int64_t i = 0; i < frame_count; ++i) {
      const double t = static_cast<double>(i) / scenario.frame_rate;
      const Eigen::Vector3d array = PoseAt(scenario.array, t).position;
      check(array, "the array", t);
      for (const SourceSpec& source : scenario.sources) {
        const Eigen::Vector3d p = PositionAt(source.trajectory, t);
        check(p, "source \"" + source.name + "\"", t);
        CheckApart(source, p, array, "the array", t);
      }
    }
  }

  // A source on the array (or, with audio, on a microphone) has a direct
  // path of length zero and an infinite energy (a hostile sweep: an abort
  // in the front-end model): at least kSurfaceClearance apart, as from a
  // surface.
  void CheckApart(const SourceSpec& source, const Eigen::Vector3d& p, const Eigen::Vector3d& at,
                  const std::string& what, double t) const {
    if ((p - at).norm() >= kSurfaceClearance) return;
    throw Error(scenario.file.string(), 0,
                fmt::format("source \"{}\" at t = {:g} s is at ({:g}, {:g}, {:g}), within {:g} m "
                            "of {}",
                            source.name, t, p.x(), p.y(), p.z(), kSurfaceClearance, what));
  }

  // One path's truth record: geometry from the solver, physics from here.
  // `points` are the path's, moved in where the frame owns its paths.
  PathTruth MakePathTruth(int source_index, const SourceSpec& source, const SpecularPath& path,
                          std::vector<Eigen::Vector3d> points, const Pose& world_T_array) const {
    PathTruth truth;
    truth.source = source_index;
    truth.order = path.order;
    truth.length = path.length;
    truth.points = std::move(points);
    truth.delay = path.length / speed_of_sound;
    truth.frequency = source.frequency;
    RASSL_CHECK_GE(truth.points.size(), size_t{2});
    const Eigen::Vector3d d_world = (truth.points[1] - truth.points[0]).normalized();
    truth.direction_array = world_T_array.DirectionToArray(d_world);

    // Energy: reflections, air, spreading.
    const SourceLosses& losses = source_losses[static_cast<size_t>(source_index)];
    double energy = source.power;
    truth.surfaces.reserve(path.surfaces.size());
    for (int surface : path.surfaces) {
      truth.surfaces.push_back(mesh.surface_names[surface]);
      energy *= losses.reflected[static_cast<size_t>(surface)];
    }
    if (scenario.air.absorption) energy *= std::exp(-losses.air * path.length);
    energy /= 4.0 * M_PI * path.length * path.length;
    truth.energy = energy;
    return truth;
  }

  // visit(s, t, p_source) for every active source s of every frame (time t).
  template <typename Visit>
  void ForEachActiveSource(const Visit& visit) const {
    for (int64_t i = 0; i < frame_count; ++i) {
      const double t = static_cast<double>(i) / scenario.frame_rate;
      for (size_t s = 0; s < scenario.sources.size(); ++s) {
        if (IsActive(scenario.sources[s].schedule, t)) {
          visit(s, t, PositionAt(scenario.sources[s].trajectory, t));
        }
      }
    }
  }

  // The image trees of every source position that two or more active frames
  // share (a still source, or a source that pauses), built in parallel: such
  // frames trace only the receiver's paths through the stored images.
  ImageTrees BuildSharedTrees() const {
    std::map<TreeKey, int> uses;
    ForEachActiveSource(
        [&](size_t s, double, const Eigen::Vector3d& p) { ++uses[MakeTreeKey(s, p)]; });
    return ComputeShared<TreeKey, ImageTree>(uses, [&](const TreeKey& key) {
      const std::array<double, 3>& p = key.second;
      return solver->BuildImageTree(Eigen::Vector3d(p[0], p[1], p[2]), scenario.max_order);
    });
  }

  // The image trees of every array position that two or more active frames
  // share while their sources move (the source's position has no tree of its
  // own): a path is the same both ways, so each of those frames traces its
  // source's paths through the array's images (ImageSourceSolver::
  // FindPathsToTreeSource) instead of searching the source's.
  ArrayTrees BuildArrayTrees(const ImageTrees& source_trees) const {
    std::map<ArrayKey, int> uses;
    ForEachActiveSource([&](size_t s, double t, const Eigen::Vector3d& p) {
      if (source_trees.count(MakeTreeKey(s, p)) == 0) {
        ++uses[MakeArrayKey(PoseAt(scenario.array, t).position)];
      }
    });
    return ComputeShared<ArrayKey, ImageTree>(uses, [&](const ArrayKey& a) {
      return solver->BuildImageTree(Eigen::Vector3d(a[0], a[1], a[2]), scenario.max_order);
    });
  }

  // One source's paths to one array position, through the source's shared
  // tree if it has one, else through the array's.
  FoundPaths FindPaths(size_t s, const Eigen::Vector3d& p_source, const Eigen::Vector3d& p_array,
                       const ImageTrees& trees, const ArrayTrees& array_trees) const {
    FoundPaths found;
    ImageSourceStats stats;
    const auto tree = trees.find(MakeTreeKey(s, p_source));
    const auto array_tree =
        tree == trees.end() ? array_trees.find(MakeArrayKey(p_array)) : array_trees.end();
    found.paths = tree != trees.end() ? solver->FindPaths(tree->second, p_array, &stats)
                  : array_tree != array_trees.end()
                      ? solver->FindPathsToTreeSource(p_source, array_tree->second, &stats)
                      : solver->FindPaths(p_source, p_array, scenario.max_order, &stats);
    found.candidates = stats.candidates;
    return found;
  }

  // The paths of every (source, source position, array position) that two
  // or more active frames share, found in parallel.
  SharedPaths FindSharedPaths(const ImageTrees& trees, const ArrayTrees& array_trees) const {
    std::map<PathsKey, int> uses;
    ForEachActiveSource([&](size_t s, double t, const Eigen::Vector3d& p) {
      ++uses[MakePathsKey(s, p, PoseAt(scenario.array, t).position)];
    });
    return ComputeShared<PathsKey, FoundPaths>(uses, [&](const PathsKey& key) {
      const auto& [tree_key, a] = key;
      const std::array<double, 3>& p = tree_key.second;
      return FindPaths(tree_key.first, Eigen::Vector3d(p[0], p[1], p[2]),
                       Eigen::Vector3d(a[0], a[1], a[2]), trees, array_trees);
    });
  }

  SimulatedFrame RenderFrame(int64_t index, uint64_t seed, const ImageTrees& trees,
                             const ArrayTrees& array_trees, const SharedPaths& shared,
                             int64_t* candidates) const {
    SimulatedFrame frame;
    const double t = static_cast<double>(index) / scenario.frame_rate;
    const Pose world_T_array = PoseAt(scenario.array, t);
    frame.truth.frame = index;
    frame.truth.time = t;
    frame.truth.world_T_array = world_T_array;

    // Every specular path from every active source.
    for (size_t s = 0; s < scenario.sources.size(); ++s) {
      const SourceSpec& source = scenario.sources[s];
      const bool active = IsActive(source.schedule, t);
      const Eigen::Vector3d p_world = PositionAt(source.trajectory, t);
      frame.truth.sources.push_back({static_cast<int>(s), p_world, active});
      if (!active) continue;
      const auto found = shared.find(MakePathsKey(s, p_world, world_T_array.position));
      FoundPaths own;
      if (found == shared.end()) {
        own = FindPaths(s, p_world, world_T_array.position, trees, array_trees);
        *candidates += own.candidates;
      }
      frame.truth.paths.reserve(frame.truth.paths.size() +
                                (found != shared.end() ? found->second.paths : own.paths).size());
      if (found != shared.end()) {
        for (const SpecularPath& path : found->second.paths) {
          frame.truth.paths.push_back(
              MakePathTruth(static_cast<int>(s), source, path, path.points, world_T_array));
        }
      } else {
        for (SpecularPath& path : own.paths) {
          frame.truth.paths.push_back(MakePathTruth(static_cast<int>(s), source, path,
                                                    std::move(path.points), world_T_array));
        }
      }
    }

    // What the front end makes of them.
    std::mt19937_64 rng = StreamRng(seed, static_cast<uint64_t>(index));
    frame.observation.frame = index;
    frame.observation.time = t;
    frame.observation.world_T_array = world_T_array;
    frame.observation.signals = ApplyFrontEndModel(frame.truth.paths, scenario.front_end, rng);
    return frame;
  }
};

Simulator::Simulator(const Scenario& scenario) : impl_(std::make_unique<Impl>()) {
  impl_->scenario = scenario;
  impl_->mesh = LoadMesh(scenario.mesh, scenario.mesh_frame);
  CheckClosed(impl_->mesh, scenario.mesh.string());
  OrientTowardAir(impl_->mesh);
  // The map's resolution must suit this mesh: refused here, at its line.
  try {
    CheckVoxelizable(impl_->mesh, scenario.map.resolution);
  } catch (const Error& e) {
    throw Error(scenario.file.string(), scenario.map_resolution_line,
                fmt::format("map.resolution = {:g} m does not suit the mesh {}: {}",
                            scenario.map.resolution, scenario.mesh.string(), e.what()));
  }
  impl_->AssignMaterials();
  impl_->ComputeSourceLosses();
  impl_->speed_of_sound = SpeedOfSound(scenario.air);
  // Frames at t = k / frame_rate for every such t < duration.
  impl_->frame_count = std::max<int64_t>(
      1, static_cast<int64_t>(std::ceil(scenario.duration * scenario.frame_rate - 1e-9)));
  impl_->CheckPositions();
  impl_->solver = std::make_unique<ImageSourceSolver>(impl_->mesh);
}

Simulator::~Simulator() = default;

const Scenario& Simulator::scenario() const { return impl_->scenario; }
int64_t Simulator::FrameCount() const { return impl_->frame_count; }
double Simulator::FrameTime(int64_t frame) const {
  return static_cast<double>(frame) / impl_->scenario.frame_rate;
}

std::vector<SimulatedFrame> Simulator::Run(uint64_t seed, SimulationSummary* summary) const {
  const auto start = std::chrono::steady_clock::now();
  const int64_t n = impl_->frame_count;
  std::vector<SimulatedFrame> frames(static_cast<size_t>(n));
  std::vector<int64_t> candidates(static_cast<size_t>(n), 0);

  // Frames are independent: each has its own RNG stream, so the parallel
  // order cannot change a bit of the result.
  const ImageTrees trees = impl_->BuildSharedTrees();
  const ArrayTrees array_trees = impl_->BuildArrayTrees(trees);
  const SharedPaths shared = impl_->FindSharedPaths(trees, array_trees);
  tbb::parallel_for(int64_t{0}, n, [&](int64_t i) {
    frames[static_cast<size_t>(i)] = impl_->RenderFrame(i, seed, trees, array_trees, shared,
                                                        &candidates[static_cast<size_t>(i)]);
  });

  // Summary.
  if (summary != nullptr) {
    *summary = SimulationSummary{};
    summary->frames = n;
    summary->paths_by_order.assign(static_cast<size_t>(impl_->scenario.max_order) + 1, 0);
    for (const auto& [key, found] : shared) summary->candidates += found.candidates;
    for (size_t i = 0; i < frames.size(); ++i) {
      const SimulatedFrame& frame = frames[i];
      summary->candidates += candidates[i];
      summary->signals += static_cast<int64_t>(frame.observation.signals.size());
      if (frame.observation.signals.empty()) ++summary->silent_frames;
      for (const PathTruth& path : frame.truth.paths) {
        ++summary->paths;
        ++summary->paths_by_order[static_cast<size_t>(path.order)];
      }
    }
    summary->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return frames;
}

AudioRecording Simulator::RenderAudio(uint64_t seed) const {
  if (!impl_->scenario.audio) {
    throw Error(impl_->scenario.file.string(), 0, "audio: no [audio] table to render audio from");
  }
  return RenderAudio(seed, *impl_->scenario.audio);
}

AudioRecording Simulator::RenderAudio(uint64_t seed, const AudioSpec& audio) const {
  // Every microphone, like the array centre, strictly in the air at every frame.
  const Scenario& scenario = impl_->scenario;
  const std::vector<Eigen::Vector3d> microphones =
      audio.microphones.empty() ? CubeArray(kDefaultCubeEdge, audio.sample_rate).positions_array
                                : audio.microphones;
  for (int64_t i = 0; i < impl_->frame_count; ++i) {
    const double t = FrameTime(i);
    const Pose world_T_array = PoseAt(scenario.array, t);
    for (size_t m = 0; m < microphones.size(); ++m) {
      const Eigen::Vector3d p = world_T_array.PointToWorld(microphones[m]);
      if (!IsInAir(impl_->mesh, p, kSurfaceClearance)) {
        throw Error(scenario.file.string(), 0,
                    fmt::format("audio: microphone {} at t = {:g} s is at ({:g}, {:g}, {:g}), not "
                                "strictly inside the room's air (outside it, inside an occluder, "
                                "or within {:g} m of a surface)",
                                m, t, p.x(), p.y(), p.z(), kSurfaceClearance));
      }
      for (const SourceSpec& source : scenario.sources) {
        impl_->CheckApart(source, PositionAt(source.trajectory, t), p,
                          fmt::format("audio: microphone {}", m), t);
      }
    }
  }
  Scenario with_audio = scenario;
  with_audio.audio = audio;
  return sim::RenderAudio(with_audio, *impl_->solver, seed);
}

VoxelMap Simulator::RenderMap(uint64_t seed) const {
  const MapModelSpec& spec = impl_->scenario.map;
  std::mt19937_64 rng = StreamRng(seed, kMapStream);
  return ApplyMapModel(Voxelize(impl_->mesh, spec.resolution), spec, rng);
}

}  // namespace rassl::sim
