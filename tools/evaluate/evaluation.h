// `rassl evaluate`: simulate + localize + score, in process, for every
// scenario x seed x maximum reflection order (issue 4), through one or both
// front ends: the direction-level model of the scenario's [front_end], and
// the audio chain (rendered microphone signals, then rassl's own direction
// finder, core/doa/doa.h; issue 5). Each run is deterministic for its seed; runs
// are spread over the cores.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/doa/doa.h"
#include "core/estimate.h"
#include "core/localize/localizer.h"
#include "core/localize/metrics.h"
#include "core/observation.h"
#include "core/truth.h"
#include "core/voxel_map.h"
#include "sim/scenario/scenario.h"

namespace rassl::tools {

struct EvaluationOptions {
  std::vector<std::filesystem::path> scenarios;
  int seeds = 3;  // seeds scenario.seed, scenario.seed + 1, ...
  std::vector<int> orders = {0, 1, 2, 3, 4};
  LocalizerOptions localizer;  // max_order is set per run from `orders`
  bool directions = true;      // run the direction-level front-end model
  bool audio = false;          // run the audio chain (scenario [audio], else its defaults)
  DoaOptions doa;              // frame_rate and speed_of_sound are set from each scenario
};

// The label of a scenario's runs through a front end: the scenario file's
// stem for the direction-level model, with ".audio" appended for the audio
// chain (the `scenario` column of the outputs).
std::string RunLabel(const sim::Scenario& scenario, bool audio);

// One frame of one run, scored against source 0 (the scenarios have one).
struct FrameRecord {
  std::string scenario;  // RunLabel
  uint64_t seed = 0;
  int order = 0;
  int64_t frame = 0;
  double time = 0.0;
  bool active = false;  // the source sounded in this frame
  Eigen::Vector3d truth = Eigen::Vector3d::Zero();
  Estimate estimate;
  double error = 0.0;      // m; meaningful only with an estimate
  bool inside_95 = false;  // truth inside the 95% ellipsoid
  // Where the estimate is off by more than kFarError and the filter ran this
  // frame: the best score (FrameScore) near the truth less the estimate's;
  // > 0, the frame's paths favour a point at the source (evaluation.cpp).
  std::optional<double> truth_lead;
  std::vector<std::string> windows;  // the scenario windows this frame lies in
};

// Scores of one scenario x window x order over all seeds.
struct ScoreRow {
  std::string scenario;
  std::string window;  // "all" or a scenario window's name
  int order = 0;
  int frames = 0;
  int frames_without_estimate = 0;
  ErrorStats error;
  double ellipsoid_coverage = 0.0;  // share of estimates whose 95% ellipsoid holds the truth
  double latency_mean_ms = 0.0;
  double latency_p99_ms = 0.0;
  int onsets = 0;                  // times the source started sounding
  int onsets_fixed = 0;            // ... after which a converged fix came
  double time_to_first_fix = 0.0;  // s, mean over fixed onsets
  // Frames off by more than kFarError that have a truth_lead, and the share
  // of them in which a point at the source scores higher than the estimate:
  // the search missed it. In the others the frame's paths (the directions,
  // the map, the likelihood) favour the wrong place.
  int far_frames = 0;
  double far_truth_higher = 0.0;
  // Frames off by more than kFarError with no truth_lead: no filter ran in
  // them (no direction came, or none was usable), so the estimate is one
  // carried from an earlier frame, neither search nor evidence.
  int far_carried = 0;
};

inline constexpr double kFarError = 1.0;  // m

// How well a front end's directions match the true arrival directions
// (truth.jsonl's paths), over the frames in which the source sounds, all
// seeds. A reported direction is matched to the nearest true path.
struct DirectionScoreRow {
  std::string scenario;         // RunLabel
  int frames = 0;               // frames in which the source sounds
  int directions = 0;           // directions reported in those frames
  double error_mean_deg = 0.0;  // angle to the nearest true path direction
  double error_median_deg = 0.0;
  double error_p90_deg = 0.0;
  double matched = 0.0;          // share of directions within kMatchAngleDeg of a true path
  double direct_found = 0.0;     // share of frames with a direct path in which it was reported
  double first_is_direct = 0.0;  // ... and was the first (strongest) direction
  double direct_error_mean_deg = 0.0;  // angle from the direct path to the nearest report
  double direct_error_median_deg = 0.0;
  // Spurious: a direction more than kMatchAngleDeg from every true path of
  // order <= kSpuriousMaxOrder.
  double spurious = 0.0;            // share of directions
  double strongest_spurious = 0.0;  // share of frames with directions whose first is spurious
  // Delays (signals that carry one): each matched direction's reported
  // delay against its nearest path's delay after the path nearest to the
  // frame's first-reported (delay 0) direction; both must be matched.
  int delays = 0;
  double delay_error_median = 0.0;  // s
  double delay_error_p90 = 0.0;     // s
  double delay_within_0_2ms = 0.0;  // share
  // The same for the arrivals at least kDelayFloorMarginDb above the sensor
  // noise floor (both the direction's path and the first-reported one's;
  // sim::AudioSummary::noise_floor_energy): every arrival where a run has
  // no sensor noise (the direction-level model).
  int delays_above_floor = 0;
  double delay_above_floor_error_median = 0.0;  // s
  double delay_above_floor_error_p90 = 0.0;     // s
  double delay_above_floor_within_0_2ms = 0.0;  // share
  // Spurious in direction or time (signals that carry a delay): no path of
  // order <= kSpuriousMaxOrder within kMatchAngleDeg whose delay, aligned
  // to the frame, is within kMatchDelay of the signal's. The frame's
  // alignment is the offset (path delay - reported delay) that most of its
  // signals agree with, so a phantom reported first does not shift the
  // others. A direction-only match can be a phantom that happens to lie
  // near a weak path (the classroom's hidden benchmark had one in most
  // frames); this one asks that the time agree too.
  int timed = 0;                          // directions with a delay, in those frames
  double spurious_timed = 0.0;            // share of them
  double strongest_spurious_timed = 0.0;  // share of frames whose first direction has a delay
};

// The highest order a true path may have to count against spurious directions.
inline constexpr int kSpuriousMaxOrder = 4;

// The angle within which a reported direction counts as finding a path.
inline constexpr double kMatchAngleDeg = 10.0;

// How far above the sensor noise floor an arrival must be for its delay to
// count in the delays scored above the floor (issue 10's target: within
// 0.2 ms for the arrivals at least 6 dB above the noise floor).
inline constexpr double kDelayFloorMarginDb = 6.0;

// The time within which an aligned delay counts as its path's (s): about
// twice the 90th percentile of `rassl doa`'s delay error where the source is
// in view (1.0-1.3 ms on the classroom's benchmarks, README); the `paper`
// model's delays are within 0.1 ms.
inline constexpr double kMatchDelay = 2e-3;

// What one scenario needs for the pictures: its first seed's data.
struct ScenarioSample {
  std::string label;  // RunLabel
  sim::Scenario scenario;
  std::vector<Observation> observations;
  std::vector<TruthFrame> truth;
  VoxelMap map{0.1};
};

struct EvaluationResult {
  std::vector<FrameRecord> frames;
  std::vector<ScoreRow> rows;
  std::vector<DirectionScoreRow> direction_rows;
  std::vector<ScenarioSample> samples;
};

// progress(done, total) is called after every finished run.
EvaluationResult RunEvaluation(const EvaluationOptions& options,
                               const std::function<void(int, int)>& progress);

// Scores frame records grouped by run label, window and order; `labels`
// pairs each label with its scenario (for the windows).
std::vector<ScoreRow> ScoreFrames(
    const std::vector<FrameRecord>& frames,
    const std::vector<std::pair<std::string, const sim::Scenario*>>& labels);

// Scores a front end's directions against the truth of the same frames.
// `noise_floors` holds each run's noise floor as a path energy
// (sim::AudioSummary::noise_floor_energy of source 0); empty, or 0 for a
// run, means no sensor noise.
DirectionScoreRow ScoreDirections(const std::string& label,
                                  const std::vector<std::vector<Observation>>& observations,
                                  const std::vector<std::vector<TruthFrame>>& truth,
                                  const std::vector<double>& noise_floors = {});

}  // namespace rassl::tools
