// rassl evaluate SCENARIO... --out DIR [--seeds N] [--orders 0,1,2,3,4]
// [--front-end model|audio|both]: simulates, localizes and scores every
// scenario x seed x order through the chosen front ends, writes
// metrics.json, metrics.csv, frames.csv and SVG pictures, prints a table.
//
// rassl evaluate --suite DIR [--shard I/N] --out OUT: the same for the worlds
// of a generated suite (`rassl generate`), one world at a time: with a shard,
// only worlds I, I + N, ..., and OUT is a part (shard.json, worlds.csv, each
// world's files); without, OUT is the whole result (the parts' files plus the
// category summary). rassl evaluate --merge PART... --out OUT joins the parts
// of every shard 0..N-1 into the same whole result, byte for byte. A world
// that fails is listed as failed in worlds.csv, the others finish, and the
// exit status is 1.
#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/formats/atomic_file.h"
#include "tools/command.h"
#include "tools/evaluate/evaluation.h"
#include "tools/evaluate/evaluation_report.h"
#include "tools/evaluate/suite_evaluation.h"
#include "tools/evaluate/suite_report.h"
#include "tools/localizer_options.h"
#include "tools/option_checks.h"

namespace rassl::tools {
namespace {

struct EvaluateOptions {
  std::vector<std::string> scenarios;
  std::string out;
  int seeds = 3;
  std::vector<int> orders = {0, 1, 2, 3, 4};
  std::string front_end = "model";
  std::string doa_mode = "hops";
  double doa_hop_ms = 4.0;
  double doa_window = DoaOptions{}.window;
  double doa_activity_rise_db = 0.0;
  LocalizerCliOptions localizer;   // max_order is set per run from --orders
  std::string suite;               // --suite DIR
  std::string shard;               // --shard I/N
  std::vector<std::string> merge;  // --merge PART...
  bool seeds_given = false;
  bool orders_given = false;
};

// A progress bar on a terminal; nothing when stderr is a file or a pipe.
void ShowProgress(int done, int total) {
  if (!isatty(fileno(stderr))) return;
  constexpr int kWidth = 40;
  const int filled = total > 0 ? done * kWidth / total : kWidth;
  std::fprintf(stderr, "\r[%s%s] %d/%d runs", std::string(filled, '#').c_str(),
               std::string(kWidth - filled, ' ').c_str(), done, total);
  if (done == total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

// Names every failed world on stderr; 1 if any failed.
int ReportFailures(const std::vector<WorldResult>& results) {
  int failed = 0;
  for (const WorldResult& r : results) {
    if (r.ok) continue;
    ++failed;
    std::fprintf(stderr, "rassl: error: %s (%s): %s\n", r.world.name.c_str(),
                 r.world.scenario.string().c_str(), r.message.c_str());
  }
  if (failed > 0) {
    std::fprintf(stderr, "rassl: error: %d of %zu worlds failed; the others were evaluated\n",
                 failed, results.size());
  }
  return failed > 0 ? 1 : 0;
}

// The evaluation's settings from the options; `suite_order` is the suite's
// max_order (suites default to one seed and orders 0 and max_order).
EvaluationOptions ToEvaluation(const EvaluateOptions& options, std::optional<int> suite_order) {
  EvaluationOptions evaluation;
  for (const auto& s : options.scenarios) evaluation.scenarios.emplace_back(s);
  evaluation.seeds = options.seeds;
  evaluation.orders = options.orders;
  if (suite_order) {
    if (!options.seeds_given) evaluation.seeds = 1;
    if (!options.orders_given) evaluation.orders = {0, *suite_order};
    if (*suite_order == 0 && !options.orders_given) evaluation.orders = {0};
  }
  evaluation.localizer = options.localizer.options;
  evaluation.directions = options.front_end != "audio";
  evaluation.audio = options.front_end != "model";
  evaluation.doa.mode = options.doa_mode == "window" ? DoaMode::kWindow : DoaMode::kHops;
  evaluation.doa.hop = 1e-3 * options.doa_hop_ms;
  evaluation.doa.window = options.doa_window;
  evaluation.doa.activity_rise_db = options.doa_activity_rise_db;
  return evaluation;
}

// Every evaluated world's files and worlds.csv into the output set.
void WriteWorldFiles(const std::vector<WorldResult>& results, OutputFolder& out) {
  for (const WorldResult& r : results) {
    if (!r.ok) continue;
    WriteFileAtomically(out.File(WorldMetricsJsonName(r.world)),
                        [&](std::ostream& s) { s << r.metrics_json; });
    WriteFileAtomically(out.File(WorldMetricsCsvName(r.world)),
                        [&](std::ostream& s) { s << r.metrics_csv; });
    WriteFileAtomically(out.File(WorldErrorsName(r.world)),
                        [&](std::ostream& s) { s << r.errors_csv; });
  }
  WriteFileAtomically(out.File("worlds.csv"),
                      [&](std::ostream& s) { s << WorldStatusCsv(results); });
}

// Writes the whole result of a suite (every world's files, worlds.csv, the
// category summary and pictures) into the output set; prints the table and
// names the failed worlds. Returns the exit status.
int WriteSuiteResult(const std::vector<WorldResult>& results, const std::filesystem::path& out_path,
                     OutputFolder& out) {
  WriteWorldFiles(results, out);
  const std::vector<CategoryRow> rows = SummarizeSuite(results);
  WriteFileAtomically(out.File("categories.csv"),
                      [&](std::ostream& s) { s << CategoriesCsv(rows); });
  WriteFileAtomically(out.File("categories.json"),
                      [&](std::ostream& s) { s << CategoriesJson(rows); });
  for (const auto& [name, svg] : CdfPictures(rows)) {
    WriteFileAtomically(out.File(name), [&](std::ostream& s) { s << svg; });
  }
  out.Commit();
  fmt::print("{}", FormatCategoryTable(rows));
  fmt::print("wrote {}/{{worlds.csv, categories.csv, categories.json, cdf_*.svg, world-*}}\n",
             out_path.string());
  return ReportFailures(results);
}

// --suite DIR [--shard I/N]: a part, or the whole result.
int RunSuite(const EvaluateOptions& options) {
  const SuiteIndex suite = ReadSuiteIndex(options.suite);
  const EvaluationOptions evaluation = ToEvaluation(options, suite.max_order);
  Shard shard;
  if (!options.shard.empty()) shard = *ParseShard(options.shard);  // checked at parse
  const std::filesystem::path out_path(options.out);
  std::vector<std::filesystem::path> inputs = {suite.dir / "worlds.csv"};
  // Refused before the (long) evaluation: an --out that is the suite or a part.
  CheckOutputFolder(out_path, {"worlds.csv"}, inputs);
  OutputFolder out(out_path, inputs);
  const std::vector<WorldResult> results = EvaluateSuite(suite, shard, evaluation, ShowProgress);
  if (options.shard.empty()) return WriteSuiteResult(results, out_path, out);

  // A part: the worlds' files, their status and which shard this is.
  WriteWorldFiles(results, out);
  WriteFileAtomically(out.File("shard.json"), [&](std::ostream& s) {
    s << ShardJson(shard, suite.fingerprint, results.size());
  });
  out.Commit();
  fmt::print("rassl evaluate: shard {}/{} of {}: {} worlds, wrote {}\n", shard.index, shard.count,
             suite.dir.string(), results.size(), out_path.string());
  return ReportFailures(results);
}

// --merge PART...: every shard 0..N-1 of one suite, once each.
int RunMerge(const EvaluateOptions& options) {
  std::vector<ShardPart> parts;
  std::vector<std::filesystem::path> inputs;
  for (const std::string& dir : options.merge) {
    parts.push_back(ReadShardPart(dir));
    inputs.push_back(std::filesystem::path(dir) / "worlds.csv");
  }
  const std::vector<WorldResult> results = MergeShards(parts, options.merge);
  const std::filesystem::path out_path(options.out);
  CheckOutputFolder(out_path, {"worlds.csv"}, inputs);
  OutputFolder out(out_path, inputs);
  return WriteSuiteResult(results, out_path, out);
}

int RunEvaluate(const EvaluateOptions& options) {
  if (!options.merge.empty()) return RunMerge(options);
  if (!options.suite.empty()) return RunSuite(options);
  const EvaluationOptions evaluation = ToEvaluation(options, std::nullopt);
  // The output folder is checked and locked before the (long) evaluation.
  const std::filesystem::path out_path(options.out);
  OutputFolder out(out_path, evaluation.scenarios);
  const EvaluationResult result = RunEvaluation(evaluation, ShowProgress);

  // Outputs, replacing the folder's as one set.
  WriteMetricsJson(result, out.File("metrics.json"));
  WriteMetricsCsv(result, out.File("metrics.csv"));
  WriteFramesCsv(result, out.File("frames.csv"));
  const auto pictures = WritePictures(result, evaluation.localizer.tracer, out);
  out.Commit();

  fmt::print("{}", FormatTable(result));
  fmt::print("wrote {}/{{metrics.json, metrics.csv, frames.csv}} and {} pictures\n",
             out_path.string(), pictures.size());
  return 0;
}

}  // namespace

Command AddEvaluateCommand(CLI::App& parent) {
  auto options = std::make_shared<EvaluateOptions>();
  CLI::App* app = parent.add_subcommand(
      "evaluate", "Simulate, localize and score scenarios; write metrics and pictures to --out");
  app->add_option("scenarios", options->scenarios, "Scenario files (TOML)");
  app->add_option("--suite", options->suite,
                  "A suite folder written by `rassl generate`: evaluate its worlds (default "
                  "--seeds 1 --orders 0,MAX with MAX the suite's max_order; one front end)");
  app->add_option("--shard", options->shard,
                  "With --suite: evaluate only worlds I, I+N, I+2N, ... and write a part for "
                  "--merge (I/N, 0 <= I < N)");
  app->add_option("--merge", options->merge,
                  "Join the parts of every shard of one suite into the whole result")
      ->expected(1, -1);
  app->add_option("--out", options->out, "Output folder (created if missing)")
      ->check(kNonEmpty)
      ->required();
  app->add_option("--seeds", options->seeds,
                  "Seeds per scenario: the scenario's seed, seed + 1, ...")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app->add_option("--orders", options->orders,
                  "Maximum reflection orders to localize with (comma-separated; 0: direct only)")
      ->delimiter(',')
      ->capture_default_str()
      ->check(CLI::Range(0, 8));
  app->add_option("--front-end", options->front_end,
                  "Where the directions come from: \"model\", the scenario's direction-level "
                  "front-end model; \"audio\", rendered microphone signals through rassl's "
                  "direction finder (rassl doa, default options); or \"both\"")
      ->capture_default_str()
      ->check(CLI::IsMember({"model", "audio", "both"}));
  app->add_option("--doa-mode", options->doa_mode,
                  "the audio chain's direction finder: \"hops\" (time-resolved) or \"window\" "
                  "(one SRP per frame's window), as `rassl doa --mode`")
      ->capture_default_str()
      ->check(CLI::IsMember({"hops", "window"}));
  app->add_option("--doa-hop-ms", options->doa_hop_ms,
                  "the audio chain's hop with --doa-mode hops, ms, in [2, 64]")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::Range(1e3 * kMinDoaHop, 1e3 * kMaxDoaHop));
  app->add_option("--doa-window", options->doa_window,
                  "the audio chain's window with --doa-mode window, s, in (0, 10], as `rassl doa "
                  "--window` (its default; a frame's period, 0.25 s at 4 frames per second, "
                  "hears every clap of a frame)")
      ->capture_default_str()
      ->check(FiniteIn(0.0, kMaxDoaWindow, true, "--doa-window", "a duration in (0, 10] s"));
  app->add_option("--doa-activity-rise-db", options->doa_activity_rise_db,
                  "the audio chain's `rassl doa --activity-rise-db`: a frame under the activity "
                  "threshold is still heard if its sound rises by this within it, dB, in [0, 200] "
                  "(0: off)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::Range(0.0, kMaxDoaActivityDb));
  // The localizer's options, as `rassl localize` takes them (--max-order is
  // replaced by --orders).
  AddLocalizerOptions(app, options->localizer);
  app->remove_option(app->get_option("--max-order"));
  app->callback([options, app]() {
    FinishLocalizerOptions("evaluate", options->localizer);
    // Exactly one of scenarios, --suite, --merge; --shard only with --suite.
    const int modes =
        !options->scenarios.empty() + !options->suite.empty() + !options->merge.empty();
    if (modes != 1) {
      throw CLI::ValidationError("evaluate", "give scenario files, --suite DIR or --merge PART...");
    }
    // A suite's summary pools one front end's frames per world.
    if (!options->suite.empty() && options->front_end == "both") {
      throw CLI::ValidationError("--front-end",
                                 "with --suite, one front end: \"model\" or \"audio\"");
    }
    if (!options->shard.empty()) {
      if (options->suite.empty()) throw CLI::ValidationError("--shard", "only with --suite");
      if (!ParseShard(options->shard)) {
        throw CLI::ValidationError("--shard",
                                   "expected I/N with 0 <= I < N (" + options->shard + ")");
      }
    }
    options->seeds_given = app->count("--seeds") > 0;
    options->orders_given = app->count("--orders") > 0;
  });
  return {app, [options] { return RunEvaluate(*options); }};
}

}  // namespace rassl::tools
