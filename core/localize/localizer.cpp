// Frame-by-frame reflection-aware localization (An et al., ICRA 2018, Sec. IV):
// inverse ray tracing of each frame's signals, then Monte Carlo localization
// over the ray paths with particles that persist across frames.
#include "core/localize/localizer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <tuple>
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

// The frame's signals in one order, whatever order the front end wrote them
// in: strongest first, ties by direction, then by frequency. The particle
// draws follow the signals' order, so without it the estimate depended on
// that order as on a seed: `rassl doa` reordering the same four directions
// moved single seeds of the audio benchmarks by 0.3-1.5 m, both ways (behind
// the partition seed 106 0.26 -> 1.71 m, seed 107 1.57 -> 0.66 m). Taken in
// this order (`rassl evaluate --front-end audio`, order 4, mean; against the
// order of 2026-12-24's morning, when `rassl doa` wrote its directions by
// score): 10 seeds of the classroom's hidden benchmark 0.328 -> 0.381 m (two
// seeds onto a wrong fix for a while), of behind_partition with the
// classroom's [audio] table 0.374 -> 0.275 m, the shipped behind_partition
// 0.717 m both; the audio suites 0.798 -> 0.792 m (standard) and 0.547 ->
// 0.583 m (seed 4242). The `paper` model writes its signals strongest first,
// so its results do not change.
Observation InCanonicalOrder(const Observation& observation) {
  Observation canonical = observation;
  const auto key = [](const Signal& s) {
    return std::make_tuple(-s.energy, s.direction_array.x(), s.direction_array.y(),
                           s.direction_array.z(), s.frequency);
  };
  std::stable_sort(canonical.signals.begin(), canonical.signals.end(),
                   [&](const Signal& a, const Signal& b) { return key(a) < key(b); });
  return canonical;
}

}  // namespace

// The challenger's test (LocalizerOptions::challenge_evidence): both means
// are scored at one width, not at their clouds' own sigma_w (each shrinks
// with its cloud), and a small one, so that the score is the rays' cones'
// (3 degrees are 0.26 m at 5 m); 0.1 m measured the same (with the first,
// run-of-wins rule: hidden 0.48 m, partition 0.25 m, either width).
constexpr double kChallengeSigmaW = 0.05;  // m
// The evidence starts again where the challenger's mean moves by this (the
// cones' width a few metres out).
constexpr double kChallengeRadius = 0.5;  // m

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
  } else if (!std::isfinite(challenge_evidence) || challenge_evidence < 0.0 ||
             challenge_evidence > kMaxChallengeEvidence) {
    out << "challenge_evidence must be in [0, " << kMaxChallengeEvidence << "], got "
        << challenge_evidence;
  } else if (!std::isfinite(challenge_drift) || challenge_drift < 0.0 ||
             challenge_drift > kMaxChallengeEvidence) {
    out << "challenge_drift must be in [0, " << kMaxChallengeEvidence << "], got "
        << challenge_drift;
  }
  return out.str();
}

Localizer::Localizer(const VoxelMap& map, const LocalizerOptions& options)
    : options_(options),
      bounds_(map.Bounds()),
      tracer_(map, options.tracer),
      filter_(options.filter),
      challenger_(options.filter),
      rng_(options.seed),
      challenger_rng_(options.seed ^ 0x9e3779b97f4a7c15ULL) {  // another stream than rng_'s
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
  const Observation canonical = InCanonicalOrder(observation);
  std::vector<RayPath> paths;
  if (!canonical.signals.empty()) paths = tracer_.TraceObservation(canonical);
  return Update(canonical, std::move(paths), start_ms);
}

Estimate Localizer::ProcessPaths(const Observation& observation, std::vector<RayPath> paths) {
  const double start_ms = NowMs();
  CheckArrayInsideMap(observation);
  return Update(observation, std::move(paths), start_ms);
}

void Localizer::Challenge(const std::vector<RayPath>& pooled, FilterSummary& summary) {
  // A fresh cloud on the rays, run on the same paths; its mean against the
  // tracked mean by the robust log-likelihood at one width, the evidence
  // summed over frames as a CUSUM test (Page, 1954): each frame adds the
  // challenger's lead less the drift, the sum never falls below 0, and it
  // starts again where the challenger's mean moves (a source persists, a
  // chance crossing of a frame's rays moves).
  //
  // Measured (2026-12-24; `rassl evaluate`, mean 3D error over the frames
  // with an estimate, off -> on). Chosen on the audio chain's classroom
  // hidden, hidden/behind_partition and obstacles/hidden_obstacles (10
  // seeds each, order 4) and the `paper` standard suite: first a run of
  // wins instead of a sum, 3 frames at a margin of 1 (hidden 0.75 -> 0.48 m,
  // partition 1.05 -> 0.25 m, but the clean seeds 105 / 106 0.21 / 0.41 ->
  // 0.60 / 1.30 m: a mirror-image point beat the true one three frames
  // running), 2 frames worse, 5 / 8 frames kept seed 113's wrong fix (4.3
  // m); then the sum, drift / threshold 1 / 3, 1 / 6, 0.5 / 6, 1.5 / 6, 2 /
  // 4, 2 / 6, 2 / 10, 3 / 6: hidden 0.90, 0.51, 0.59, 0.41, 0.53, 0.35,
  // 0.34, 0.33 m; partition 0.52, 0.32, 0.35, 0.32, 0.31, 0.26, 0.38, 0.37
  // m. 2 / 6 then lost on the held-out `paper` suite of seed 2019 (0.892 ->
  // 0.910 m; line of sight moving 0.49 -> 0.60 m, occluded static 0.51 ->
  // 0.62 m), 3 / 6 did not (0.887 m), so 3 / 6. With it: the `paper`
  // standard suite 0.985 -> 0.983 m, seed 777's 0.855 -> 0.847 m; the audio
  // chain on the standard suite 0.833 -> 0.798 m (around the corner moving
  // 2.70 -> 2.36 m), on seed 4242's the same (0.547 m); no category of the
  // four suites lost more than 0.01 m. The nine audio scenes (3 seeds) give
  // the same figures. The cost: a second filter run a frame, latency 1.4 ->
  // 3.8 ms mean on the hidden benchmark (99th percentile 5.6 -> 34 ms).
  if (options_.challenge_evidence == 0.0 ||
      options_.filter.likelihood != LikelihoodModel::kRobust) {
    return;
  }
  if (!challenger_.InitializeAlongRays(pooled, challenger_rng_)) return;
  const FilterSummary fresh = challenger_.Run(pooled, challenger_rng_, /*predict_first=*/false);
  if (fresh.termination != FilterTermination::kConverged) {
    challenger_evidence_ = 0.0;
    return;
  }
  const FrameScore score(MakeSegmentSet(pooled, options_.filter.near_field_radius),
                         options_.filter);
  const double lead = score(fresh.mean) - score(summary.mean);
  if ((fresh.mean - challenger_point_).norm() >= kChallengeRadius) challenger_evidence_ = 0.0;
  challenger_evidence_ = std::max(0.0, challenger_evidence_ + lead - options_.challenge_drift);
  challenger_point_ = fresh.mean;
  if (challenger_evidence_ < options_.challenge_evidence) return;
  std::swap(filter_, challenger_);
  summary = fresh;
  challenger_evidence_ = 0.0;
}

double FrameScore::operator()(const Eigen::Vector3d& point) const {
  return ReferenceRobustLogLikelihood(point, segments_, kChallengeSigmaW, options_);
}

Eigen::Vector3d FrameScore::Ascend(const Eigen::Vector3d& start, double radius, double first_step,
                                   double last_step, double* value) const {
  Eigen::Vector3d best_point = start;
  double best = (*this)(start);
  for (double step = first_step; step >= last_step; step /= 2.0) {
    for (bool moved = true; moved;) {
      moved = false;
      for (int axis = 0; axis < 3; ++axis) {
        for (double sign : {-1.0, 1.0}) {
          const Eigen::Vector3d p = best_point + sign * step * Eigen::Vector3d::Unit(axis);
          if ((p - start).norm() > radius) continue;
          const double v = (*this)(p);
          if (v > best) {
            best = v;
            best_point = p;
            moved = true;
          }
        }
      }
    }
  }
  if (value != nullptr) *value = best;
  return best_point;
}

std::optional<FrameScore> Localizer::LastFrameScore() const {
  // The pool is as the last update left it, so its paths are the ones the
  // filter ran on (their segments built again here: only a diagnosis pays).
  if (!scored_update_) return std::nullopt;
  return FrameScore(MakeSegmentSet(Pooled(), options_.filter.near_field_radius), options_.filter);
}

std::vector<RayPath> Localizer::Pooled() const {
  std::vector<RayPath> pooled;
  for (const auto& frame_paths : pool_) {
    pooled.insert(pooled.end(), frame_paths.begin(), frame_paths.end());
  }
  return pooled;
}

Estimate Localizer::Update(const Observation& observation, std::vector<RayPath> paths,
                           double start_ms) {
  Estimate estimate;
  estimate.frame = observation.frame;
  estimate.time = observation.time;
  scored_update_ = false;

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
  const std::vector<RayPath> pooled = Pooled();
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
  FilterSummary summary = filter_.Run(pooled, rng_, predict_first);
  if (predict_first && summary.termination != FilterTermination::kNoPaths) {
    Challenge(pooled, summary);
  }
  if (summary.termination == FilterTermination::kNoPaths) return report_without_update();
  scored_update_ = true;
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
