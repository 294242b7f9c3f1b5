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

#include "core/error.h"
#include "core/formats/atomic_file.h"
#include "core/formats/estimate_io.h"
#include "core/formats/observation_io.h"
#include "core/formats/octomap_io.h"
#include "core/localize/localizer.h"
#include "sim/mesh_loader.h"
#include "sim/voxelizer.h"
#include "tools/command.h"
#include "tools/localizer_options.h"
#include "tools/option_checks.h"

namespace rassl::tools {
namespace {

struct LocalizeArgs {
  std::filesystem::path map;
  std::filesystem::path observations;
  std::filesystem::path out;
  double resolution = 0.1;  // m, for a mesh map
  LocalizerCliOptions localizer;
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
  Localizer localizer(map, a.localizer.options);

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
  app->add_option("--seed", a.localizer.options.seed, "seed of the filter's random numbers")
      ->capture_default_str();
  app->add_option("--resolution", a.resolution, "voxel edge length when --map is a mesh, m (> 0)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::PositiveNumber);

  // The inverse tracer, the filter, and tracking across frames.
  AddLocalizerOptions(app, a.localizer);

  // Combinations the single validators cannot see are usage errors too.
  app->callback([args]() { FinishLocalizerOptions("localize", args->localizer); });

  return Command{app, [args]() { return RunLocalize(*args); }};
}

}  // namespace rassl::tools
