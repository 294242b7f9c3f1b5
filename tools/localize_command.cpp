// `rassl localize --map MAP --observations OBS.jsonl --out EST.jsonl [--seed N]`
// plus an option for every localizer parameter: runs the reflection-aware
// localizer (core/localize/localizer.h) frame by frame and writes one estimate line per
// frame (rassl.estimate/1), atomically, only after every frame succeeded.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/formats/atomic_file.h"
#include "core/error.h"
#include "core/formats/estimate_io.h"
#include "core/localize/localizer.h"
#include "core/formats/observation_io.h"
#include "core/formats/octomap_io.h"
#include "sim/mesh_loader.h"
#include "sim/voxelizer.h"
#include "tools/command.h"
#include "tools/option_checks.h"

namespace rassl::tools {
namespace {

// The deepest reflection order accepted: beyond it the paths are longer than
// any room's energy bound allows, and a typo (--max-order 400) is refused.
constexpr int kMaxOrderCap = 16;

struct LocalizeArgs {
  std::filesystem::path map;
  std::filesystem::path observations;
  std::filesystem::path out;
  double resolution = 0.1;  // m, for a mesh map
  std::string init = "rays";
  bool no_air_absorption = false;
  LocalizerOptions options;
};

bool IsOctoMapFile(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".bt" || ext == ".ot";
}

// The map: an OctoMap file, or a mesh voxelized as `rassl voxelize` does.
VoxelMap LoadMap(const LocalizeArgs& a) {
  if (IsOctoMapFile(a.map)) return ReadOccupancyMap(a.map);
  return sim::Voxelize(sim::LoadMesh(a.map), a.resolution);
}

int RunLocalize(const LocalizeArgs& a) {
  CheckOutputFile(a.out, {a.observations, a.map});
  const VoxelMap map = LoadMap(a);
  Localizer localizer(map, a.options);

  // Every frame, in order; an error names the observation file and line.
  ObservationReader reader(a.observations);
  std::vector<Estimate> estimates;
  while (true) {
    std::optional<Observation> observation = reader.Next();
    if (!observation) break;
    try {
      estimates.push_back(localizer.ProcessFrame(*observation));
    } catch (const Error& e) {
      throw Error(reader.name(), reader.line(), e.what());
    }
  }

  // Written only now that every frame succeeded.
  WriteFileAtomically(a.out, [&](std::ostream& out) {
    for (const Estimate& e : estimates) WriteEstimateLine(out, e);
  });

  // One line: how it went.
  int converged = 0;
  std::vector<double> latencies;
  for (const Estimate& e : estimates) {
    converged += e.status == EstimateStatus::kConverged;
    latencies.push_back(e.latency_ms);
  }
  double median = 0.0;
  if (!latencies.empty()) {
    std::nth_element(latencies.begin(), latencies.begin() + latencies.size() / 2, latencies.end());
    median = latencies[latencies.size() / 2];
  }
  std::printf("localize: %zu frames, %d converged, median latency %.2f ms, wrote %s\n",
              estimates.size(), converged, median, a.out.string().c_str());
  return 0;
}

void AddTracerOptions(CLI::App* app, InverseTracerOptions& t, bool& no_air_absorption) {
  app->add_option("--max-order", t.max_order,
                  "reflections traced per signal (0: direct rays only, the baseline), 0.." +
                      std::to_string(kMaxOrderCap))
      ->capture_default_str()
      ->check(CLI::Range(0, kMaxOrderCap));
  app->add_option("--energy-bound-db", t.energy_bound_db,
                  "stop a path once its inverse energy exceeds the signal's own by this, dB (> 0)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::PositiveNumber);
  app->add_option("--max-length", t.max_length, "longest path traced, m (> 0)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::PositiveNumber);
  app->add_option("--normal-half-width", t.normal_half_width,
                  "half width h of the SVD normal neighbourhood, a cube of 2h+1 voxels, 1..8")
      ->capture_default_str()
      ->check(CLI::Range(1, 8));
  app->add_option("--absorption", t.surface_absorption,
                  "surface absorption alpha_s assumed at every reflection, in [0, 0.999] (the "
                  "inverse model divides by 1 - alpha_s)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::Range(0.0, 0.999));
  app->add_option("--temperature", t.air.temperature_c, "air temperature, degrees Celsius")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::Range(-50.0, 60.0));
  app->add_option("--humidity", t.air.relative_humidity, "relative humidity, percent in [0, 100]")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::Range(0.0, 100.0));
  app->add_flag("--no-air-absorption", no_air_absorption,
                "do not amplify energies by the air's absorption along the rays (paper Eq. 2)");
}

void AddFilterOptions(CLI::App* app, ParticleFilterOptions& f, std::string& init) {
  app->add_option("--particles", f.num_particles, "particle count W (>= 1)")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000000));
  app->add_option("--sigma-s", f.sigma_s, "largest prediction step std, m (> 0; the paper's 1 m)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::PositiveNumber);
  app->add_option("--sigma-s-scale", f.sigma_s_scale,
                  "prediction step per unit of cloud spread GV^(1/6) (> 0)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::PositiveNumber);
  app->add_option("--sigma-s-min", f.sigma_s_min, "smallest prediction step std, m (> 0)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::PositiveNumber);
  app->add_option("--sigma-w-scale", f.sigma_w_scale,
                  "likelihood width per unit of cloud spread: sigma_w = clamp(k GV^(1/6), min, "
                  "max) (> 0)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::PositiveNumber);
  app->add_option("--sigma-w-min", f.sigma_w_min, "smallest likelihood width, m (> 0)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::PositiveNumber);
  app->add_option("--sigma-w-max", f.sigma_w_max, "largest likelihood width, m (> 0)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::PositiveNumber);
  app->add_option("--sigma-c", f.sigma_c,
                  "convergence threshold on the generalized variance det(covariance), m^6 (> 0; "
                  "the paper's 0.01)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::PositiveNumber);
  app->add_option("--max-converged-std", f.max_converged_std,
                  "convergence also needs the largest std of the cloud below this, m (> 0)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::PositiveNumber);
  app->add_option("--max-iterations", f.max_iterations, "filter iterations per frame (>= 1)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app->add_option("--near-field-radius", f.near_field_radius,
                  "feet on a path's first segment nearer than this to the array are ignored, so "
                  "the microphones (where all rays meet) attract no particles, m (>= 0)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::NonNegativeNumber);
  app->add_option("--init", init,
                  "particle initialisation: rays (along the first frame's rays) or uniform (over "
                  "the map's bounds)")
      ->capture_default_str()
      ->check(CLI::IsMember({"rays", "uniform"}));
}

}  // namespace

Command AddLocalizeCommand(CLI::App& parent) {
  auto args = std::make_shared<LocalizeArgs>();
  LocalizeArgs& a = *args;
  CLI::App* app = parent.add_subcommand(
      "localize",
      "Localize the sound source frame by frame: trace each observed signal backward through "
      "the map with its reflections, and find where the ray paths converge with a particle "
      "filter (An et al., ICRA 2018). Writes one rassl.estimate/1 line per frame.");

  // Inputs, output, seed.
  app->add_option("--map", a.map,
                  "the map: OctoMap .bt or .ot, or a room mesh (any format assimp reads, in "
                  "metres), voxelized on the fly")
      ->required()
      ->check(CLI::ExistingFile);
  app->add_option("--observations", a.observations, "observations, rassl.observation/1 JSON lines")
      ->required()
      ->check(CLI::ExistingFile);
  app->add_option("--out", a.out, "estimates to write, rassl.estimate/1 JSON lines")->required();
  app->add_option("--seed", a.options.seed, "seed of the filter's random numbers")
      ->capture_default_str();
  app->add_option("--resolution", a.resolution, "voxel edge length when --map is a mesh, m (> 0)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::PositiveNumber);

  // The inverse tracer, the filter, and tracking across frames.
  AddTracerOptions(app, a.options.tracer, a.no_air_absorption);
  AddFilterOptions(app, a.options.filter, a.init);
  app->add_option(
         "--pool-frames", a.options.pool_frames,
         "paths of the last K frames (silent ones included) pooled into each update (>= 1)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app->add_option("--process-noise", a.options.process_noise,
                  "random walk of the source between updates, m/sqrt(s) (>= 0): silent frames "
                  "grow the covariance by its square per second")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::NonNegativeNumber);

  // Combinations the single validators cannot see are usage errors too.
  app->callback([args]() {
    args->options.tracer.air_absorption = !args->no_air_absorption;
    args->options.filter.init =
        args->init == "uniform" ? ParticleInit::kUniform : ParticleInit::kAlongRays;
    const std::string problem = args->options.Validate();
    if (!problem.empty()) throw CLI::ValidationError("localize", problem);
  });

  return Command{app, [args]() { return RunLocalize(*args); }};
}

}  // namespace rassl::tools
