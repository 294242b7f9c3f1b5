// rassl generate SUITE.toml --out DIR: draws the suite's worlds (sim/
// world_generator.h) and writes each as DIR/world-NNNN/{world-NNNN.toml,
// room.obj, room.mtl}, then DIR/worlds.csv (the index `rassl evaluate
// --suite` reads: each world's category and scenario) and DIR/suite.toml (a
// copy of the suite file). Each world folder is replaced as a set
// (core/formats/atomic_file.h: OutputFolder); the index is written last, so
// it names only worlds whose folders are complete. With --render each world
// folder also holds what `rassl simulate` writes for it at the scenario's
// seed (observations.jsonl, truth.jsonl, map.bt; recording.wav and
// array.json when the suite has audio = true): a dataset, the same bytes for
// the same suite file.
#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/formats/atomic_file.h"
#include "sim/mesh/mesh_builders.h"
#include "sim/scenario/scenario.h"
#include "sim/worlds/suite_file.h"
#include "sim/worlds/world_generator.h"
#include "sim/worlds/world_scenario.h"
#include "tools/command.h"
#include "tools/option_checks.h"
#include "tools/scenario_outputs.h"

namespace rassl::tools {
namespace {

struct GenerateOptions {
  std::string suite;
  std::string out;
  bool render = false;
};

// Worlds drawn in memory at a time (in parallel), then written.
constexpr int64_t kBatch = 64;

// Writes one world's folder as a set.
void WriteWorld(const sim::GeneratedWorld& world, const sim::SuiteSpec& suite,
                const std::filesystem::path& out, bool render) {
  const std::filesystem::path dir = out / world.name;
  const std::string scenario_name = world.name + ".toml";
  const std::string text = WorldScenarioToml(world, suite, "room.obj");
  // The text must be a valid scenario: a generator bug stops here, named.
  sim::ParseScenario(text, dir / scenario_name, /*check_files=*/false);
  OutputFolder folder(dir, {suite.file});
  sim::WriteObj(world.mesh, folder.File("room.obj"));
  folder.File("room.mtl");  // written beside room.obj by WriteObj; part of the set
  WriteFileAtomically(folder.File(scenario_name), [&](std::ostream& s) { s << text; });
  if (render) {
    // The scenario as written (its mesh beside it in the set), rendered as
    // `rassl simulate` renders it.
    const sim::Scenario scenario = sim::LoadScenario(folder.File(scenario_name));
    RenderScenarioInto(scenario, scenario.seed, folder);
  }
  folder.Commit();
}

int RunGenerate(const GenerateOptions& options) {
  const sim::SuiteSpec suite = sim::LoadSuite(options.suite);
  const std::filesystem::path out(options.out);
  CheckOutputFolder(out, {"worlds.csv", "suite.toml"}, {suite.file});
  std::filesystem::create_directories(out);

  // Draw and write the worlds batch by batch.
  std::string index = "world,name,placement,motion,shape,scenario\n";
  std::map<std::string, int> per_category;
  int64_t attempts = 0;
  for (int64_t begin = 0; begin < suite.worlds; begin += kBatch) {
    const int64_t end = std::min(suite.worlds, begin + kBatch);
    std::vector<sim::GeneratedWorld> worlds(static_cast<size_t>(end - begin));
    tbb::parallel_for(begin, end, [&](int64_t i) {
      worlds[static_cast<size_t>(i - begin)] = sim::GenerateWorld(suite, i);
    });
    for (const sim::GeneratedWorld& world : worlds) {
      WriteWorld(world, suite, out, options.render);
      const std::string placement(sim::PlacementName(world.placement));
      const std::string motion(sim::MotionName(world.motion));
      index += fmt::format("{},{},{},{},{},{}/{}.toml\n", world.index, world.name, placement,
                           motion, sim::RoomShapeName(world.shape), world.name, world.name);
      ++per_category[placement + " / " + motion];
      attempts += world.attempts;
    }
  }

  // The index and the suite file, last.
  std::ifstream in(suite.file, std::ios::binary);
  std::ostringstream suite_text;
  suite_text << in.rdbuf();
  WriteFileAtomically(out / "suite.toml", [&](std::ostream& s) { s << suite_text.str(); });
  WriteFileAtomically(out / "worlds.csv", [&](std::ostream& s) { s << index; });

  fmt::print("rassl generate: {} ({} worlds, seed {})\n", suite.file.string(), suite.worlds,
             suite.seed);
  for (const auto& [category, n] : per_category) fmt::print("  {:<32} {}\n", category, n);
  fmt::print("  draws           {:.2f} per world\n",
             static_cast<double>(attempts) / static_cast<double>(suite.worlds));
  fmt::print("  wrote           {}/{{world-*/, worlds.csv, suite.toml}}\n", out.string());
  return 0;
}

}  // namespace

Command AddGenerateCommand(CLI::App& parent) {
  auto options = std::make_shared<GenerateOptions>();
  CLI::App* app = parent.add_subcommand(
      "generate",
      "Draw a benchmark suite's worlds (scenario + mesh each) into --out; see "
      "scenes/suites/standard.toml for the suite file's keys");
  app->add_option("suite", options->suite, "Suite file (TOML)")->required();
  app->add_option("--out", options->out, "Output folder (created if missing)")
      ->check(kNonEmpty)
      ->required();
  app->add_flag("--render", options->render,
                "Also render each world as `rassl simulate` does (observations, truth, map; "
                "recording and array file when the suite has audio = true)");
  return {app, [options] { return RunGenerate(*options); }};
}

}  // namespace rassl::tools
