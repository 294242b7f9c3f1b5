// Frame-by-frame reflection-aware localization (An et al., ICRA 2018, Sec. IV):
// inverse ray tracing of each frame's signals, then Monte Carlo localization
// over the ray paths with particles that persist across frames.
#include "core/localize/localizer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <utility>

#include "core/air.h"
#include "core/check.h"
#include "core/error.h"

namespace rassl {
namespace {

double NowMs() {
  using Clock = std::chrono::steady_clock;
  return std::chrono::duration<double, std::milli>(Clock::now().time_since_epoch()).count();
}

// The estimate's covariance: the cloud's, grown by the likelihood's spread
// around the mean (zero for the paper's likelihood), see FilterSummary.
void FillFromSummary(const FilterSummary& summary, Estimate& estimate) {
  estimate.position = summary.mean;
  const Eigen::Matrix3d covariance = summary.covariance + summary.likelihood_covariance;
  estimate.covariance = covariance;
  estimate.generalized_variance = covariance.determinant();
}

// A delay longer than this (as a length) matches no ray of any map: it is kept
// at this value, an outlier for every point, so that no hostile delay (1e308
// s is a valid number) overflows the likelihood.
constexpr double kMaxDelayLength = 1e6;  // m

// Each path's share of its frame's strongest energy, and the front end's
// angular error and the arrival's delay (as a length, at the speed of sound)
// where the observation gives them.
void AttachSignalTerms(const Observation& observation, double speed_of_sound,
                       std::vector<RayPath>& paths) {
  double strongest = 0.0;
  for (const Signal& s : observation.signals) strongest = std::max(strongest, s.energy);
  for (RayPath& path : paths) {
    if (path.signal < 0 || path.signal >= static_cast<int>(observation.signals.size())) continue;
    const Signal& signal = observation.signals[path.signal];
    path.relative_energy = std::clamp(signal.energy / strongest, 1e-300, 1.0);
    path.direction_std_deg = std::min(signal.direction_std_deg.value_or(0.0), 90.0);
    path.delay_length =
        signal.delay ? std::min(speed_of_sound * *signal.delay, kMaxDelayLength) : -1.0;
  }
}

}  // namespace

std::string LocalizerOptions::Validate() const {
  std::string problem = tracer.Validate();
  if (!problem.empty()) return problem;
  problem = filter.Validate();
  if (!problem.empty()) return problem;
  std::ostringstream out;
  if (pool_frames < 1) {
    out << "pool_frames must be >= 1, got " << pool_frames;
  } else if (!std::isfinite(process_noise) || process_noise < 0.0) {
    out << "process_noise must be finite and >= 0, got " << process_noise;
  }
  return out.str();
}

Localizer::Localizer(const VoxelMap& map, const LocalizerOptions& options)
    : options_(options),
      bounds_(map.Bounds()),
      tracer_(map, options.tracer),
      filter_(options.filter),
      rng_(options.seed) {
  const std::string problem = options_.Validate();
  RASSL_CHECK_MSG(problem.empty(), problem);
  RASSL_CHECK(!map.empty());
}

void Localizer::CheckArrayInsideMap(const Observation& observation) const {
  // Bad input (bad-input.md, "observations"): the array outside the map.
  const Eigen::Vector3d& p = observation.world_T_array.position;
  if (!bounds_.contains(p)) {
    std::ostringstream out;
    out << "frame " << observation.frame << ": array position (" << p.x() << ", " << p.y() << ", "
        << p.z() << ") is outside the map's bounds (" << bounds_.min().x() << ", "
        << bounds_.min().y() << ", " << bounds_.min().z() << ") .. (" << bounds_.max().x() << ", "
        << bounds_.max().y() << ", " << bounds_.max().z() << ")";
    throw Error(out.str());
  }
}

Estimate Localizer::ProcessFrame(const Observation& observation) {
  const double start_ms = NowMs();
  CheckArrayInsideMap(observation);
  std::vector<RayPath> paths;
  if (!observation.signals.empty()) paths = tracer_.TraceObservation(observation);
  return Update(observation, std::move(paths), start_ms);
}

Estimate Localizer::ProcessPaths(const Observation& observation, std::vector<RayPath> paths) {
  const double start_ms = NowMs();
  CheckArrayInsideMap(observation);
  return Update(observation, std::move(paths), start_ms);
}

Estimate Localizer::Update(const Observation& observation, std::vector<RayPath> paths,
                           double start_ms) {
  Estimate estimate;
  estimate.frame = observation.frame;
  estimate.time = observation.time;

  // A silent frame leaves the particles alone and reports the last state,
  // its covariance grown by the process noise since the last update.
  auto report_without_update = [&]() {
    if (last_fix_ && last_summary_) {
      const double dt =
          std::max(0.0, observation.time - last_update_time_.value_or(observation.time));
      // The walk's variance, at most the map's diagonal squared (the source
      // is still in the map however long the silence).
      const double walk_variance = std::min(options_.process_noise * options_.process_noise * dt,
                                            bounds_.diagonal().squaredNorm());
      const Eigen::Matrix3d grown = last_summary_->covariance +
                                    last_summary_->likelihood_covariance +
                                    walk_variance * Eigen::Matrix3d::Identity();
      estimate.status = EstimateStatus::kTracking;
      estimate.position = last_summary_->mean;
      estimate.covariance = grown;
      estimate.generalized_variance = grown.determinant();
    } else {
      estimate.status = EstimateStatus::kNoSignal;
    }
    estimate.latency_ms = NowMs() - start_ms;
    return estimate;
  };
  // Pool the paths of the last K frames (a silent frame counts, with no
  // paths, so paths from before a silence never mix with new ones).
  AttachSignalTerms(observation, SpeedOfSound(options_.tracer.air), paths);
  // Delays count from their own frame's first arrival: only the frame being
  // localized ties its signals together by time.
  for (std::vector<RayPath>& earlier : pool_) {
    for (RayPath& path : earlier) path.delay_length = -1.0;
  }
  pool_.push_back(std::move(paths));
  while (static_cast<int>(pool_.size()) > options_.pool_frames) pool_.pop_front();
  if (observation.signals.empty()) return report_without_update();
  std::vector<RayPath> pooled;
  for (const auto& frame_paths : pool_)
    pooled.insert(pooled.end(), frame_paths.begin(), frame_paths.end());
  estimate.paths = static_cast<int>(pooled.size());

  // Start the cloud (first update), or diffuse it by the process noise.
  bool predict_first = true;
  if (!filter_.initialized()) {
    predict_first = false;
    const bool on_rays = options_.filter.init == ParticleInit::kAlongRays &&
                         filter_.InitializeAlongRays(pooled, rng_);
    if (!on_rays) filter_.InitializeUniform(bounds_, rng_);
  } else if (last_update_time_) {
    // A walk wider than the map (a long silence, or a jump in the frame
    // times) leaves nothing of the old cloud: start again on the rays.
    const double dt = std::max(0.0, observation.time - *last_update_time_);
    const double walk = options_.process_noise * std::sqrt(dt);
    if (walk <= bounds_.diagonal().norm()) {
      filter_.Diffuse(walk, rng_);
    } else if (!filter_.InitializeAlongRays(pooled, rng_)) {
      filter_.InitializeUniform(bounds_, rng_);
    }
  }

  // Run the filter on the pooled paths.
  const FilterSummary summary = filter_.Run(pooled, rng_, predict_first);
  if (summary.termination == FilterTermination::kNoPaths) return report_without_update();
  last_update_time_ = observation.time;
  last_summary_ = summary;
  estimate.iterations = summary.iterations;
  FillFromSummary(summary, estimate);
  switch (summary.termination) {
    case FilterTermination::kConverged:
      estimate.status = EstimateStatus::kConverged;
      last_fix_ = summary;
      break;
    case FilterTermination::kMaxIterations:
      estimate.status = last_fix_ ? EstimateStatus::kTracking : EstimateStatus::kDiverged;
      break;
    case FilterTermination::kNoLikelihood:
    case FilterTermination::kNoPaths:
      estimate.status = EstimateStatus::kDiverged;
      break;
  }
  estimate.latency_ms = NowMs() - start_ms;
  return estimate;
}

}  // namespace rassl
