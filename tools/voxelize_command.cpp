// `rassl voxelize MESH --resolution R --out MAP.bt [--seed N]` plus the map
// model's options: the mesh surfaces as occupied voxels, optionally degraded
// like a SLAM-built map, written as an OctoMap .bt file.
#include <CLI/CLI.hpp>
#include <charconv>
#include <cinttypes>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <random>
#include <string>

#include "core/error.h"
#include "core/formats/atomic_file.h"
#include "core/formats/octomap_io.h"
#include "sim/mesh/mesh_loader.h"
#include "sim/models/map_model.h"
#include "sim/models/voxelizer.h"
#include "sim/scenario/presets.h"
#include "tools/command.h"
#include "tools/option_checks.h"

namespace rassl::tools {
namespace {

struct VoxelizeOptions {
  std::filesystem::path mesh;
  std::filesystem::path out;
  double resolution = 0.0;
  uint64_t seed = 1;
  std::string preset = "ideal";
  std::string up = "z";     // the mesh's up axis
  double unit_scale = 1.0;  // metres per mesh unit
  sim::MapModelSpec model;  // the explicit options; each overrides the preset
  CLI::Option* jitter = nullptr;
  CLI::Option* hole_rate = nullptr;
  CLI::Option* outlier_rate = nullptr;
  CLI::Option* pose_error_position = nullptr;
  CLI::Option* pose_error_angle_deg = nullptr;
};

// The map model: the preset, with each option given on the command line
// taking its place.
sim::MapModelSpec ModelSpec(const VoxelizeOptions& o) {
  sim::MapModelSpec spec = *sim::MapModelPreset(o.preset);
  spec.resolution = o.resolution;
  if (o.jitter->count() > 0) spec.jitter = o.model.jitter;
  if (o.hole_rate->count() > 0) spec.hole_rate = o.model.hole_rate;
  if (o.outlier_rate->count() > 0) spec.outlier_rate = o.model.outlier_rate;
  if (o.pose_error_position->count() > 0) spec.pose_error_position = o.model.pose_error_position;
  if (o.pose_error_angle_deg->count() > 0) spec.pose_error_angle_deg = o.model.pose_error_angle_deg;
  return spec;
}

int RunVoxelize(const VoxelizeOptions& o) {
  // Load, voxelize exactly, then degrade with the map model.
  std::vector<std::filesystem::path> inputs = {o.mesh};
  for (const auto& file : sim::MeshCompanionFiles(o.mesh)) inputs.push_back(file);
  CheckOutputFile(o.out, inputs);
  const sim::TriangleMesh mesh = sim::LoadMesh(o.mesh, sim::MeshFrame{o.up[0], o.unit_scale});
  const VoxelMap exact = sim::Voxelize(mesh, o.resolution);
  std::mt19937_64 rng(o.seed);
  const VoxelMap map = sim::ApplyMapModel(exact, ModelSpec(o), rng);
  if (map.empty()) {
    throw Error(o.mesh.string(), 0,
                "the map model left no occupied voxel (hole rate 1?); nothing to write");
  }
  WriteOccupancyMap(map, o.out);

  // One line: what was written.
  const Eigen::AlignedBox3d bounds = map.Bounds();
  std::printf(
      "voxelize: wrote %zu voxels of %g m to %s, bounds [%.3f, %.3f, %.3f] .. [%.3f, %.3f, %.3f] "
      "m\n",
      map.size(), map.resolution(), o.out.string().c_str(), bounds.min().x(), bounds.min().y(),
      bounds.min().z(), bounds.max().x(), bounds.max().y(), bounds.max().z());
  return 0;
}

}  // namespace

Command AddVoxelizeCommand(CLI::App& parent) {
  auto options = std::make_shared<VoxelizeOptions>();
  VoxelizeOptions& o = *options;
  CLI::App* app = parent.add_subcommand(
      "voxelize",
      "Turn a room mesh into an OctoMap occupancy map of its surfaces (every voxel a triangle "
      "overlaps is occupied), optionally degraded like a SLAM-built map.");

  // Input, output, grid and seed.
  app->add_option(
         "MESH", o.mesh,
         "room mesh, any format assimp reads (z-up metres unless --mesh-up, --mesh-unit-scale)")
      ->required();
  app->add_option("--out", o.out, "output map, OctoMap binary (.bt)")->check(kNonEmpty)->required();
  app->add_option("--resolution", o.resolution, "voxel edge length, m, in [0.001, 10]")
      ->required()
      ->check(FiniteIn(kMinMapResolution, kMaxMapResolution, false, "--resolution",
                       "a voxel edge in [0.001, 10] m"));
  app->add_option("--mesh-up", o.up, "the mesh's up axis (x, y as in glTF and most scans, z)")
      ->capture_default_str()
      ->check(CLI::IsMember({"x", "y", "z"}));
  app->add_option("--mesh-unit-scale", o.unit_scale,
                  "metres per mesh unit (0.001 for millimetres, 0.01 for centimetres)")
      ->capture_default_str()
      ->check(kPositive);
  app->add_option("--seed", o.seed, "seed of the map model's random numbers")
      ->capture_default_str()
      ->check(kUnsigned);

  // The map model: a preset, and options that override it.
  app->add_option("--preset", o.preset,
                  "map model preset: ideal (the exact surfaces) or slam (RTAB-Map-like: jitter "
                  "0.05, hole rate 0.02, outlier rate 0.005, pose error 0.03 m and 0.5 deg); "
                  "the options below override it")
      ->capture_default_str()
      ->check(CLI::IsMember({"ideal", "slam"}));
  o.jitter = app->add_option("--jitter", o.model.jitter,
                             "probability that a surface voxel moves to a random one of its 26 "
                             "neighbours, in [0, 1]")
                 ->capture_default_str()
                 ->check(kProbability);
  o.hole_rate = app->add_option("--hole-rate", o.model.hole_rate,
                                "probability that a surface voxel is dropped, in [0, 1]")
                    ->capture_default_str()
                    ->check(kProbability);
  o.outlier_rate =
      app->add_option("--outlier-rate", o.model.outlier_rate,
                      "probability that a surface voxel spawns a stray voxel within 3 voxels of "
                      "it, in [0, 1]")
          ->capture_default_str()
          ->check(kProbability);
  o.pose_error_position =
      app->add_option("--pose-error-position", o.model.pose_error_position,
                      "standard deviation of the map's global offset per axis, m, in [0, 10]")
          ->capture_default_str()
          ->check(FiniteIn(0.0, sim::kMaxPoseErrorPosition, false, "--pose-error-position",
                           "a distance in [0, 10] m"));
  o.pose_error_angle_deg =
      app->add_option("--pose-error-angle-deg", o.model.pose_error_angle_deg,
                      "standard deviation of the map's global rotation about a random axis "
                      "through its centre, degrees, in [0, 180]")
          ->capture_default_str()
          ->check(FiniteIn(0.0, 180.0, false, "--pose-error-angle-deg", "an angle in [0, 180]"));

  return {app, [options] { return RunVoxelize(*options); }};
}

}  // namespace rassl::tools
