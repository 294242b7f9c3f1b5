// `rassl evaluate`: simulate + localize + score, in process, for every
// scenario x seed x maximum reflection order (issue 4). Each run is
// deterministic for its seed; runs are spread over the cores.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/estimate.h"
#include "core/localizer.h"
#include "core/metrics.h"
#include "core/observation.h"
#include "core/truth.h"
#include "core/voxel_map.h"
#include "sim/scenario.h"

namespace rassl::tools {

struct EvaluationOptions {
  std::vector<std::filesystem::path> scenarios;
  int seeds = 3;  // seeds scenario.seed, scenario.seed + 1, ...
  std::vector<int> orders = {0, 1, 2, 3, 4};
  LocalizerOptions localizer;  // max_order is set per run from `orders`
};

// One frame of one run, scored against source 0 (the scenarios have one).
struct FrameRecord {
  std::string scenario;
  uint64_t seed = 0;
  int order = 0;
  int64_t frame = 0;
  double time = 0.0;
  bool active = false;  // the source sounded in this frame
  Eigen::Vector3d truth = Eigen::Vector3d::Zero();
  Estimate estimate;
  double error = 0.0;                // m; meaningful only with an estimate
  bool inside_95 = false;            // truth inside the 95% ellipsoid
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
};

// What one scenario needs for the pictures: its first seed's data.
struct ScenarioSample {
  sim::Scenario scenario;
  std::vector<Observation> observations;
  std::vector<TruthFrame> truth;
  VoxelMap map{0.1};
};

struct EvaluationResult {
  std::vector<FrameRecord> frames;
  std::vector<ScoreRow> rows;
  std::vector<ScenarioSample> samples;
};

// progress(done, total) is called after every finished run.
EvaluationResult RunEvaluation(const EvaluationOptions& options,
                               const std::function<void(int, int)>& progress);

// Scores frame records grouped by scenario, window and order.
std::vector<ScoreRow> ScoreFrames(const std::vector<FrameRecord>& frames,
                                  const std::vector<sim::Scenario>& scenarios);

}  // namespace rassl::tools
