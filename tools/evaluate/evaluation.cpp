#include "tools/evaluate/evaluation.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <tuple>

#include "core/check.h"
#include "core/doa/doa_observations.h"
#include "sim/scenario/trajectory.h"
#include "sim/simulator.h"

namespace rassl::tools {
namespace {

// A rendered run of one scenario, seed and front end, shared by every order
// that localizes it: observations and truth frame by frame.
struct Rendered {
  size_t scenario = 0;
  uint64_t seed = 0;
  std::string label;  // RunLabel
  std::vector<Observation> observations;
  std::vector<TruthFrame> truth;  // aligned with observations
  std::shared_ptr<const VoxelMap> map;
  double noise_floor_energy = 0.0;  // the audio chain's, source 0 (ScoreDirections)
};

// The audio chain of one seed: the rendered recording through rassl's
// direction finder, framed as the scenario's frames (same rate, same start)
// so that frame k lines up with truth frame k; the pose of each frame is
// the true array pose of that frame.
std::vector<Observation> AudioObservations(const sim::Scenario& scenario,
                                           const sim::Simulator& simulator, uint64_t seed,
                                           const DoaOptions& base,
                                           const std::vector<TruthFrame>& truth,
                                           double& noise_floor_energy) {
  const sim::AudioRecording recording =
      simulator.RenderAudio(seed, scenario.audio.value_or(sim::AudioSpec{}));
  const std::vector<double>& floors = recording.summary.noise_floor_energy;
  noise_floor_energy = floors.empty() ? 0.0 : floors.front();
  DoaOptions options = base;
  options.frame_rate = scenario.frame_rate;
  options.speed_of_sound = sim::SpeedOfSound(scenario.air);
  const DirectionFinder finder(recording.array, options);
  std::vector<DoaFrame> frames = finder.Run(recording.audio);
  RASSL_CHECK_MSG(frames.size() >= truth.size(),
                  frames.size() << " audio frames for " << truth.size() << " simulated frames");
  frames.resize(truth.size());
  return ToObservations(frames, [&](double time) {
    const auto k = static_cast<size_t>(std::lround(time * scenario.frame_rate));
    return truth[std::min(k, truth.size() - 1)].world_T_array;
  });
}

// For a frame whose estimate is off by more than kFarError: whether the
// frame's ray paths favour the source's neighbourhood over the estimate's.
// Each side is scored by its best point within kNearSource (the cones'
// kernels are sharp, and the directions' errors move the paths' meeting
// point off the source, so neither point itself is the one to compare): a
// grid of kNearStep over the ball, then a pattern search from its best point
// down to steps of kNearStep / 8. The source's best less the estimate's.
constexpr double kNearSource = 0.5;  // m
constexpr double kNearStep = 0.1;    // m

double BestNear(const FrameScore& score, const Eigen::Vector3d& centre) {
  Eigen::Vector3d best_point = centre;
  double best = score(centre);
  const int reach = static_cast<int>(std::round(kNearSource / kNearStep));
  for (int i = -reach; i <= reach; ++i) {
    for (int j = -reach; j <= reach; ++j) {
      for (int k = -reach; k <= reach; ++k) {
        const Eigen::Vector3d offset = kNearStep * Eigen::Vector3d(i, j, k);
        if (offset.norm() > kNearSource) continue;
        const double value = score(centre + offset);
        if (value > best) {
          best = value;
          best_point = centre + offset;
        }
      }
    }
  }
  // From the grid's best, within the same ball.
  score.Ascend(best_point, kNearSource - (best_point - centre).norm(), kNearStep / 2.0,
               kNearStep / 8.0, &best);
  return best;
}

double TruthLead(const FrameScore& score, const Eigen::Vector3d& source,
                 const Eigen::Vector3d& estimate) {
  return BestNear(score, source) - BestNear(score, estimate);
}

// Localizes one rendered run at one maximum order and scores each frame.
std::vector<FrameRecord> LocalizeRun(const sim::Scenario& scenario, const Rendered& rendered,
                                     int order, const LocalizerOptions& base) {
  LocalizerOptions options = base;
  options.tracer.max_order = order;
  options.seed = rendered.seed;
  Localizer localizer(*rendered.map, options);

  std::vector<FrameRecord> records;
  records.reserve(rendered.observations.size());
  for (size_t k = 0; k < rendered.observations.size(); ++k) {
    const Observation& observation = rendered.observations[k];
    const TruthFrame& truth = rendered.truth[k];
    FrameRecord record;
    record.scenario = rendered.label;
    record.seed = rendered.seed;
    record.order = order;
    record.frame = observation.frame;
    record.time = observation.time;
    record.estimate = localizer.ProcessFrame(observation);
    if (!truth.sources.empty()) {
      record.truth = truth.sources.front().position;
      record.active = truth.sources.front().active;
    }
    if (record.estimate.position) {
      record.error = (*record.estimate.position - record.truth).norm();
      if (!truth.sources.empty() && record.error > kFarError) {
        if (const std::optional<FrameScore> score = localizer.LastFrameScore()) {
          record.truth_lead = TruthLead(*score, record.truth, *record.estimate.position);
        }
      }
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

// The angle between two unit vectors, degrees.
double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

double Mean(const std::vector<double>& values) {
  double sum = 0.0;
  for (double v : values) sum += v;
  return values.empty() ? 0.0 : sum / values.size();
}

// Per signal of a frame: whether it is near a path of order <= the
// spurious bound in direction and, aligned, in time (ScoreDirections); no
// value for a signal without a delay.
std::vector<std::optional<bool>> TimedMatches(const Observation& o, const TruthFrame& t) {
  // Each signal's candidate offsets: path delay - reported delay, for the
  // paths near it in direction.
  std::vector<std::vector<double>> offsets(o.signals.size());
  for (size_t i = 0; i < o.signals.size(); ++i) {
    if (!o.signals[i].delay) continue;
    for (const PathTruth& path : t.paths) {
      if (path.order > kSpuriousMaxOrder) continue;
      if (AngleDeg(o.signals[i].direction_array, path.direction_array) > kMatchAngleDeg) continue;
      offsets[i].push_back(path.delay - *o.signals[i].delay);
    }
  }
  const auto agrees = [&](size_t i, double offset) {
    return std::any_of(offsets[i].begin(), offsets[i].end(),
                       [&](double c) { return std::abs(c - offset) <= kMatchDelay; });
  };
  // The alignment most signals agree with (the smallest such offset, for
  // ties): every candidate in offset order, with a window of +-kMatchDelay
  // about it counting the distinct signals inside, so a frame of thousands
  // of signals and paths (the `ideal` front end at a high order) costs
  // n log n, not n^2.
  std::vector<std::pair<double, size_t>> all;
  for (size_t i = 0; i < offsets.size(); ++i) {
    for (double c : offsets[i]) all.push_back({c, i});
  }
  std::sort(all.begin(), all.end());
  std::vector<int> in_window(offsets.size(), 0);
  int distinct = 0, best_count = 0;
  double best = 0.0;
  size_t lo = 0, hi = 0;
  for (const auto& entry : all) {
    const double centre = entry.first;
    while (hi < all.size() && all[hi].first <= centre + kMatchDelay) {
      distinct += in_window[all[hi].second]++ == 0;
      ++hi;
    }
    while (all[lo].first < centre - kMatchDelay) {
      distinct -= --in_window[all[lo].second] == 0;
      ++lo;
    }
    if (distinct > best_count) {
      best_count = distinct;
      best = centre;
    }
  }
  std::vector<std::optional<bool>> matches(o.signals.size());
  for (size_t i = 0; i < o.signals.size(); ++i) {
    if (o.signals[i].delay) matches[i] = best_count > 0 && agrees(i, best);
  }
  return matches;
}

}  // namespace

std::string RunLabel(const sim::Scenario& scenario, bool audio) {
  return scenario.file.stem().string() + (audio ? ".audio" : "");
}

DirectionScoreRow ScoreDirections(const std::string& label,
                                  const std::vector<std::vector<Observation>>& observations,
                                  const std::vector<std::vector<TruthFrame>>& truth,
                                  const std::vector<double>& noise_floors) {
  RASSL_CHECK(observations.size() == truth.size());
  RASSL_CHECK(noise_floors.empty() || noise_floors.size() == truth.size());
  DirectionScoreRow row;
  row.scenario = label;
  std::vector<double> errors;
  std::vector<double> direct_errors;
  std::vector<double> delay_errors;
  std::vector<double> delay_errors_above_floor;
  int frames_with_direct = 0, direct_found = 0, first_is_direct = 0, matched = 0;
  int spurious = 0, frames_with_directions = 0, strongest_spurious = 0;
  int timed = 0, spurious_timed = 0, frames_timed = 0, strongest_spurious_timed = 0;
  for (size_t run = 0; run < truth.size(); ++run) {
    RASSL_CHECK(observations[run].size() == truth[run].size());
    // An arrival counts above the floor from this path energy up.
    const double loud_energy =
        noise_floors.empty() ? 0.0 : noise_floors[run] * std::pow(10.0, kDelayFloorMarginDb / 10.0);
    for (size_t k = 0; k < truth[run].size(); ++k) {
      const TruthFrame& t = truth[run][k];
      const Observation& o = observations[run][k];
      if (t.sources.empty() || !t.sources.front().active || t.paths.empty()) continue;
      ++row.frames;

      // Each reported direction against its nearest true path (and the
      // nearest of order <= kSpuriousMaxOrder).
      std::vector<const PathTruth*> nearest_path;
      for (const Signal& signal : o.signals) {
        double nearest = 180.0, nearest_low = 180.0;
        const PathTruth* best = nullptr;
        for (const PathTruth& path : t.paths) {
          const double a = AngleDeg(signal.direction_array, path.direction_array);
          if (a < nearest) {
            nearest = a;
            best = &path;
          }
          if (path.order <= kSpuriousMaxOrder) nearest_low = std::min(nearest_low, a);
        }
        errors.push_back(nearest);
        matched += nearest <= kMatchAngleDeg;
        spurious += nearest_low > kMatchAngleDeg;
        nearest_path.push_back(nearest <= kMatchAngleDeg ? best : nullptr);
        if (&signal == &o.signals.front()) {
          ++frames_with_directions;
          strongest_spurious += nearest_low > kMatchAngleDeg;
        }
      }

      // Spurious in direction or time.
      const std::vector<std::optional<bool>> timed_match = TimedMatches(o, t);
      for (size_t i = 0; i < timed_match.size(); ++i) {
        if (!timed_match[i]) continue;
        ++timed;
        spurious_timed += !*timed_match[i];
        if (i == 0) {
          ++frames_timed;
          strongest_spurious_timed += !*timed_match[i];
        }
      }

      // Delays against the path of the first-reported arrival.
      const PathTruth* reference = nullptr;
      for (size_t i = 0; i < o.signals.size(); ++i) {
        if (o.signals[i].delay && *o.signals[i].delay == 0.0) reference = nearest_path[i];
      }
      for (size_t i = 0; reference && i < o.signals.size(); ++i) {
        if (!o.signals[i].delay || !nearest_path[i]) continue;
        const double truth_delay = nearest_path[i]->delay - reference->delay;
        const double error = std::abs(*o.signals[i].delay - truth_delay);
        delay_errors.push_back(error);
        if (nearest_path[i]->energy >= loud_energy && reference->energy >= loud_energy) {
          delay_errors_above_floor.push_back(error);
        }
      }

      // The direct path (order 0), when there is one, against the reports.
      const auto direct = std::find_if(t.paths.begin(), t.paths.end(),
                                       [](const PathTruth& p) { return p.order == 0; });
      if (direct == t.paths.end()) continue;
      ++frames_with_direct;
      double nearest = 180.0;
      for (const Signal& signal : o.signals) {
        nearest = std::min(nearest, AngleDeg(signal.direction_array, direct->direction_array));
      }
      if (!o.signals.empty()) direct_errors.push_back(nearest);
      direct_found += nearest <= kMatchAngleDeg;
      first_is_direct += !o.signals.empty() && AngleDeg(o.signals.front().direction_array,
                                                        direct->direction_array) <= kMatchAngleDeg;
    }
  }
  row.directions = static_cast<int>(errors.size());
  if (!errors.empty()) {
    row.error_mean_deg = Mean(errors);
    row.error_median_deg = *Percentile(errors, 50.0);
    row.error_p90_deg = *Percentile(errors, 90.0);
    row.matched = static_cast<double>(matched) / errors.size();
    row.spurious = static_cast<double>(spurious) / errors.size();
  }
  if (frames_with_directions > 0) {
    row.strongest_spurious = static_cast<double>(strongest_spurious) / frames_with_directions;
  }
  row.timed = timed;
  if (timed > 0) row.spurious_timed = static_cast<double>(spurious_timed) / timed;
  if (frames_timed > 0) {
    row.strongest_spurious_timed = static_cast<double>(strongest_spurious_timed) / frames_timed;
  }
  if (frames_with_direct > 0) {
    row.direct_found = static_cast<double>(direct_found) / frames_with_direct;
    row.first_is_direct = static_cast<double>(first_is_direct) / frames_with_direct;
  }
  row.direct_error_mean_deg = Mean(direct_errors);
  if (!direct_errors.empty()) row.direct_error_median_deg = *Percentile(direct_errors, 50.0);
  const auto within_0_2ms = [](const std::vector<double>& sample) {
    return static_cast<double>(
               std::count_if(sample.begin(), sample.end(), [](double e) { return e <= 2e-4; })) /
           static_cast<double>(sample.size());
  };
  row.delays = static_cast<int>(delay_errors.size());
  if (!delay_errors.empty()) {
    row.delay_error_median = *Percentile(delay_errors, 50.0);
    row.delay_error_p90 = *Percentile(delay_errors, 90.0);
    row.delay_within_0_2ms = within_0_2ms(delay_errors);
  }
  row.delays_above_floor = static_cast<int>(delay_errors_above_floor.size());
  if (!delay_errors_above_floor.empty()) {
    row.delay_above_floor_error_median = *Percentile(delay_errors_above_floor, 50.0);
    row.delay_above_floor_error_p90 = *Percentile(delay_errors_above_floor, 90.0);
    row.delay_above_floor_within_0_2ms = within_0_2ms(delay_errors_above_floor);
  }
  return row;
}

std::vector<ScoreRow> ScoreFrames(
    const std::vector<FrameRecord>& frames,
    const std::vector<std::pair<std::string, const sim::Scenario*>>& labels) {
  std::vector<ScoreRow> rows;
  std::set<int> orders;
  for (const FrameRecord& record : frames) orders.insert(record.order);

  for (const auto& [name, scenario] : labels) {
    std::vector<std::string> windows = {"all"};
    for (const sim::TimeWindow& window : scenario->windows) windows.push_back(window.name);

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
        int inside = 0, truth_higher = 0;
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
            if (record->error > kFarError && record->truth_lead) {
              ++row.far_frames;
              truth_higher += *record->truth_lead > 0.0;
            } else if (record->error > kFarError) {
              ++row.far_carried;
            }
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
        if (row.far_frames > 0) {
          row.far_truth_higher = static_cast<double>(truth_higher) / row.far_frames;
        }
        rows.push_back(row);
      }
    }
  }
  return rows;
}

EvaluationResult RunEvaluation(const EvaluationOptions& options,
                               const std::function<void(int, int)>& progress) {
  RASSL_CHECK(options.directions || options.audio);
  // Load every scenario first, so a bad one fails before any work.
  std::vector<sim::Scenario> scenarios;
  std::vector<std::unique_ptr<sim::Simulator>> simulators;
  for (const auto& path : options.scenarios) {
    scenarios.push_back(sim::LoadScenario(path));
    simulators.push_back(std::make_unique<sim::Simulator>(scenarios.back()));
  }

  // Render every scenario x seed (each run is parallel inside), through each
  // front end asked for; the map and truth are shared by both.
  std::vector<Rendered> rendered;
  std::vector<std::pair<std::string, const sim::Scenario*>> labels;
  for (size_t s = 0; s < scenarios.size(); ++s) {
    if (options.directions) labels.emplace_back(RunLabel(scenarios[s], false), &scenarios[s]);
    if (options.audio) labels.emplace_back(RunLabel(scenarios[s], true), &scenarios[s]);
    for (int i = 0; i < options.seeds; ++i) {
      const uint64_t seed = scenarios[s].seed + static_cast<uint64_t>(i);
      const std::vector<sim::SimulatedFrame> frames = simulators[s]->Run(seed);
      Rendered run;
      run.scenario = s;
      run.seed = seed;
      run.map = std::make_shared<const VoxelMap>(simulators[s]->RenderMap(seed));
      for (const auto& frame : frames) run.truth.push_back(frame.truth);
      if (options.audio) {
        Rendered audio = run;
        audio.label = RunLabel(scenarios[s], true);
        audio.observations = AudioObservations(scenarios[s], *simulators[s], seed, options.doa,
                                               run.truth, audio.noise_floor_energy);
        rendered.push_back(std::move(audio));
      }
      if (options.directions) {
        run.label = RunLabel(scenarios[s], false);
        for (const auto& frame : frames) run.observations.push_back(frame.observation);
        rendered.push_back(std::move(run));
      }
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
  result.rows = ScoreFrames(result.frames, labels);
  for (const auto& [label, scenario] : labels) {
    std::vector<std::vector<Observation>> observations;
    std::vector<std::vector<TruthFrame>> truth;
    std::vector<double> noise_floors;
    for (const Rendered& run : rendered) {
      if (run.label != label) continue;
      observations.push_back(run.observations);
      truth.push_back(run.truth);
      noise_floors.push_back(run.noise_floor_energy);
    }
    result.direction_rows.push_back(ScoreDirections(label, observations, truth, noise_floors));
  }
  for (const Rendered& run : rendered) {
    if (run.seed != scenarios[run.scenario].seed) continue;
    ScenarioSample sample;
    sample.label = run.label;
    sample.scenario = scenarios[run.scenario];
    sample.observations = run.observations;
    sample.truth = run.truth;
    sample.map = *run.map;
    result.samples.push_back(std::move(sample));
  }
  return result;
}

}  // namespace rassl::tools
