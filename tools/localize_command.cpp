// `rassl localize --map MAP --observations OBS.jsonl --out EST.jsonl [--seed N]`
// plus an option for every localizer parameter: runs the reflection-aware
// localizer (core/localize/localizer.h) frame by frame and writes one estimate line per
// frame (rassl.estimate/1) as soon as the frame is done: into a file that
// replaces the old one only after every frame succeeded, or, with `--out -`,
// flushed to standard output. `--observations -` reads a live stream.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/formats/atomic_file.h"
#include "core/formats/estimate_io.h"
#include "core/formats/observation_io.h"
#include "core/formats/octomap_io.h"
#include "core/localize/localizer.h"
#include "sim/mesh/mesh_loader.h"
#include "sim/models/voxelizer.h"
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

// What the run did, for its one-line summary: counts and a mean, so that it
// takes no memory per frame however long a stream runs.
struct RunSummary {
  long frames = 0;
  long converged = 0;
  double latency_sum_ms = 0.0;
  double latency_max_ms = 0.0;

  void Add(const Estimate& e) {
    ++frames;
    converged += e.status == EstimateStatus::kConverged;
    latency_sum_ms += e.latency_ms;
    latency_max_ms = std::max(latency_max_ms, e.latency_ms);
  }
};

int RunLocalize(const LocalizeArgs& a) {
  const bool stream_in = IsStandardStream(a.observations);
  const bool stream_out = IsStandardStream(a.out);
  std::vector<std::filesystem::path> inputs = {stream_in ? std::filesystem::path() : a.observations,
                                               a.map};
  for (const auto& file : sim::MeshCompanionFiles(a.map)) inputs.push_back(file);  // a mesh's .mtl
  CheckOutputFile(a.out, inputs);
  const VoxelMap map = LoadMap(a);
  Localizer localizer(map, a.localizer.options);

  // Every frame, in order, each estimate written as soon as its frame is
  // done (nothing is kept per frame). To a file, the lines go to its
  // temporary, which replaces the file only once every frame succeeded; to
  // standard output, each line is flushed at once, so a reader downstream
  // sees it before the next frame arrives. An error names the observation
  // file (or stdin) and line.
  if (stream_in) std::ios::sync_with_stdio(false);
  std::unique_ptr<ObservationReader> reader =
      stream_in ? std::make_unique<ObservationReader>(std::cin, "stdin")
                : std::make_unique<ObservationReader>(a.observations);
  if (stream_in) reader->LiftFrameCap();
  RunSummary summary;
  WriteLineOutput(a.out, [&](std::ostream& out) {
    while (true) {
      std::optional<Observation> observation = reader->Next();
      if (!observation) break;
      Estimate estimate;
      try {
        estimate = localizer.ProcessFrame(*observation);
      } catch (const Error& e) {
        throw Error(reader->name(), reader->line(), e.what());
      }
      WriteEstimateLine(out, estimate);
      if (stream_out) out.flush();
      summary.Add(estimate);
    }
  });

  // One line: how it went (to standard error when standard output is the
  // estimates' stream).
  std::FILE* report = stream_out ? stderr : stdout;
  std::fprintf(report,
               "localize: %ld frames, %ld converged, mean latency %.2f ms (max %.2f), wrote %s\n",
               summary.frames, summary.converged,
               summary.frames > 0 ? summary.latency_sum_ms / summary.frames : 0.0,
               summary.latency_max_ms, stream_out ? "standard output" : a.out.string().c_str());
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
  app->add_option("--observations", a.observations,
                  "observations, rassl.observation/1 JSON lines; - reads standard input as a "
                  "live stream, frame by frame")
      ->required()
      ->check(CLI::ExistingFile | CLI::IsMember({std::string(kStandardStream)}));
  app->add_option("--out", a.out,
                  "estimates to write, rassl.estimate/1 JSON lines; - writes standard output, "
                  "each line flushed as soon as its frame is done")
      ->check(kNonEmpty)
      ->required();
  // An integer in [0, 2^64 - 1], as simulate's and voxelize's (CLI11 alone
  // took -1, '' and 1e23 and made them 2^64 - 1 or 0: a hostile sweep).
  app->add_option("--seed", a.localizer.options.seed, "seed of the filter's random numbers")
      ->capture_default_str()
      ->check(kUnsigned);
  app->add_option("--resolution", a.resolution,
                  "voxel edge length when --map is a mesh, m, in [0.001, 10] (a map file's range)")
      ->capture_default_str()
      ->check(FiniteIn(kMinMapResolution, kMaxMapResolution, false, "--resolution",
                       "a voxel edge in [0.001, 10] m"));

  // The inverse tracer, the filter, and tracking across frames.
  AddLocalizerOptions(app, a.localizer);

  // Combinations the single validators cannot see are usage errors too.
  app->callback([args]() { FinishLocalizerOptions("localize", args->localizer); });

  return Command{app, [args]() { return RunLocalize(*args); }};
}

}  // namespace rassl::tools
