// rassl simulate SCENARIO --out DIR [--seed N]: renders a scenario and
// writes observations.jsonl, truth.jsonl, map.bt and a copy of the scenario;
// when the scenario has an [audio] table, also recording.wav (one channel per
// microphone) and array.json (rassl.array/1), the input of `rassl doa`. The
// files replace DIR's as one set (core/formats/atomic_file.h: OutputFolder).
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/formats/atomic_file.h"
#include "sim/mesh/mesh_loader.h"
#include "sim/scenario/scenario.h"
#include "sim/simulator.h"
#include "tools/command.h"
#include "tools/option_checks.h"
#include "tools/scenario_outputs.h"

namespace rassl::tools {
namespace {

struct SimulateOptions {
  std::string scenario;
  std::string out;
  std::optional<uint64_t> seed;
};

void PrintSummary(const sim::Scenario& scenario, const sim::SimulationSummary& summary,
                  const VoxelMap& map, const std::optional<sim::AudioRecording>& audio,
                  uint64_t seed, const std::filesystem::path& out) {
  std::string by_order;
  for (size_t k = 0; k < summary.paths_by_order.size(); ++k) {
    by_order += fmt::format("{}{}: {}", k == 0 ? "" : ", ", k, summary.paths_by_order[k]);
  }
  const double frames = static_cast<double>(summary.frames);
  fmt::print("rassl simulate: {} (seed {})\n", scenario.file.string(), seed);
  fmt::print("  frames          {} ({} silent), {:.2f} s at {:g} fps\n", summary.frames,
             summary.silent_frames, scenario.duration, scenario.frame_rate);
  fmt::print("  paths           {} ({:.1f} per frame), by order {{{}}}\n", summary.paths,
             summary.paths / frames, by_order);
  fmt::print("  image sources   {} candidates tried ({:.0f} per frame)\n", summary.candidates,
             summary.candidates / frames);
  fmt::print("  front end       {} directions reported ({:.1f} per frame), preset \"{}\"\n",
             summary.signals, summary.signals / frames, scenario.front_end.preset);
  fmt::print("  map             {} occupied voxels at {:g} m\n", map.size(), map.resolution());
  fmt::print("  time            {:.3f} s ({:.2f} ms per frame)\n", summary.seconds,
             1e3 * summary.seconds / frames);
  if (audio) {
    const sim::AudioSummary& a = audio->summary;
    fmt::print(
        "  audio           {} microphones, {} samples at {:g} Hz, {} paths, T60 {:.2f} s, "
        "{:.3f} s\n",
        audio->array.size(), a.samples, audio->audio.sample_rate, a.paths, a.reverberation_time,
        a.seconds);
  }
  fmt::print("  wrote           {}/{{observations.jsonl, truth.jsonl, map.bt, {}{}}}\n",
             out.string(), scenario.file.filename().string(),
             audio ? ", recording.wav, array.json" : "");
}

// The scenario's input files: the scenario, its mesh, and its sound files.
std::vector<std::filesystem::path> ScenarioInputs(const sim::Scenario& scenario) {
  std::vector<std::filesystem::path> inputs = {scenario.file, scenario.mesh};
  for (const auto& file : sim::MeshCompanionFiles(scenario.mesh)) inputs.push_back(file);
  for (const sim::SourceSpec& source : scenario.sources) {
    if (source.sound.kind == sim::SoundSpec::Kind::kFile) inputs.push_back(source.sound.file);
  }
  return inputs;
}

int RunSimulate(const SimulateOptions& options) {
  // Check the inputs and the folder, and lock it, before any work.
  const sim::Scenario scenario = sim::LoadScenario(options.scenario);
  const uint64_t seed = options.seed.value_or(scenario.seed);
  const std::filesystem::path out_path(options.out);
  const std::string scenario_copy = scenario.file.filename().string();
  // The set's names in their manifest order: the scenario copy after the map.
  std::vector<std::string> names = RenderedFileNames(scenario);
  // A scenario named like an output (map.bt) would have its copy written
  // over that output, status 0 (found by a hostile sweep).
  if (std::find(names.begin(), names.end(), scenario_copy) != names.end()) {
    throw Error(scenario.file.string(), 0,
                fmt::format("is named like one of simulate's outputs ({}), so its copy in the "
                            "folder would replace that output: rename the scenario",
                            scenario_copy));
  }
  names.insert(names.begin() + 3, scenario_copy);
  CheckOutputFolder(out_path, names, ScenarioInputs(scenario));
  OutputFolder out(out_path, ScenarioInputs(scenario));
  for (const std::string& name : names) out.File(name);

  // Render and write the set (tools/scenario_outputs.h), then the copy.
  const RenderedScenario rendered = RenderScenarioInto(scenario, seed, out);
  WriteFileAtomically(out.File(scenario_copy), [&](std::ostream& stream) {
    std::ifstream in(scenario.file, std::ios::binary);
    stream << in.rdbuf();
  });
  out.Commit();
  PrintSummary(scenario, rendered.summary, rendered.map, rendered.audio, seed, out_path);
  return 0;
}

}  // namespace

Command AddSimulateCommand(CLI::App& parent) {
  auto options = std::make_shared<SimulateOptions>();
  CLI::App* app = parent.add_subcommand(
      "simulate",
      "Render a scenario: observations.jsonl, truth.jsonl, map.bt in --out (and "
      "recording.wav, array.json when it has an [audio] table)");
  app->add_option("scenario", options->scenario, "Scenario file (TOML, see scenes/README.md)")
      ->required();
  app->add_option("--out", options->out, "Output folder (created if missing)")
      ->check(kNonEmpty)
      ->required();
  app->add_option("--seed", options->seed,
                  "Seed of every random choice (default: the scenario's seed)")
      ->check(kUnsigned);
  return {app, [options] { return RunSimulate(*options); }};
}

}  // namespace rassl::tools
