// Monte Carlo localization of a sound source from acoustic ray paths (An et
// al., ICRA 2018, Sec. IV-B, Eqs. 5-8; Thrun et al., "Probabilistic Robotics",
// 2005, Table 4.4 for systematic resampling). See core/localize/particle_filter.h for
// the choices that go beyond the paper (shrinking prediction step, the sigma_w
// formula, the near-field radius, the all-zero-weight re-spread).
#include "core/localize/particle_filter.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <utility>

#include "core/check.h"

namespace rassl {

std::string_view ToString(ParticleInit init) {
  switch (init) {
    case ParticleInit::kUniform:
      return "uniform";
    case ParticleInit::kAlongRays:
      return "rays";
  }
  return "rays";
}

std::string_view ToString(LikelihoodModel model) {
  switch (model) {
    case LikelihoodModel::kPaper:
      return "paper";
    case LikelihoodModel::kRobust:
      return "robust";
  }
  return "robust";
}

std::string_view ToString(FilterTermination termination) {
  switch (termination) {
    case FilterTermination::kConverged:
      return "converged";
    case FilterTermination::kMaxIterations:
      return "max_iterations";
    case FilterTermination::kNoPaths:
      return "no_paths";
    case FilterTermination::kNoLikelihood:
      return "no_likelihood";
  }
  return "no_likelihood";
}

std::string ParticleFilterOptions::Validate() const {
  std::ostringstream out;
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (num_particles < 1) {
    out << "num_particles must be >= 1, got " << num_particles;
  } else if (!positive(sigma_s)) {
    out << "sigma_s must be finite and > 0, got " << sigma_s;
  } else if (!positive(sigma_s_scale)) {
    out << "sigma_s_scale must be finite and > 0, got " << sigma_s_scale;
  } else if (!positive(sigma_s_min) || sigma_s_min > sigma_s) {
    out << "sigma_s_min must be finite, > 0 and <= sigma_s, got " << sigma_s_min;
  } else if (!positive(sigma_w_scale)) {
    out << "sigma_w_scale must be finite and > 0, got " << sigma_w_scale;
  } else if (!positive(sigma_w_min)) {
    out << "sigma_w_min must be finite and > 0, got " << sigma_w_min;
  } else if (!positive(sigma_w_max) || sigma_w_max < sigma_w_min) {
    // Both named: a --sigma-w-min above the default maximum was reported as
    // a bad sigma_w_max of 1 (a hostile sweep).
    out << "sigma_w_max must be finite and >= sigma_w_min, got sigma_w_max " << sigma_w_max
        << " and sigma_w_min " << sigma_w_min;
  } else if (!positive(sigma_c)) {
    out << "sigma_c must be finite and > 0, got " << sigma_c;
  } else if (!(max_converged_std > 0.0)) {  // +inf allowed: the paper's criterion alone
    out << "max_converged_std must be > 0, got " << max_converged_std;
  } else if (max_iterations < 1) {
    out << "max_iterations must be >= 1, got " << max_iterations;
  } else if (!std::isfinite(near_field_radius) || near_field_radius < 0.0) {
    out << "near_field_radius must be finite and >= 0, got " << near_field_radius;
  } else if (!(direction_std_deg >= 0.0 && direction_std_deg <= 90.0)) {
    out << "direction_std_deg must be in [0, 90], got " << direction_std_deg;
  } else if (!(elevation_std_deg >= 0.0 && elevation_std_deg <= 90.0)) {
    out << "elevation_std_deg must be in [0, 90], got " << elevation_std_deg;
  } else if (!(outlier_share > 0.0 && outlier_share < 1.0)) {
    out << "outlier_share must be in (0, 1), got " << outlier_share;
  } else if (!(energy_exponent >= 0.0 && energy_exponent <= 4.0)) {
    out << "energy_exponent must be in [0, 4], got " << energy_exponent;
  } else if (!(energy_std_db >= 0.0 && energy_std_db <= 100.0)) {
    out << "energy_std_db must be in [0, 100], got " << energy_std_db;
  } else if (!(delay_std_m >= 0.0 && delay_std_m <= 100.0)) {
    out << "delay_std_m must be in [0, 100], got " << delay_std_m;
  }
  return out.str();
}

Ellipsoid ConfidenceEllipsoid(const Eigen::Vector3d& mean, const Eigen::Matrix3d& covariance) {
  // Principal axes of the covariance; radii at the chi-square 95% quantile.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  Ellipsoid ellipsoid;
  ellipsoid.center = mean;
  ellipsoid.axes = solver.eigenvectors();
  ellipsoid.radii = (kChiSquare3Dof95 * solver.eigenvalues().cwiseMax(0.0)).cwiseSqrt();
  return ellipsoid;
}

std::string FilterSummary::BriefReport() const {
  std::ostringstream out;
  out << ToString(termination) << " after " << iterations << " iterations, mean (" << mean.x()
      << ", " << mean.y() << ", " << mean.z() << ") m, GV " << generalized_variance << " m^6";
  if (respreads > 0) out << ", re-spread " << respreads << "x";
  return out.str();
}

namespace {

// A path's first segment, or a branch of it (core/localize/ray_path.h): where
// the near field applies.
bool StartsAtArray(const RaySegment& s) { return s.order == 0 && s.start_length == 0.0; }

}  // namespace

SegmentSet MakeSegmentSet(const std::vector<RayPath>& paths, double near_field_radius) {
  SegmentSet set;
  set.path_begin.push_back(0);
  for (const RayPath& path : paths) {
    RASSL_CHECK_MSG(path.relative_energy > 0.0 && path.relative_energy <= 1.0 &&
                        path.direction_std_deg >= 0.0 && path.direction_std_deg <= 90.0,
                    "signal " << path.signal << " relative energy " << path.relative_energy
                              << " direction std " << path.direction_std_deg);
    for (size_t k = 0; k < path.segments.size(); ++k) {
      const RaySegment& s = path.segments[k];
      RASSL_CHECK_MSG(s.origin.allFinite() && s.direction.allFinite() && std::isfinite(s.length) &&
                          std::isfinite(s.start_length) && s.start_length >= 0.0,
                      "segment " << k << " of signal " << path.signal << " origin "
                                 << s.origin.transpose() << " direction " << s.direction.transpose()
                                 << " length " << s.length << " start length " << s.start_length);
      set.ox.push_back(s.origin.x());
      set.oy.push_back(s.origin.y());
      set.oz.push_back(s.origin.z());
      set.dx.push_back(s.direction.x());
      set.dy.push_back(s.direction.y());
      set.dz.push_back(s.direction.z());
      // F: the foot must lie on the segment, and not in the array's near field.
      set.lo.push_back(StartsAtArray(s) ? near_field_radius : 0.0);
      set.hi.push_back(s.length);
      set.s0.push_back(s.start_length);
      set.log_amp.push_back(std::log(path.relative_energy) +
                            std::log(s.energy / path.segments.front().energy));
    }
    set.path_begin.push_back(static_cast<int>(set.ox.size()));
    set.relative_energy.push_back(path.relative_energy);
    set.direction_std_deg.push_back(path.direction_std_deg);
    RASSL_CHECK_MSG(std::isfinite(path.delay_length), "signal " << path.signal);
    set.delay_length.push_back(path.delay_length);
  }
  return set;
}

ParticleSet::ParticleSet(const std::vector<Eigen::Vector3d>& positions) : size_(positions.size()) {
  x_.resize(size_);
  y_.resize(size_);
  z_.resize(size_);
  for (size_t i = 0; i < size_; ++i) Set(i, positions[i]);
  Pad();
}

void ParticleSet::Set(size_t i, const Eigen::Vector3d& p) {
  x_[i] = p.x();
  y_[i] = p.y();
  z_[i] = p.z();
}

void ParticleSet::Resize(size_t n) {
  x_.resize(n);
  y_.resize(n);
  z_.resize(n);
  size_ = n;
  Pad();
}

void ParticleSet::Pad() {
  // Whole blocks for the weighting loop; the padding repeats the last particle.
  const size_t padded = (size_ + kParticleBlock - 1) / kParticleBlock * kParticleBlock;
  const double fx = size_ > 0 ? x_[size_ - 1] : 0.0;
  const double fy = size_ > 0 ? y_[size_ - 1] : 0.0;
  const double fz = size_ > 0 ? z_[size_ - 1] : 0.0;
  x_.resize(size_);
  y_.resize(size_);
  z_.resize(size_);
  x_.resize(padded, fx);
  y_.resize(padded, fy);
  z_.resize(padded, fz);
}

std::vector<Eigen::Vector3d> ParticleSet::Positions() const {
  std::vector<Eigen::Vector3d> out(size_);
  for (size_t i = 0; i < size_; ++i) out[i] = (*this)[i];
  return out;
}

Eigen::Vector3d ParticleSet::Mean() const {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < size_; ++i) sum += (*this)[i];
  return sum / static_cast<double>(size_);
}

Eigen::Matrix3d ParticleSet::Covariance(const Eigen::Vector3d& mean) const {
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < size_; ++i) {
    const Eigen::Vector3d d = (*this)[i] - mean;
    sum.noalias() += d * d.transpose();
  }
  return sum / static_cast<double>(size_);
}

// The weighting kernel: branch-free loops over blocks of particles that GCC
// vectorises at -O2 (checked with -fopt-info-vec), cloned for x86-64-v3
// (AVX2 + FMA) with a baseline fallback chosen at load time.
namespace {

constexpr int kBlock = ParticleSet::kParticleBlock;

// exp(x) for x <= ~0, branch-free so it vectorises: x = k ln2 + r with
// |r| <= ln2/2 (Cody-Waite split of ln2), exp(r) by its Taylor series to r^13
// (truncation < 1e-17 relative), 2^k built in the exponent bits. Below -708
// (where exp leaves the normal range) it returns exactly 0.
inline double ExpNonPositive(double x) {
  constexpr double kLog2e = 1.4426950408889634;
  constexpr double kLn2Hi = 6.93147180369123816490e-01;
  constexpr double kLn2Lo = 1.90821492927058770002e-10;
  constexpr double kShift = 6755399441055744.0;  // 1.5 * 2^52: rounds to an integer
  constexpr double kLowest = -708.0;
  // Selects by bit masks: a ?: on doubles stays a branch under -ftrapping-math.
  const int64_t underflow = -static_cast<int64_t>(x < kLowest);  // all ones below kLowest
  const double xc = std::bit_cast<double>((std::bit_cast<int64_t>(x) & ~underflow) |
                                          (std::bit_cast<int64_t>(kLowest) & underflow));
  const double t = xc * kLog2e + kShift;
  const double kf = t - kShift;
  const double r = (xc - kf * kLn2Hi) - kf * kLn2Lo;
  double p = 1.0 / 6227020800.0;  // 1/13!
  p = p * r + 1.0 / 479001600.0;
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;
  const int64_t k = std::bit_cast<int64_t>(t) - std::bit_cast<int64_t>(kShift);
  const double scale = std::bit_cast<double>(((k + 1023) << 52) & ~underflow);
  return p * scale;
}

// log(x) for x in [DBL_MIN, 1e300], branch-free so it vectorises: x = 2^e m
// with m in [sqrt(1/2), sqrt(2)), log m = 2 atanh(z), z = (m - 1) / (m + 1),
// |z| <= 0.172, by its odd series to z^21 (truncation < 1e-17 relative). Only
// unsigned shifts, masks and double arithmetic, which AVX2 has for 64-bit
// lanes: the exponent field becomes a double by the 2^52 trick, not by an
// int64 -> double conversion (which AVX2 lacks).
inline double LogPositive(double x) {
  constexpr double kLn2 = 0.6931471805599453;
  constexpr uint64_t kMantissa = (uint64_t{1} << 52) - 1;
  constexpr uint64_t kExponentOne = uint64_t{1023} << 52;
  constexpr double kTwo52 = 4503599627370496.0;
  const uint64_t bits = std::bit_cast<uint64_t>(x);
  // The exponent field (0..2047) as a double: its bits under the mantissa of 2^52.
  const double field =
      std::bit_cast<double>((bits >> 52) | std::bit_cast<uint64_t>(kTwo52)) - kTwo52;
  // m in [1, 2), halved (and e raised by 1) where above sqrt(2).
  double m = std::bit_cast<double>((bits & kMantissa) | kExponentOne);
  const uint64_t high = -static_cast<uint64_t>(m > 1.4142135623730951);  // all ones if high
  m = std::bit_cast<double>(std::bit_cast<uint64_t>(m) - ((uint64_t{1} << 52) & high));
  const double e = field - 1023.0 + std::bit_cast<double>(std::bit_cast<uint64_t>(1.0) & high);
  const double z = (m - 1.0) / (m + 1.0);
  const double z2 = z * z;
  double p = 1.0 / 21.0;
  p = p * z2 + 1.0 / 19.0;
  p = p * z2 + 1.0 / 17.0;
  p = p * z2 + 1.0 / 15.0;
  p = p * z2 + 1.0 / 13.0;
  p = p * z2 + 1.0 / 11.0;
  p = p * z2 + 1.0 / 9.0;
  p = p * z2 + 1.0 / 7.0;
  p = p * z2 + 1.0 / 5.0;
  p = p * z2 + 1.0 / 3.0;
  p = p * z2 + 1.0;
  return 2.0 * z * p + e * kLn2;
}

// A robust centre of (value, weight) pairs (reordered): the weighted mean of
// the values within `radius` of their weighted median (the smallest value
// whose cumulative weight reaches half the total). The centre of the
// first-arrival lengths the signals imply: a signal far off in time does not
// move it, and the ones that agree are averaged. The first value if no weight
// is positive.
double RobustCentre(std::vector<std::pair<double, double>>& items, double radius) {
  if (items.empty()) return 0.0;
  std::sort(items.begin(), items.end());
  double total = 0.0;
  for (const auto& [value, weight] : items) total += weight;
  double median = items.front().first, cumulative = 0.0;
  for (const auto& [value, weight] : items) {
    cumulative += weight;
    if (cumulative >= 0.5 * total) {
      median = value;
      break;
    }
  }
  double sum_w = 0.0, sum_wv = 0.0;
  for (const auto& [value, weight] : items) {
    if (std::abs(value - median) > radius) continue;
    sum_w += weight;
    sum_wv += weight * value;
  }
  return sum_w > 0.0 ? sum_wv / sum_w : median;
}

// max(x, floor), selected by bit masks as in ExpNonPositive: std::max (a ?:
// on doubles) stays a branch under -ftrapping-math, and the branch kept the
// energy kernel's per-path loop from vectorising (-fopt-info-vec-missed:
// "control flow in loop"; the kernel ran at 120 M pairs/s against the robust
// one's 456 M).
inline double AtLeast(double x, double floor) {
  const int64_t below = -static_cast<int64_t>(x < floor);  // all ones below the floor
  return std::bit_cast<double>((std::bit_cast<int64_t>(x) & ~below) |
                               (std::bit_cast<int64_t>(floor) & below));
}

// The signals that agree in time within this many delay_std_m of the median
// are averaged into the centre (RobustCentre).
constexpr double kCentreRadius = 3.0;

// 1 / (1 - d_z^2) for a segment of unit direction d: the squared vertical
// part of an offset w across it is w_z^2 / (1 - d_z^2) (the unit vertical
// across the ray is (z - d_z d) / |z - d_z d|, and w.d = 0). 0 for a
// vertical segment, where every offset across it is horizontal.
inline double InverseFlatness(double dz) {
  const double flat = 1.0 - dz * dz;
  return flat > 1e-9 ? 1.0 / flat : 0.0;
}

struct SegmentArrays {
  const double *ox, *oy, *oz, *dx, *dy, *dz, *lo, *hi;
  const int* path_begin;
  size_t num_paths;
};

// What the robust kernel needs beyond the segments: per segment the length
// travelled before it, per path the cone's variance per m^2 of travel and the
// signal's weight.
struct RobustArrays {
  const double* s0;
  const double* log_amp;       // per segment: ln(relative energy x i^k / i^0)
  const double* var_per_m2;    // sigma_theta,n^2, rad^2, across the ray in the horizontal
  const double* var_v_per_m2;  // the same in the vertical plane through the ray
  const double* weight;        // w_n
  double var_w;                // sigma_w^2, m^2
  double eps;                  // outlier floor
  double neg_inv_two_var_e;    // -1 / (2 sigma_E^2), ln units; 0: no energy term
  const double* delay_length;  // per path: c delay_n, m; < 0: no delay
  double inv_var_d;            // 1 / delay_std_m^2
  double* scratch;             // kDelay: 3 x paths x kBlock doubles
  std::vector<std::pair<double, double>>* centre_items;  // kDelay: a buffer
  double centre_radius;                                  // m, RobustCentre's
};

// The robust kernel; with kEnergy, also the energies' consistency term (it
// tracks the best segment's travel and amplification, which costs 1.2x); with
// kDelay, the delays' consistency term (the best segment's travel).
template <bool kEnergy, bool kDelay>
[[gnu::always_inline]] inline void RobustBlocks(const double* __restrict px,
                                                const double* __restrict py,
                                                const double* __restrict pz, size_t num_blocks,
                                                const SegmentArrays& s, const RobustArrays& r,
                                                double* __restrict out) {
  const double keep = 1.0 - r.eps;
  for (size_t b = 0; b < num_blocks; ++b) {
    // This block's particles, and the sum over paths of their log terms.
    const size_t o = b * kBlock;
    double x[kBlock], y[kBlock], z[kBlock], acc[kBlock];
    double sum_r[kBlock], sum_rl[kBlock], sum_rll[kBlock];
    for (int j = 0; j < kBlock; ++j) {
      x[j] = px[o + j];
      y[j] = py[o + j];
      z[j] = pz[o + j];
      acc[j] = sum_r[j] = sum_rl[j] = sum_rll[j] = 0.0;
    }
    // kDelay: per signal with a delay, its q, the first-arrival length it
    // implies and its geometric responsibility, kept for the second pass.
    double* const q_of = kDelay ? r.scratch : nullptr;
    double* const first_of = kDelay ? r.scratch + s.num_paths * kBlock : nullptr;
    double* const resp_of = kDelay ? r.scratch + 2 * s.num_paths * kBlock : nullptr;
    for (size_t n = 0; n < s.num_paths; ++n) {
      // The smallest squared distance over the cone's variance on path n (a
      // division per pair measured as fast as comparing by cross-products),
      // the offset's vertical part over the vertical variance.
      const double var_theta = r.var_per_m2[n];
      const double var_v = r.var_v_per_m2[n];
      double m[kBlock], travel_best[kBlock], amp_best[kBlock];
      for (int j = 0; j < kBlock; ++j) {
        m[j] = std::numeric_limits<double>::infinity();
        travel_best[j] = 1.0;
        amp_best[j] = 0.0;
      }
      for (int k = s.path_begin[n]; k < s.path_begin[n + 1]; ++k) {
        const double ox = s.ox[k], oy = s.oy[k], oz = s.oz[k];
        const double dx = s.dx[k], dy = s.dy[k], dz = s.dz[k];
        const double lo = s.lo[k], hi = s.hi[k], s0 = r.s0[k], amp = r.log_amp[k];
        const double inv_flat = InverseFlatness(dz);
        for (int j = 0; j < kBlock; ++j) {
          const double vx = x[j] - ox, vy = y[j] - oy, vz = z[j] - oz;
          const double t = vx * dx + vy * dy + vz * dz;
          const double d2 = vx * vx + vy * vy + vz * vz - t * t;
          const double travel = s0 + t;
          const double across_z = vz - t * dz;
          const double d2_v = std::min(d2, across_z * across_z * inv_flat);
          const double spread = travel * travel;
          const double q =
              (d2 - d2_v) / (r.var_w + spread * var_theta) + d2_v / (r.var_w + spread * var_v);
          const bool closer = (t >= lo) & (t <= hi) & (q < m[j]);
          m[j] = closer ? q : m[j];
          if constexpr (kEnergy || kDelay) travel_best[j] = closer ? travel : travel_best[j];
          if constexpr (kEnergy) amp_best[j] = closer ? amp : amp_best[j];
        }
      }
      // The signal's term: its weight times the log of the floored kernel;
      // and, for the energy term, its responsibility and implied source level.
      const double w = r.weight[n];
      if constexpr (kDelay) {
        if (r.delay_length[n] >= 0.0) {
          // The length of the frame's first arrival that this signal implies,
          // and the signal's geometric responsibility for the estimate of it.
          for (int j = 0; j < kBlock; ++j) {
            const double kernel = keep * ExpNonPositive(-0.5 * m[j]);
            const double resp = w * kernel / (r.eps + kernel);
            const double first = travel_best[j] - r.delay_length[n];
            q_of[n * kBlock + j] = m[j];
            first_of[n * kBlock + j] = first;
            resp_of[n * kBlock + j] = resp;
            if constexpr (kEnergy) {
              const double level = amp_best[j] + 2.0 * LogPositive(AtLeast(travel_best[j], 0.1));
              sum_r[j] += resp;
              sum_rl[j] += resp * level;
              sum_rll[j] += resp * level * level;
            }
          }
          continue;  // its term is added in the second pass
        }
      }
      for (int j = 0; j < kBlock; ++j) {
        const double kernel = keep * ExpNonPositive(-0.5 * m[j]);
        const double mixture = r.eps + kernel;
        acc[j] += w * LogPositive(mixture);
        if constexpr (kEnergy) {
          const double resp = w * kernel / mixture;
          const double level = amp_best[j] + 2.0 * LogPositive(AtLeast(travel_best[j], 0.1));
          sum_r[j] += resp;
          sum_rl[j] += resp * level;
          sum_rll[j] += resp * level * level;
        }
      }
    }
    // The energy term: the responsibility-weighted spread of the implied
    // source levels, -(S2 - S1^2 / R) / (2 sigma_E^2).
    for (int j = 0; j < kBlock; ++j) {
      double log_l = acc[j];
      if constexpr (kEnergy) {
        const double spread = sum_rll[j] - sum_rl[j] * sum_rl[j] / AtLeast(sum_r[j], 1e-300);
        log_l += r.neg_inv_two_var_e * AtLeast(spread, 0.0);
      }
      out[o + j] = log_l;
    }
    if constexpr (kDelay) {
      // Second pass: a signal with a delay is explained where its cone holds
      // the point and its implied first-arrival length agrees with the
      // others' (their responsibility-weighted median, L); one mixture with
      // the outlier floor for both, so a signal off in time is an outlier,
      // not a penalty without bound.
      double centre_first[kBlock];
      for (int j = 0; j < kBlock; ++j) {
        r.centre_items->clear();
        for (size_t n = 0; n < s.num_paths; ++n) {
          if (r.delay_length[n] >= 0.0) {
            r.centre_items->push_back({first_of[n * kBlock + j], resp_of[n * kBlock + j]});
          }
        }
        centre_first[j] = RobustCentre(*r.centre_items, r.centre_radius);
      }
      for (size_t n = 0; n < s.num_paths; ++n) {
        if (r.delay_length[n] < 0.0) continue;
        const double w = r.weight[n];
        for (int j = 0; j < kBlock; ++j) {
          const double off = first_of[n * kBlock + j] - centre_first[j];
          const double q = q_of[n * kBlock + j] + off * off * r.inv_var_d;
          out[o + j] += w * LogPositive(r.eps + keep * ExpNonPositive(-0.5 * q));
        }
      }
    }
  }
}

[[gnu::target_clones("arch=x86-64-v3", "default")]] void RobustLogLikelihoodBlocks(
    const double* __restrict px, const double* __restrict py, const double* __restrict pz,
    size_t num_blocks, const SegmentArrays& s, const RobustArrays& r, double* __restrict out) {
  RobustBlocks<false, false>(px, py, pz, num_blocks, s, r, out);
}

[[gnu::target_clones("arch=x86-64-v3", "default")]] void RobustDelayLogLikelihoodBlocks(
    const double* __restrict px, const double* __restrict py, const double* __restrict pz,
    size_t num_blocks, const SegmentArrays& s, const RobustArrays& r, double* __restrict out) {
  RobustBlocks<false, true>(px, py, pz, num_blocks, s, r, out);
}

[[gnu::target_clones("arch=x86-64-v3", "default")]] void RobustEnergyDelayLogLikelihoodBlocks(
    const double* __restrict px, const double* __restrict py, const double* __restrict pz,
    size_t num_blocks, const SegmentArrays& s, const RobustArrays& r, double* __restrict out) {
  RobustBlocks<true, true>(px, py, pz, num_blocks, s, r, out);
}

[[gnu::target_clones("arch=x86-64-v3", "default")]] void RobustEnergyLogLikelihoodBlocks(
    const double* __restrict px, const double* __restrict py, const double* __restrict pz,
    size_t num_blocks, const SegmentArrays& s, const RobustArrays& r, double* __restrict out) {
  RobustBlocks<true, false>(px, py, pz, num_blocks, s, r, out);
}

[[gnu::target_clones("arch=x86-64-v3", "default")]] void LikelihoodBlocks(
    const double* __restrict px, const double* __restrict py, const double* __restrict pz,
    size_t num_blocks, const SegmentArrays& s, double neg_inv_two_var, double* __restrict out) {
  for (size_t b = 0; b < num_blocks; ++b) {
    // This block's particles, and the sum over paths of its likelihood terms.
    const size_t o = b * kBlock;
    double x[kBlock], y[kBlock], z[kBlock], acc[kBlock];
    for (int j = 0; j < kBlock; ++j) {
      x[j] = px[o + j];
      y[j] = py[o + j];
      z[j] = pz[o + j];
      acc[j] = 0.0;
    }
    for (size_t n = 0; n < s.num_paths; ++n) {
      // The smallest squared distance to an admissible foot on path n.
      double m[kBlock];
      for (int j = 0; j < kBlock; ++j) m[j] = std::numeric_limits<double>::infinity();
      for (int k = s.path_begin[n]; k < s.path_begin[n + 1]; ++k) {
        const double ox = s.ox[k], oy = s.oy[k], oz = s.oz[k];
        const double dx = s.dx[k], dy = s.dy[k], dz = s.dz[k];
        const double lo = s.lo[k], hi = s.hi[k];
        for (int j = 0; j < kBlock; ++j) {
          const double vx = x[j] - ox, vy = y[j] - oy, vz = z[j] - oz;
          const double t = vx * dx + vy * dy + vz * dz;
          const double d2 = vx * vx + vy * vy + vz * vz - t * t;
          const bool closer = (t >= lo) & (t <= hi) & (d2 < m[j]);
          m[j] = closer ? d2 : m[j];
        }
      }
      // max_k of a decreasing Gaussian = the Gaussian of the minimum distance.
      for (int j = 0; j < kBlock; ++j) acc[j] += ExpNonPositive(neg_inv_two_var * m[j]);
    }
    for (int j = 0; j < kBlock; ++j) out[o + j] = acc[j];
  }
}

}  // namespace

std::vector<double> ParticleLikelihoods(const ParticleSet& particles, const SegmentSet& segments,
                                        double sigma_w) {
  RASSL_CHECK_MSG(std::isfinite(sigma_w) && sigma_w > 0.0, "sigma_w " << sigma_w);
  const SegmentArrays arrays{segments.ox.data(),  segments.oy.data(), segments.oz.data(),
                             segments.dx.data(),  segments.dy.data(), segments.dz.data(),
                             segments.lo.data(),  segments.hi.data(), segments.path_begin.data(),
                             segments.num_paths()};
  std::vector<double> weights(particles.padded_size());
  LikelihoodBlocks(particles.x(), particles.y(), particles.z(), particles.padded_size() / kBlock,
                   arrays, -0.5 / (sigma_w * sigma_w), weights.data());
  weights.resize(particles.size());
  return weights;
}

double ReferenceLikelihood(const Eigen::Vector3d& p, const std::vector<RayPath>& paths,
                           double sigma_w, double near_field_radius) {
  // Eq. 7 literally: per path, the largest w(x, r_n^k) = f_N(|x - foot|) F.
  double sum = 0.0;
  for (const RayPath& path : paths) {
    double best = 0.0;
    for (size_t k = 0; k < path.segments.size(); ++k) {
      const RaySegment& s = path.segments[k];
      const double t = (p - s.origin).dot(s.direction);
      const double lo = StartsAtArray(s) ? near_field_radius : 0.0;
      if (t < lo || t > s.length) continue;  // F = 0
      const Eigen::Vector3d foot = s.origin + t * s.direction;
      const double d = (p - foot).norm();
      best = std::max(best, std::exp(-0.5 * d * d / (sigma_w * sigma_w)));
    }
    sum += best;
  }
  return sum;
}

namespace {

// Per path: the cone's variances per m^2 of travel across the ray in the
// horizontal (sigma_theta^2) and in the vertical (the same for a signal
// with its own direction_std_deg, else at least elevation_std_deg's), and
// the signal's weight (relative energy^gamma).
void RobustPathTerms(const SegmentSet& segments, const ParticleFilterOptions& options,
                     std::vector<double>& var_per_m2, std::vector<double>& var_v_per_m2,
                     std::vector<double>& weight) {
  constexpr double kDegToRad = M_PI / 180.0;
  var_per_m2.resize(segments.num_paths());
  var_v_per_m2.resize(segments.num_paths());
  weight.resize(segments.num_paths());
  for (size_t n = 0; n < segments.num_paths(); ++n) {
    const bool own = segments.direction_std_deg[n] > 0.0;
    const double std_deg = own ? segments.direction_std_deg[n] : options.direction_std_deg;
    const double std_v_deg = own ? std_deg : std::max(std_deg, options.elevation_std_deg);
    var_per_m2[n] = std::pow(std_deg * kDegToRad, 2);
    var_v_per_m2[n] = std::pow(std_v_deg * kDegToRad, 2);
    weight[n] = std::pow(segments.relative_energy[n], options.energy_exponent);
  }
}

}  // namespace

std::vector<double> RobustLogLikelihoods(const ParticleSet& particles, const SegmentSet& segments,
                                         double sigma_w, const ParticleFilterOptions& options) {
  RASSL_CHECK_MSG(std::isfinite(sigma_w) && sigma_w > 0.0, "sigma_w " << sigma_w);
  std::vector<double> var_per_m2, var_v_per_m2, weight;
  RobustPathTerms(segments, options, var_per_m2, var_v_per_m2, weight);
  const SegmentArrays arrays{segments.ox.data(),  segments.oy.data(), segments.oz.data(),
                             segments.dx.data(),  segments.dy.data(), segments.dz.data(),
                             segments.lo.data(),  segments.hi.data(), segments.path_begin.data(),
                             segments.num_paths()};
  const double sigma_e = options.energy_std_db * std::log(10.0) / 10.0;  // ln units
  const bool any_delay = std::any_of(segments.delay_length.begin(), segments.delay_length.end(),
                                     [](double length) { return length >= 0.0; });
  const double sigma_d = options.delay_std_m;
  const bool delay = sigma_d > 0.0 && any_delay;
  std::vector<double> scratch(delay ? 3 * segments.num_paths() * kBlock : 0);
  std::vector<std::pair<double, double>> centre_items;
  centre_items.reserve(segments.num_paths());
  const RobustArrays robust{segments.s0.data(),
                            segments.log_amp.data(),
                            var_per_m2.data(),
                            var_v_per_m2.data(),
                            weight.data(),
                            sigma_w * sigma_w,
                            options.outlier_share,
                            sigma_e > 0.0 ? -0.5 / (sigma_e * sigma_e) : 0.0,
                            segments.delay_length.data(),
                            delay ? 1.0 / (sigma_d * sigma_d) : 0.0,
                            scratch.data(),
                            &centre_items,
                            kCentreRadius * sigma_d};
  std::vector<double> out(particles.padded_size());
  const size_t num_blocks = particles.padded_size() / kBlock;
  const bool energy = robust.neg_inv_two_var_e < 0.0;
  const auto kernel = energy && delay ? RobustEnergyDelayLogLikelihoodBlocks
                      : energy        ? RobustEnergyLogLikelihoodBlocks
                      : delay         ? RobustDelayLogLikelihoodBlocks
                                      : RobustLogLikelihoodBlocks;
  kernel(particles.x(), particles.y(), particles.z(), num_blocks, arrays, robust, out.data());
  out.resize(particles.size());
  return out;
}

double ReferenceRobustLogLikelihood(const Eigen::Vector3d& p, const SegmentSet& segments,
                                    double sigma_w, const ParticleFilterOptions& options) {
  // Per signal: the best admissible foot by distance over the cone's width.
  std::vector<double> var_per_m2, var_v_per_m2, weight;
  RobustPathTerms(segments, options, var_per_m2, var_v_per_m2, weight);
  double sum = 0.0, sum_r = 0.0, sum_rl = 0.0, sum_rll = 0.0;
  // Signals with a delay: their q and implied first-arrival length, scored
  // after the others against the responsibility-weighted mean length.
  const bool delay = options.delay_std_m > 0.0;
  std::vector<std::pair<size_t, std::pair<double, double>>> timed;  // n, (q, first)
  std::vector<std::pair<double, double>> firsts;                    // (first, resp)
  for (size_t n = 0; n < segments.num_paths(); ++n) {
    double best = std::numeric_limits<double>::infinity(), travel_best = 1.0, amp_best = 0.0;
    for (int k = segments.path_begin[n]; k < segments.path_begin[n + 1]; ++k) {
      const Eigen::Vector3d origin(segments.ox[k], segments.oy[k], segments.oz[k]);
      const Eigen::Vector3d direction(segments.dx[k], segments.dy[k], segments.dz[k]);
      const double t = (p - origin).dot(direction);
      if (t < segments.lo[k] || t > segments.hi[k]) continue;  // F = 0
      const Eigen::Vector3d across = p - origin - t * direction;
      // Its vertical part: along the unit vertical across the ray.
      const Eigen::Vector3d up_across = Eigen::Vector3d::UnitZ() - direction.z() * direction;
      const double d2_v =
          up_across.norm() > 1e-6 ? std::pow(across.dot(up_across.normalized()), 2) : 0.0;
      const double d2_h = std::max(across.squaredNorm() - d2_v, 0.0);
      const double travel = segments.s0[k] + t;
      const double var_w = sigma_w * sigma_w;
      const double q = d2_h / (var_w + travel * travel * var_per_m2[n]) +
                       d2_v / (var_w + travel * travel * var_v_per_m2[n]);
      if (q < best) {
        best = q;
        travel_best = travel;
        amp_best = segments.log_amp[k];
      }
    }
    const double kernel =
        std::isfinite(best) ? (1.0 - options.outlier_share) * std::exp(-0.5 * best) : 0.0;
    const double mixture = options.outlier_share + kernel;
    if (delay && segments.delay_length[n] >= 0.0) {
      const double first = travel_best - segments.delay_length[n];
      const double resp = weight[n] * kernel / mixture;
      timed.push_back({n, {best, first}});
      firsts.push_back({first, resp});
      const double level = amp_best + 2.0 * std::log(std::max(travel_best, 0.1));
      sum_r += resp;
      sum_rl += resp * level;
      sum_rll += resp * level * level;
      continue;
    }
    sum += weight[n] * std::log(mixture);
    // The implied source level, ln(E x amplification x s^2), and its responsibility.
    const double resp = weight[n] * kernel / mixture;
    const double level = amp_best + 2.0 * std::log(std::max(travel_best, 0.1));
    sum_r += resp;
    sum_rl += resp * level;
    sum_rll += resp * level * level;
  }
  const double sigma_e = options.energy_std_db * std::log(10.0) / 10.0;
  if (sigma_e > 0.0 && sum_r > 0.0) {
    sum -= std::max(sum_rll - sum_rl * sum_rl / sum_r, 0.0) / (2.0 * sigma_e * sigma_e);
  }
  const double centre_first = RobustCentre(firsts, kCentreRadius * options.delay_std_m);
  for (const auto& [n, q_first] : timed) {
    const double off = (q_first.second - centre_first) / options.delay_std_m;
    const double q = q_first.first + off * off;
    const double kernel =
        std::isfinite(q) ? (1.0 - options.outlier_share) * std::exp(-0.5 * q) : 0.0;
    sum += weight[n] * std::log(options.outlier_share + kernel);
  }
  return sum;
}

Eigen::Matrix3d LikelihoodCovariance(const Eigen::Vector3d& p, const SegmentSet& segments,
                                     double sigma_w, const ParticleFilterOptions& options,
                                     double step, double max_std) {
  RASSL_CHECK_MSG(step > 0.0 && max_std > 0.0, "step " << step << " max_std " << max_std);
  auto f = [&](const Eigen::Vector3d& x) {
    return ReferenceRobustLogLikelihood(x, segments, sigma_w, options);
  };
  // The Hessian of log L by central differences.
  Eigen::Matrix3d hessian;
  const double f0 = f(p);
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector3d ea = step * Eigen::Vector3d::Unit(a);
    hessian(a, a) = (f(p + ea) - 2.0 * f0 + f(p - ea)) / (step * step);
    for (int b = a + 1; b < 3; ++b) {
      const Eigen::Vector3d eb = step * Eigen::Vector3d::Unit(b);
      hessian(a, b) = hessian(b, a) =
          (f(p + ea + eb) - f(p + ea - eb) - f(p - ea + eb) + f(p - ea - eb)) / (4.0 * step * step);
    }
  }
  // Invert -H on its eigenvectors, a flat or convex direction at max_std.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(-hessian);
  const double min_curvature = 1.0 / (max_std * max_std);
  const Eigen::Vector3d variances =
      solver.eigenvalues().unaryExpr([&](double c) { return 1.0 / std::max(c, min_curvature); });
  return solver.eigenvectors() * variances.asDiagonal() * solver.eigenvectors().transpose();
}

std::vector<int> SystematicResample(const std::vector<double>& weights, std::mt19937_64& rng) {
  // One offset u in [0, 1/W), then the W points u + i/W against the cumulative weights.
  const int w_count = static_cast<int>(weights.size());
  RASSL_CHECK_GT(w_count, 0);
  const double step = 1.0 / w_count;
  const double u = std::uniform_real_distribution<double>(0.0, step)(rng);
  std::vector<int> indices(w_count);
  double cumulative = weights[0];
  int j = 0;
  for (int i = 0; i < w_count; ++i) {
    const double target = u + i * step;
    while (target > cumulative && j < w_count - 1) cumulative += weights[++j];
    indices[i] = j;
  }
  return indices;
}

ParticleFilter::ParticleFilter(const ParticleFilterOptions& options) : options_(options) {
  const std::string problem = options_.Validate();
  RASSL_CHECK_MSG(problem.empty(), problem);
}

void ParticleFilter::InitializeUniform(const Eigen::AlignedBox3d& box, std::mt19937_64& rng) {
  RASSL_CHECK_MSG(!box.isEmpty() && box.min().allFinite() && box.max().allFinite(),
                  "box " << box.min().transpose() << " .. " << box.max().transpose());
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Eigen::Vector3d> positions(options_.num_particles);
  for (Eigen::Vector3d& p : positions) {
    const Eigen::Vector3d u(unit(rng), unit(rng), unit(rng));
    p = box.min() + u.cwiseProduct(box.sizes());
  }
  particles_ = ParticleSet(positions);
}

namespace {

// `count` points drawn uniformly along the admissible parts of the segments,
// by length; none if no segment has an admissible part.
std::vector<Eigen::Vector3d> SampleAlongRays(const SegmentSet& s, int count, std::mt19937_64& rng) {
  // The admissible part of every segment, weighted by its length.
  std::vector<double> cumulative(s.num_segments());
  double total = 0.0;
  for (size_t k = 0; k < s.num_segments(); ++k) {
    total += std::max(0.0, s.hi[k] - s.lo[k]);
    cumulative[k] = total;
  }
  if (!(total > 0.0)) return {};
  // The points, uniform along that total length.
  std::uniform_real_distribution<double> along(0.0, total);
  std::vector<Eigen::Vector3d> positions(count);
  for (Eigen::Vector3d& p : positions) {
    const double u = along(rng);
    const size_t k = std::min<size_t>(
        std::upper_bound(cumulative.begin(), cumulative.end(), u) - cumulative.begin(),
        s.num_segments() - 1);
    const double t = s.hi[k] - (cumulative[k] - u);
    p = Eigen::Vector3d(s.ox[k], s.oy[k], s.oz[k]) + t * Eigen::Vector3d(s.dx[k], s.dy[k], s.dz[k]);
  }
  return positions;
}

}  // namespace

bool ParticleFilter::InitializeAlongRays(const std::vector<RayPath>& paths, std::mt19937_64& rng) {
  const std::vector<Eigen::Vector3d> positions = SampleAlongRays(
      MakeSegmentSet(paths, options_.near_field_radius), options_.num_particles, rng);
  if (positions.empty()) return false;
  particles_ = ParticleSet(positions);
  return true;
}

void ParticleFilter::SetParticles(const std::vector<Eigen::Vector3d>& positions) {
  RASSL_CHECK_GT(positions.size(), 0u);
  particles_ = ParticleSet(positions);
}

void ParticleFilter::Diffuse(double std_per_axis, std::mt19937_64& rng) {
  RASSL_CHECK_MSG(std::isfinite(std_per_axis) && std_per_axis >= 0.0, "std " << std_per_axis);
  if (std_per_axis == 0.0) return;
  std::normal_distribution<double> noise(0.0, std_per_axis);
  for (size_t i = 0; i < particles_.size(); ++i) {
    particles_.Set(i, particles_[i] + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  particles_.Resize(particles_.size());  // re-pad
}

std::vector<double> ParticleFilter::Weights(const SegmentSet& segments, double sigma_w) const {
  if (options_.likelihood == LikelihoodModel::kPaper) {
    return ParticleLikelihoods(particles_, segments, sigma_w);
  }
  // exp(log L - max log L); all zero where no particle is an inlier of any
  // signal (the best is the all-outlier value), as the paper's would be.
  std::vector<double> log_l = RobustLogLikelihoods(particles_, segments, sigma_w, options_);
  double floor = 0.0;
  for (double r : segments.relative_energy) {
    floor += std::pow(r, options_.energy_exponent) * std::log(options_.outlier_share);
  }
  const double best = *std::max_element(log_l.begin(), log_l.end());
  if (!(best > floor + kInlierMargin)) return std::vector<double>(log_l.size(), 0.0);
  for (double& v : log_l) v = std::exp(v - best);
  return log_l;
}

void ParticleFilter::AddLikelihoodSpread(const SegmentSet& segments, double sigma_w,
                                         FilterSummary& summary) const {
  // The paper's method reports the cloud alone.
  if (options_.likelihood == LikelihoodModel::kPaper) return;
  summary.likelihood_covariance = LikelihoodCovariance(summary.mean, segments, sigma_w, options_,
                                                       kCurvatureStep, kMaxLikelihoodStd);
}

void ParticleFilter::Predict(double sigma_s, std::mt19937_64& rng) {
  // Eqs. 5-6: x' = x + d u, u uniform on the sphere, d ~ N(0, sigma_s).
  std::normal_distribution<double> normal(0.0, 1.0);
  for (size_t i = 0; i < particles_.size(); ++i) {
    Eigen::Vector3d u(normal(rng), normal(rng), normal(rng));
    const double norm = u.norm();
    u = norm > 0.0 ? Eigen::Vector3d(u / norm) : Eigen::Vector3d::UnitX();
    particles_.Set(i, particles_[i] + sigma_s * normal(rng) * u);
  }
  particles_.Resize(particles_.size());
}

void ParticleFilter::Resample(const std::vector<double>& weights, std::mt19937_64& rng) {
  const std::vector<int> indices = SystematicResample(weights, rng);
  ParticleSet next = particles_;
  for (size_t i = 0; i < indices.size(); ++i) next.Set(i, particles_[indices[i]]);
  next.Resize(indices.size());
  particles_ = std::move(next);
}

FilterSummary ParticleFilter::Statistics() const {
  FilterSummary summary;
  if (!initialized()) return summary;
  summary.mean = particles_.Mean();
  summary.covariance = particles_.Covariance(summary.mean);
  summary.generalized_variance = summary.covariance.determinant();
  summary.ellipsoid = ConfidenceEllipsoid(summary.mean, summary.covariance);
  return summary;
}

namespace {

// GV^(1/6): the geometric mean of the cloud's standard deviations, m.
double Spread(const Eigen::Matrix3d& covariance) {
  return std::pow(std::max(covariance.determinant(), 0.0), 1.0 / 6.0);
}

}  // namespace

FilterSummary ParticleFilter::Run(const std::vector<RayPath>& paths, std::mt19937_64& rng,
                                  bool predict_first,
                                  const std::function<void(const IterationInfo&)>& on_iteration) {
  RASSL_CHECK(initialized());
  const ParticleFilterOptions& o = options_;
  const SegmentSet segments = MakeSegmentSet(paths, o.near_field_radius);

  // Nothing to localize from: no segment with an admissible part.
  bool any_admissible = false;
  for (size_t k = 0; k < segments.num_segments(); ++k) {
    any_admissible = any_admissible || segments.hi[k] > segments.lo[k];
  }
  if (!any_admissible) {
    FilterSummary summary = Statistics();
    summary.termination = FilterTermination::kNoPaths;
    return summary;
  }

  int respreads = 0;
  double spread = Spread(particles_.Covariance(particles_.Mean()));
  for (int iteration = 1; iteration <= o.max_iterations; ++iteration) {
    // Prediction, with a step that shrinks with the cloud.
    if (iteration > 1 || predict_first) {
      Predict(std::clamp(o.sigma_s_scale * spread, o.sigma_s_min, o.sigma_s), rng);
      spread = Spread(particles_.Covariance(particles_.Mean()));
    }

    // Weights from the likelihood, sigma_w from the cloud's GV.
    const double sigma_w = std::clamp(o.sigma_w_scale * spread, o.sigma_w_min, o.sigma_w_max);
    std::vector<double> weights = Weights(segments, sigma_w);
    double sum = 0.0;
    for (double w : weights) sum += w;
    RASSL_CHECK_MSG(std::isfinite(sum) && sum >= 0.0,
                    "weight sum " << sum << " at iteration " << iteration << ", sigma_w " << sigma_w
                                  << ", " << weights.size() << " particles");

    // Every weight exactly 0: the cloud is far from every ray. Re-spread once.
    if (sum == 0.0) {
      if (respreads > 0 || !InitializeAlongRays(paths, rng)) {
        FilterSummary summary = Statistics();
        summary.iterations = iteration;
        summary.respreads = respreads;
        summary.termination = FilterTermination::kNoLikelihood;
        return summary;
      }
      ++respreads;
      spread = Spread(particles_.Covariance(particles_.Mean()));
      continue;
    }

    // Normalise (the 1/n_c of Eq. 7) and resample.
    for (double& w : weights) w /= sum;
    if (on_iteration) on_iteration(IterationInfo{iteration, sigma_w, &weights, &particles_});
    Resample(weights, rng);

    // Convergence: the generalized variance of the resampled cloud.
    FilterSummary summary = Statistics();
    spread = Spread(summary.covariance);
    const double largest_std = summary.ellipsoid.radii.maxCoeff() / std::sqrt(kChiSquare3Dof95);
    summary.iterations = iteration;
    summary.respreads = respreads;
    if (summary.generalized_variance < o.sigma_c && largest_std < o.max_converged_std) {
      summary.converged = true;
      summary.termination = FilterTermination::kConverged;
      AddLikelihoodSpread(segments, sigma_w, summary);
      return summary;
    }
    if (iteration == o.max_iterations) {
      summary.termination = FilterTermination::kMaxIterations;
      AddLikelihoodSpread(segments, sigma_w, summary);
      return summary;
    }
  }
  FilterSummary summary = Statistics();
  summary.iterations = o.max_iterations;
  summary.respreads = respreads;
  summary.termination = FilterTermination::kMaxIterations;
  return summary;
}

}  // namespace rassl
