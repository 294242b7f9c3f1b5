// rassl evaluate SCENARIO... --out DIR [--seeds N] [--orders 0,1,2,3,4]
// [--front-end model|audio|both]: simulates, localizes and scores every
// scenario x seed x order through the chosen front ends, writes
// metrics.json, metrics.csv, frames.csv and SVG pictures, prints a table.
#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/formats/atomic_file.h"
#include "tools/command.h"
#include "tools/evaluate/evaluation.h"
#include "tools/evaluate/evaluation_report.h"
#include "tools/localizer_options.h"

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
  LocalizerCliOptions localizer;  // max_order is set per run from --orders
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

int RunEvaluate(const EvaluateOptions& options) {
  EvaluationOptions evaluation;
  for (const auto& s : options.scenarios) evaluation.scenarios.emplace_back(s);
  evaluation.seeds = options.seeds;
  evaluation.orders = options.orders;
  evaluation.localizer = options.localizer.options;
  evaluation.directions = options.front_end != "audio";
  evaluation.audio = options.front_end != "model";
  evaluation.doa.mode = options.doa_mode == "window" ? DoaMode::kWindow : DoaMode::kHops;
  evaluation.doa.hop = 1e-3 * options.doa_hop_ms;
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
  app->add_option("scenarios", options->scenarios, "Scenario files (TOML)")->required();
  app->add_option("--out", options->out, "Output folder (created if missing)")->required();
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
      ->check(CLI::Range(1e3 * kMinDoaHop, 1e3 * kMaxDoaHop));
  // The localizer's options, as `rassl localize` takes them (--max-order is
  // replaced by --orders).
  AddLocalizerOptions(app, options->localizer);
  app->remove_option(app->get_option("--max-order"));
  app->callback([options]() { FinishLocalizerOptions("evaluate", options->localizer); });
  return {app, [options] { return RunEvaluate(*options); }};
}

}  // namespace rassl::tools
