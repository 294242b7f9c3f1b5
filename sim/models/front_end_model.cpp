// The front-end model: what a steered-response-power direction-of-arrival
// front end such as ManyEars (Grondin et al. 2013) or ODAS (Grondin and
// Michaud 2019) reports of one frame's specular arrivals. The steps, in order:
//   (a) detection floor: arrivals more than detection_floor_db below the
//       strongest are not detected (<= 0: none dropped);
//   (b) merging: arrivals closer than merge_angle_deg are one beamformer peak.
//       Greedy from the strongest: each arrival not yet taken leads a group
//       of every weaker untaken arrival within the angle of the leader; the
//       group's direction is the energy-weighted mean direction, its energy
//       the sum, its frequency the leader's;
//   (c) misses: each detected arrival is lost with miss_probability;
//   (d) angular noise: the direction is drawn from a von Mises-Fisher
//       distribution about the true one, kappa = 2 / sigma^2 (sigma =
//       angular_noise_deg in radians), sampled exactly by Wood's algorithm
//       (Wood 1994, "Simulation of the von Mises Fisher distribution");
//   (e) energy noise: the energy is multiplied by 10^(N(0, energy_noise_db)/10);
//   (f) clutter: Poisson(clutter_rate) spurious directions, uniform on the
//       sphere, with energies uniform in dB from kClutterRangeDb below the
//       frame's strongest reported arrival up to it, at the frequency of the
//       strongest arrival, arriving at a time uniform over the reported
//       arrivals' span. A direction finder's spurious peaks (phantoms
//       between coherent arrivals, side lobes, reverberant peaks) come at
//       the level of the reflections it reports: rassl's own audio chain
//       reported 25-36% spurious directions, the strongest in 9-69% of
//       frames (issue 10). Drawn below the weakest arrival, as they were
//       before, the cap in (g) dropped every one of them;
//   (g) sort strongest first and keep at most max_directions (0: no cap);
//   (h) delays and spreads: each reported arrival's time (its path's delay)
//       gets N(0, delay_noise) added, and the reported delay is its time
//       after the earliest reported one (>= 0, the earliest 0);
//       with report_direction_std, direction_std_deg is angular_noise_deg
//       (what such a front end knows of its own error; omitted when 0). Off
//       by default: the localizer's own 3 degree cone was measured for this
//       model's 5 degree noise (README), and the model's 5 degrees in its
//       place took the hidden benchmark from 0.654 to 0.826 m (10 seeds,
//       tests/core/localize/localizer_scenes_slow_integration_test).
// A frame with no path, or no path with energy > 0, is silent: no clutter.
#include "sim/models/front_end_model.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/check.h"

namespace rassl::sim {
namespace {

// Spurious peaks come within this many dB below the strongest reported arrival.
constexpr double kClutterRangeDb = 10.0;

double DegToRad(double deg) { return deg * std::numbers::pi / 180.0; }

// The angle between two unit vectors, accurate also for small angles.
double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// Checks the spec's values: they were validated where they were read.
void CheckSpec(const FrontEndSpec& spec) {
  RASSL_CHECK_MSG(std::isfinite(spec.detection_floor_db), spec.detection_floor_db);
  RASSL_CHECK_MSG(spec.merge_angle_deg >= 0.0 && spec.merge_angle_deg <= 180.0,
                  spec.merge_angle_deg);
  RASSL_CHECK_GE(spec.max_directions, 0);
  RASSL_CHECK_MSG(spec.angular_noise_deg >= 0.0 && std::isfinite(spec.angular_noise_deg),
                  spec.angular_noise_deg);
  RASSL_CHECK_MSG(spec.energy_noise_db >= 0.0 && std::isfinite(spec.energy_noise_db),
                  spec.energy_noise_db);
  RASSL_CHECK_MSG(spec.miss_probability >= 0.0 && spec.miss_probability <= 1.0,
                  spec.miss_probability);
  RASSL_CHECK_MSG(spec.clutter_rate >= 0.0 && std::isfinite(spec.clutter_rate), spec.clutter_rate);
  RASSL_CHECK_MSG(spec.delay_noise >= 0.0 && std::isfinite(spec.delay_noise), spec.delay_noise);
}

// The paths with energy > 0 as signals, strongest first (ties keep input order).
std::vector<Signal> AudibleArrivals(const std::vector<PathTruth>& paths) {
  std::vector<Signal> arrivals;
  for (const PathTruth& path : paths) {
    RASSL_CHECK_MSG(std::isfinite(path.energy) && path.energy >= 0.0, path.energy);
    RASSL_CHECK_MSG(path.direction_array.allFinite() && path.direction_array.norm() > 0.0,
                    path.direction_array.transpose());
    RASSL_CHECK_MSG(std::isfinite(path.frequency) && path.frequency > 0.0, path.frequency);
    if (path.energy == 0.0) continue;  // nothing reaches the microphones
    Signal s{path.direction_array.normalized(), path.energy, path.frequency};
    s.delay = path.delay;  // absolute until (h)
    arrivals.push_back(s);
  }
  std::stable_sort(arrivals.begin(), arrivals.end(),
                   [](const Signal& a, const Signal& b) { return a.energy > b.energy; });
  return arrivals;
}

// (a) Keeps the arrivals within floor_db of the strongest (sorted input).
std::vector<Signal> ApplyFloor(const std::vector<Signal>& sorted, double floor_db) {
  if (floor_db <= 0.0 || sorted.empty()) return sorted;
  const double threshold = sorted.front().energy * std::pow(10.0, -floor_db / 10.0);
  std::vector<Signal> kept;
  for (const Signal& s : sorted) {
    if (s.energy >= threshold) kept.push_back(s);
  }
  return kept;
}

// (b) Greedy merging from the strongest (sorted input), as described above.
std::vector<Signal> MergeClose(const std::vector<Signal>& sorted, double merge_angle_deg) {
  if (merge_angle_deg <= 0.0) return sorted;
  const double merge_angle = DegToRad(merge_angle_deg);
  // A dot product below this is surely farther than the merge angle (unit
  // vectors; the margin is far above its rounding): the exact atan2 angle is
  // needed only near the boundary. This pass is quadratic in the arrivals
  // (~100 paths a frame) and its atan2 calls were a third of a frame's
  // front-end time.
  const double surely_apart_cos = std::cos(merge_angle) - 1e-9;
  std::vector<bool> taken(sorted.size(), false);
  std::vector<Signal> merged;
  for (size_t i = 0; i < sorted.size(); ++i) {
    if (taken[i]) continue;
    const Signal& leader = sorted[i];
    Eigen::Vector3d weighted = leader.energy * leader.direction_array;
    double energy = leader.energy;
    for (size_t j = i + 1; j < sorted.size(); ++j) {
      if (taken[j]) continue;
      if (leader.direction_array.dot(sorted[j].direction_array) < surely_apart_cos) continue;
      if (AngleBetween(leader.direction_array, sorted[j].direction_array) >= merge_angle) continue;
      taken[j] = true;
      weighted += sorted[j].energy * sorted[j].direction_array;
      energy += sorted[j].energy;
    }
    // Nearly opposite arrivals (possible only for merge angles near 180
    // degrees) can cancel: keep the leader's direction then.
    const Eigen::Vector3d direction =
        weighted.norm() > 1e-12 * energy ? weighted.normalized() : leader.direction_array;
    Signal group{direction, energy, leader.frequency};
    group.delay = leader.delay;
    merged.push_back(group);
  }
  return merged;
}

// A direction uniform on the unit sphere (Archimedes: z uniform in [-1, 1]).
Eigen::Vector3d UniformDirection(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double z = 2.0 * unit(rng) - 1.0;
  const double phi = 2.0 * std::numbers::pi * unit(rng);
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

}  // namespace

double VonMisesFisherKappa(double angular_noise_deg) {
  RASSL_CHECK_MSG(angular_noise_deg > 0.0 && std::isfinite(angular_noise_deg), angular_noise_deg);
  const double sigma = DegToRad(angular_noise_deg);
  return 2.0 / (sigma * sigma);
}

Eigen::Vector3d SampleVonMisesFisher(const Eigen::Vector3d& mean, double kappa,
                                     std::mt19937_64& rng) {
  RASSL_CHECK_MSG(kappa > 0.0 && std::isfinite(kappa), kappa);
  RASSL_CHECK_MSG(std::abs(mean.norm() - 1.0) < 1e-9, mean.transpose());
  std::uniform_real_distribution<double> unit(0.0, 1.0);

  // The cosine w of the angle to the mean, by inverting its CDF in 3D:
  // w = 1 + log(u + (1 - u) e^{-2 kappa}) / kappa, u uniform in (0, 1].
  // 1 - w is computed directly so small angles (large kappa) keep precision.
  const double u = 1.0 - unit(rng);
  const double one_minus_w =
      std::clamp(-std::log(u + (1.0 - u) * std::exp(-2.0 * kappa)) / kappa, 0.0, 2.0);
  const double w = 1.0 - one_minus_w;
  const double sin_angle = std::sqrt(one_minus_w * (2.0 - one_minus_w));

  // The azimuth about the mean is uniform.
  const double phi = 2.0 * std::numbers::pi * unit(rng);
  const Eigen::Vector3d e1 = mean.unitOrthogonal();
  const Eigen::Vector3d e2 = mean.cross(e1);
  const Eigen::Vector3d d = w * mean + sin_angle * (std::cos(phi) * e1 + std::sin(phi) * e2);
  return d.normalized();
}

FrontEndResult ApplyFrontEndModelWithSummary(const std::vector<PathTruth>& paths,
                                             const FrontEndSpec& spec, std::mt19937_64& rng) {
  CheckSpec(spec);
  FrontEndResult result;
  FrontEndSummary& summary = result.summary;

  // The audible arrivals, strongest first; none is a silent frame.
  const std::vector<Signal> arrivals = AudibleArrivals(paths);
  summary.arrivals = static_cast<int>(arrivals.size());
  if (arrivals.empty()) return result;
  const double strongest_frequency = arrivals.front().frequency;

  // (a) The detection floor, then (b) merging of close arrivals.
  const std::vector<Signal> detected = ApplyFloor(arrivals, spec.detection_floor_db);
  summary.below_floor = static_cast<int>(arrivals.size() - detected.size());
  const std::vector<Signal> peaks = MergeClose(detected, spec.merge_angle_deg);
  summary.merged = static_cast<int>(detected.size() - peaks.size());

  // (c) Misses, (d) angular noise and (e) energy noise, peak by peak.
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double kappa =
      spec.angular_noise_deg > 0.0 ? VonMisesFisherKappa(spec.angular_noise_deg) : 0.0;
  std::vector<Signal>& signals = result.signals;
  for (const Signal& peak : peaks) {
    if (spec.miss_probability > 0.0 && unit(rng) < spec.miss_probability) {
      ++summary.missed;
      continue;
    }
    Signal s = peak;
    if (kappa > 0.0) s.direction_array = SampleVonMisesFisher(peak.direction_array, kappa, rng);
    if (spec.energy_noise_db > 0.0) {
      std::normal_distribution<double> error_db(0.0, spec.energy_noise_db);
      s.energy *= std::pow(10.0, error_db(rng) / 10.0);
    }
    signals.push_back(s);
  }

  // (f) Clutter, relative to the weakest reported peak (or, if every peak
  // was missed, the weakest detected one).
  if (spec.clutter_rate > 0.0) {
    const std::vector<Signal>& basis = signals.empty() ? peaks : signals;
    double reference = basis.front().energy;
    double first = *basis.front().delay, last = first;
    for (const Signal& s : basis) {
      reference = std::max(reference, s.energy);
      first = std::min(first, *s.delay);
      last = std::max(last, *s.delay);
    }
    std::poisson_distribution<int> count(spec.clutter_rate);
    const int n = count(rng);
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3d direction = UniformDirection(rng);
      const double below_db = kClutterRangeDb * unit(rng);
      Signal clutter{direction, reference * std::pow(10.0, -below_db / 10.0), strongest_frequency};
      clutter.delay = first + (last - first) * unit(rng);
      signals.push_back(clutter);
    }
    summary.clutter = n;
  }

  // (g) Strongest first, at most max_directions.
  std::stable_sort(signals.begin(), signals.end(),
                   [](const Signal& a, const Signal& b) { return a.energy > b.energy; });
  if (spec.max_directions > 0 && signals.size() > static_cast<size_t>(spec.max_directions)) {
    summary.capped = static_cast<int>(signals.size()) - spec.max_directions;
    signals.resize(spec.max_directions);
  }
  summary.reported = static_cast<int>(signals.size());

  // (h) Noisy arrival times as delays after the earliest; the spread.
  if (!signals.empty()) {
    if (spec.delay_noise > 0.0) {
      std::normal_distribution<double> error(0.0, spec.delay_noise);
      for (Signal& s : signals) *s.delay += error(rng);
    }
    double earliest = *signals.front().delay;
    for (const Signal& s : signals) earliest = std::min(earliest, *s.delay);
    for (Signal& s : signals) {
      s.delay = *s.delay - earliest;
      if (spec.report_direction_std && spec.angular_noise_deg > 0.0) {
        s.direction_std_deg = spec.angular_noise_deg;
      }
    }
  }
  return result;
}

std::vector<Signal> ApplyFrontEndModel(const std::vector<PathTruth>& paths,
                                       const FrontEndSpec& spec, std::mt19937_64& rng) {
  return ApplyFrontEndModelWithSummary(paths, spec, rng).signals;
}

}  // namespace rassl::sim
