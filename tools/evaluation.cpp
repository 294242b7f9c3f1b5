#include "tools/evaluation.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <tuple>

#include "sim/simulator.h"
#include "sim/trajectory.h"

namespace rassl::tools {
namespace {

std::string ScenarioName(const sim::Scenario& scenario) { return scenario.file.stem().string(); }

// A simulated run shared by every order that localizes it.
struct Rendered {
  size_t scenario = 0;
  uint64_t seed = 0;
  std::vector<sim::SimulatedFrame> frames;
  VoxelMap map{0.1};
};

// Localizes one rendered run at one maximum order and scores each frame.
std::vector<FrameRecord> LocalizeRun(const sim::Scenario& scenario, const Rendered& rendered,
                                     int order, const LocalizerOptions& base) {
  LocalizerOptions options = base;
  options.tracer.max_order = order;
  options.seed = rendered.seed;
  Localizer localizer(rendered.map, options);

  std::vector<FrameRecord> records;
  records.reserve(rendered.frames.size());
  for (const sim::SimulatedFrame& frame : rendered.frames) {
    FrameRecord record;
    record.scenario = ScenarioName(scenario);
    record.seed = rendered.seed;
    record.order = order;
    record.frame = frame.observation.frame;
    record.time = frame.observation.time;
    record.estimate = localizer.ProcessFrame(frame.observation);
    if (!frame.truth.sources.empty()) {
      record.truth = frame.truth.sources.front().position;
      record.active = frame.truth.sources.front().active;
    }
    if (record.estimate.position) {
      record.error = (*record.estimate.position - record.truth).norm();
      record.inside_95 =
          record.estimate.covariance &&
          InsideEllipsoid95(*record.estimate.position, *record.estimate.covariance, record.truth);
    }
    for (const sim::TimeWindow& window : scenario.windows) {
      if (record.time >= window.begin && record.time < window.end) {
        record.windows.push_back(window.name);
      }
    }
    records.push_back(std::move(record));
  }
  return records;
}

// Mean time from each onset of the source to the first converged frame
// before the next onset.
void ScoreOnsets(const std::vector<const FrameRecord*>& run, ScoreRow& row, double& total_delay) {
  bool was_active = false;
  std::optional<double> onset;
  for (const FrameRecord* record : run) {
    if (record->active && !was_active) {
      ++row.onsets;
      onset = record->time;
    }
    was_active = record->active;
    if (onset && record->estimate.status == EstimateStatus::kConverged) {
      ++row.onsets_fixed;
      total_delay += record->time - *onset;
      onset.reset();
    }
  }
}

}  // namespace

std::vector<ScoreRow> ScoreFrames(const std::vector<FrameRecord>& frames,
                                  const std::vector<sim::Scenario>& scenarios) {
  std::vector<ScoreRow> rows;
  std::set<int> orders;
  for (const FrameRecord& record : frames) orders.insert(record.order);

  for (const sim::Scenario& scenario : scenarios) {
    std::vector<std::string> windows = {"all"};
    for (const sim::TimeWindow& window : scenario.windows) windows.push_back(window.name);
    const std::string name = ScenarioName(scenario);

    for (const std::string& window : windows) {
      for (int order : orders) {
        // The frames of this group, by seed in time order.
        std::map<uint64_t, std::vector<const FrameRecord*>> runs;
        for (const FrameRecord& record : frames) {
          const bool in_window =
              window == "all" || std::find(record.windows.begin(), record.windows.end(), window) !=
                                     record.windows.end();
          if (record.scenario == name && record.order == order && in_window) {
            runs[record.seed].push_back(&record);
          }
        }
        ScoreRow row;
        row.scenario = name;
        row.window = window;
        row.order = order;

        // Error, coverage and latency over frames with an estimate.
        std::vector<double> errors;
        std::vector<double> latencies;
        int inside = 0;
        double total_delay = 0.0;
        for (const auto& [seed, run] : runs) {
          for (const FrameRecord* record : run) {
            ++row.frames;
            latencies.push_back(record->estimate.latency_ms);
            if (!record->estimate.position) {
              ++row.frames_without_estimate;
              continue;
            }
            errors.push_back(record->error);
            inside += record->inside_95 ? 1 : 0;
          }
          ScoreOnsets(run, row, total_delay);
        }
        row.error = SummarizeErrors(errors);
        row.ellipsoid_coverage = errors.empty() ? 0.0 : static_cast<double>(inside) / errors.size();
        if (!latencies.empty()) {
          double sum = 0.0;
          for (double l : latencies) sum += l;
          row.latency_mean_ms = sum / latencies.size();
          row.latency_p99_ms = *Percentile(latencies, 99.0);
        }
        row.time_to_first_fix = row.onsets_fixed > 0 ? total_delay / row.onsets_fixed : 0.0;
        rows.push_back(row);
      }
    }
  }
  return rows;
}

EvaluationResult RunEvaluation(const EvaluationOptions& options,
                               const std::function<void(int, int)>& progress) {
  // Load every scenario first, so a bad one fails before any work.
  std::vector<sim::Scenario> scenarios;
  std::vector<std::unique_ptr<sim::Simulator>> simulators;
  for (const auto& path : options.scenarios) {
    scenarios.push_back(sim::LoadScenario(path));
    simulators.push_back(std::make_unique<sim::Simulator>(scenarios.back()));
  }

  // Render every scenario x seed (each run is parallel inside).
  std::vector<Rendered> rendered;
  for (size_t s = 0; s < scenarios.size(); ++s) {
    for (int i = 0; i < options.seeds; ++i) {
      Rendered run;
      run.scenario = s;
      run.seed = scenarios[s].seed + static_cast<uint64_t>(i);
      run.frames = simulators[s]->Run(run.seed);
      run.map = simulators[s]->RenderMap(run.seed);
      rendered.push_back(std::move(run));
    }
  }

  // Localize every rendered run at every order, on all cores.
  const int total = static_cast<int>(rendered.size() * options.orders.size());
  std::vector<std::vector<FrameRecord>> results(static_cast<size_t>(total));
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  tbb::parallel_for(0, total, [&](int job) {
    const Rendered& run = rendered[static_cast<size_t>(job) / options.orders.size()];
    const int order = options.orders[static_cast<size_t>(job) % options.orders.size()];
    results[static_cast<size_t>(job)] =
        LocalizeRun(scenarios[run.scenario], run, order, options.localizer);
    const int finished = ++done;
    std::lock_guard<std::mutex> lock(progress_mutex);
    if (progress) progress(finished, total);
  });

  // Collect in job order (deterministic), score, keep one sample each.
  EvaluationResult result;
  for (auto& records : results) {
    for (auto& record : records) result.frames.push_back(std::move(record));
  }
  result.rows = ScoreFrames(result.frames, scenarios);
  for (const Rendered& run : rendered) {
    if (run.seed != scenarios[run.scenario].seed) continue;
    ScenarioSample sample;
    sample.scenario = scenarios[run.scenario];
    for (const auto& frame : run.frames) {
      sample.observations.push_back(frame.observation);
      sample.truth.push_back(frame.truth);
    }
    sample.map = run.map;
    result.samples.push_back(std::move(sample));
  }
  return result;
}

}  // namespace rassl::tools
