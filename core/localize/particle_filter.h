// Monte Carlo localization of a sound source from acoustic ray paths (An et
// al., ICRA 2018, Sec. IV-B; the particle filter of Thrun et al.,
// "Probabilistic Robotics", 2005): particles are hypothetical source
// positions, weighted by how close they lie to the ray paths, resampled, and
// declared converged when the generalized variance of the cloud (the
// determinant of its covariance) falls below sigma_c.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "core/localize/metrics.h"  // kChiSquare3Dof95
#include "core/localize/ray_path.h"

namespace rassl {

enum class ParticleInit {
  kUniform,    // uniform over the map's bounding box
  kAlongRays,  // uniform along the ray segments, by length (outside the near field)
};

std::string_view ToString(ParticleInit init);

// How a particle is weighted by the ray paths.
enum class LikelihoodModel {
  // The paper's Eq. 7: the sum over signals of the Gaussian kernel of the
  // distance to the nearest admissible foot, width sigma_w. One signal that a
  // point explains scores as much as several, and a strong spurious direction
  // pulls the cloud as hard as the true ones.
  kPaper,
  // A product over signals (a sum of logs) of a mixture with an outlier floor,
  // each signal judged against a cone that widens with the length travelled,
  // weighted by its energy: see RobustLikelihoods below.
  kRobust,
};

std::string_view ToString(LikelihoodModel model);

struct ParticleFilterOptions {
  // W, the number of particles.
  int num_particles = 2000;

  // Prediction x' = x + d u, u a random unit vector, d ~ N(0, sigma_s,t) (paper Eqs. 5-6).
  // The paper uses a fixed sigma_s = 1 m for a 7 m room. A fixed 1 m step keeps the
  // cloud from ever becoming smaller than about 1 m, so the step shrinks with the
  // cloud: sigma_s,t = clamp(sigma_s_scale * s, sigma_s_min, sigma_s), where
  // s = GV^(1/6) is the geometric mean of the cloud's standard deviations (m).
  double sigma_s = 1.0;        // m, the largest step (the paper's value)
  double sigma_s_scale = 0.5;  // step per unit of cloud spread
  double sigma_s_min = 0.01;   // m

  // The likelihood's width, set from the determinant of the particle covariance as
  // the paper says: sigma_w = clamp(sigma_w_scale * GV^(1/6), sigma_w_min, sigma_w_max).
  // A spread-out cloud gets a broad likelihood (every particle sees some ray), a
  // tight one a sharp likelihood (the cloud contracts onto the crossing).
  double sigma_w_scale = 0.5;
  double sigma_w_min = 0.02;  // m: below the ray noise of a real front end
  double sigma_w_max = 1.0;   // m

  // Convergence: GV = det(covariance) < sigma_c (m^6; the paper's 0.01), and, an
  // addition to the paper, the largest standard deviation below max_converged_std:
  // a cloud spread along a single ray has GV ~ 0 but is not a fix.
  double sigma_c = 0.01;
  double max_converged_std = 1.0;  // m
  int max_iterations = 60;

  // The array problem: every path's first segment starts at the array, so the
  // array is where all rays meet. The filter function F is also zero where the
  // foot of the perpendicular on a first segment lies within this distance of
  // the array (its start), so the microphones attract no particles. Reflected
  // segments are admissible everywhere, so a source nearer than this to the
  // array is still found through its reflections. 1 m measured better than
  // 0.5 m with 3-5 degree direction noise (at 0.5 m the cloud can settle just
  // outside the near field, where 60 first segments still lie close together).
  double near_field_radius = 1.0;  // m

  // The likelihood (see LikelihoodModel and RobustLikelihoods).
  LikelihoodModel likelihood = LikelihoodModel::kRobust;
  // The cone: a signal's path is a cone around its ray, not a line. A
  // particle's distance d to a segment is judged against
  // sigma(s)^2 = sigma_w^2 + (s sigma_theta)^2, s the path length travelled to
  // the foot, sigma_theta the front end's angular error: this default, or a
  // signal's own direction_std_deg where the observations give one.
  // 3 degrees, measured (rassl evaluate, the six shipped scenarios, 2-3 seeds,
  // order 4, mean error with the paper model / the audio chain). With the
  // local SVD normals: at 5 degrees the cones are too wide for the audio
  // finder's sub-degree directions (stationary 0.35 / 1.67 m, hidden 0.85 /
  // 1.42 m); at 2 degrees too narrow for 5-degree noise and merged directions
  // (L-room audio 6.4 m); at 3 degrees 0.44 / 0.32, 0.69 / 2.10 and 1.02 /
  // 3.72 m. With the segmented planes (the default): 3 degrees gives
  // stationary 0.55 / 0.16 m, hidden 0.69 / 1.36 m, L-room 1.21 / 2.87 m;
  // 4 degrees 0.49 / 0.99, 0.70 / 1.37, 1.24 / 2.86 m. 4000 particles instead
  // of 2000 changed nothing: the error is the likelihood's mode, not the
  // search. A front end that knows its precision should say so per signal.
  double direction_std_deg = 3.0;
  // The cone's width in the vertical plane through the ray (the map's z is
  // up) for a signal that does not give its own direction_std_deg: at least
  // this, while direction_std_deg holds across the ray in the horizontal.
  // A beamformer's peak merges an arrival with its floor and ceiling
  // mirror partners, which share its azimuth (an image across a horizontal
  // plane differs in height only), so its error is mostly in elevation: the
  // `paper` model's merged peaks sit 6-9 degrees below the first-order wall
  // reflections they lead (a wall's path and the same path off the floor,
  // 18 degrees apart, merged by energy; one frame looked at), and a planar
  // array, as most robots carry, resolves elevation worse than azimuth.
  // A signal with its own direction_std_deg (`rassl doa`'s) keeps its
  // round cone. 0: the cone is round (direction_std_deg in every plane).
  // 5 degrees, measured (2026-12-23, `paper` front end, `slam` map, order 4)
  // against 0 / 4 / 5 / 6 degrees: the classroom's stationary benchmark
  // (3 seeds) 0.535 / 0.516 / 0.509 / 0.474 m mean, its z offset -0.39 m at 0
  // (the merged wall peaks point low); the standard suite's median over all
  // worlds 0.570 / 0.560 / 0.537 / 0.544 m, its 90th percentile 2.29 / 2.50
  // / 2.35 / 2.51 m; the suites drawn with seeds 2019 and 777, 0.532 /
  // 0.506 / 0.498 / 0.502 m and 0.521 / 0.511 / 0.501 / 0.498 m; one drawn
  // with seed 4242 after the choice, 0.529 -> 0.503 m (README, "Benchmark
  // suites"). 8 / 10 degrees: the classroom 0.468 / 0.433 m, the standard
  // suite 0.546 / 0.555 m (90th percentile 2.63 / 2.69 m). The cost: 1.25x
  // the kernel's time (bench/particle_filter_benchmark.cpp).
  double elevation_std_deg = 5.0;
  // The outlier floor: each signal's term is eps + (1 - eps) exp(-d^2 / 2 sigma^2),
  // so a signal no point explains (a spurious direction, a reflection the map
  // bends away) costs every particle the same and moves nothing.
  double outlier_share = 0.1;
  // A signal's weight in the product is (its energy / the frame's strongest)^gamma:
  // strong arrivals (the direct sound, early reflections) count more than weak
  // late ones. 0: every signal counts the same, the default since the
  // energies' consistency term below is on: the energies then say where the
  // source is through the levels they imply, and a strong signal no longer
  // outweighs the others in the cones. Behind a corner the strongest signals
  // are the front end's merged peaks, whose directions are biased (measured
  // with the `paper` preset made noise-free on the standard suite's static
  // around-the-corner worlds: 0.09 m median without merging or the
  // 4-direction cap, 1.42 m with them). Measured below with the energy term.
  double energy_exponent = 0.0;
  // The energies' consistency: a source at x implies, through each signal's
  // best segment, a source level ln(E_n / E_max x i^k / i^0 x s^2) (the
  // inverse energy of Eqs. 2-3 with a point source's spreading, s the length
  // travelled). The true source implies one level for all its arrivals, so the
  // responsibility-weighted spread of these levels costs
  // spread / (2 sigma_E^2); sigma_E in dB of energy. 0: off. It costs 1.2x
  // in the kernel (bench/particle_filter_benchmark.cpp; 7% of a suite
  // evaluation's time).
  // 6 dB with energy_exponent 0, by measurement on the standard suite (216
  // worlds, `paper` front end, `slam` map, order 4, median error per
  // category: line of sight, occluded, around the corner, each static /
  // moving / intermittent; then all, and the share within 1 m):
  //   exponent 0.5, off (before):  .47 .38 .33  .58 .54 .51  2.28 3.97 2.11  0.70 61%
  //   exponent 0.5, 6 dB:          .45 .39 .32  .56 .53 .53  1.91 3.47 1.76  0.67 63%
  //   exponent 0, off:             .48 .39 .34  .54 .53 .48  1.99 4.07 1.73  0.67 63%
  //   exponent 0, 3 dB:            .74 .67 .48  .68 .63 .58  1.94 2.73 1.35  0.88 54%
  //   exponent 0, 4 dB:            .53 .48 .41  .58 .54 .55  1.54 2.24 1.48  0.71 62%
  //   exponent 0, 6 dB (this):     .44 .39 .34  .55 .52 .51  1.50 3.21 1.39  0.65 65%
  //   exponent 0, 10 dB:           .45 .39 .33  .53 .53 .51  1.83 3.90 1.56  0.65 64%
  // and confirmed on a held-out suite (the same file with seed 2019, chosen
  // after the above), before -> this: line of sight .35 .34 .33 -> .35 .35
  // .36, occluded .45 .55 .48 -> .42 .53 .46, around the corner 1.86 3.98
  // 2.03 -> 1.41 2.52 1.56, all 0.62 -> 0.58, within 1 m 62% -> 69%. On the
  // shipped scenes (3 seeds, mean, `paper` model / audio chain) it changes
  // little but four obstacles (model 0.97 -> 0.63 m), the L-room (0.75 ->
  // 0.66) and moving left (0.76 -> 0.62); the audio chain's hidden benchmark
  // lost (2.67 -> 3.04 m). It was off before the time-resolved direction
  // finder: the whole-window finder's side lobes carried the direct sound's
  // energy (its stationary benchmark went from 0.16 to 0.86 m at 6 dB); with
  // the hops finder that benchmark stays at 0.06 m.
  double energy_std_db = 6.0;
  // The delays' consistency (the signals' optional `delay`): a source at x
  // puts each signal's best segment at a length travelled s_n(x), and the
  // true source makes s_n - c delay_n the same for every arrival of a frame
  // (the length of its first arrival). The responsibility-weighted spread of
  // s_n - c delay_n costs spread / (2 delay_std_m^2). It ties the signals of
  // a frame together by their times, where directions alone leave chance
  // crossings of a few rays (behind a corner every arrival is a reflection).
  // 0: off. Only the current frame's signals take part (a pooled frame's
  // delays count from its own first arrival). A signal with a delay gets one
  // mixture for both: q + (s_n - c delay_n - L)^2 / delay_std_m^2, L a
  // robust centre of s_n - c delay_n over the frame's signals: the
  // responsibility-weighted mean of those within 3 delay_std_m of their
  // weighted median. So a signal off in time is an outlier (the floor), not
  // an unbounded cost (a spread penalty rewarded points that explain fewer
  // signals: measured, it took the suite's line-of-sight median from 0.52 to
  // 1.60 m), and one absurd delay does not make every signal an outlier (a
  // plain weighted mean did, and lost that frame's fix).
  // 0.2 m, measured on the standard suite (216 worlds, `paper` front end,
  // `slam` map, order 4; median error, off -> on): all 0.86 -> 0.70 m;
  // around the corner static / moving / intermittent 2.56 / 4.39 / 2.32 ->
  // 2.28 / 3.97 / 2.11; line of sight 0.52 / 0.47 / 0.44 -> 0.47 / 0.38 /
  // 0.33; occluded 0.64 / 0.73 / 0.61 -> 0.58 / 0.54 / 0.51. The plain mean
  // did better around the corner (1.89 / 3.49 / 1.74 m, all 0.69 m); with the
  // median alone 0.2 / 0.3 / 0.5 m gave 0.71 / 0.69 / 0.71 m overall. The
  // delays' own error (25 us in the `paper` preset, 9 mm) is far below the
  // width: that is the rays' (direction noise, map normals) error in length.
  // Measured again with the energies' term on (the same suite, medians as in
  // the energy term's table above): 0.1 m .43 .39 .32 .57 .54 .54 1.71 3.10
  // 1.58 0.66 64%; 0.2 m .44 .39 .34 .55 .52 .51 1.50 3.21 1.39 0.65 65%;
  // 0.3 m .45 .40 .36 .55 .52 .51 1.80 3.10 1.63 0.65 65%; 0.5 m .45 .42 .38
  // .57 .54 .54 1.70 3.44 1.44 0.67 65%: 0.2 m stays.
  double delay_std_m = 0.2;

  // Along the rays is the default: on the same 60-path frames it converged in
  // fewer iterations than uniform (5.7 vs 7.7 at 2 degrees of noise, 20.6 vs
  // 22.8 at 5 degrees; 20 seeds, near_field_radius 1 m) with the same error
  // (0.14 / 0.15 m and 0.49 / 0.49 m); uniform wastes the first iterations on
  // particles far from every ray.
  ParticleInit init = ParticleInit::kAlongRays;

  // Empty if valid, else a message naming the first bad option and its value.
  std::string Validate() const;
};

enum class FilterTermination {
  kConverged,      // GV < sigma_c (and the largest std below max_converged_std)
  kMaxIterations,  // not converged within max_iterations
  kNoPaths,        // no ray path with a usable segment: nothing to localize from
  kNoLikelihood,   // every particle had likelihood 0 even after re-spreading on the rays
};

std::string_view ToString(FilterTermination termination);

// A 95% confidence ellipsoid: axes (unit columns) and radii (m) from the
// eigen-decomposition of the covariance, radius_i = sqrt(7.815 lambda_i)
// (7.815 = chi-square quantile at 0.95 with 3 degrees of freedom).
struct Ellipsoid {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Eigen::Vector3d radii = Eigen::Vector3d::Zero();
};

Ellipsoid ConfidenceEllipsoid(const Eigen::Vector3d& mean, const Eigen::Matrix3d& covariance);

struct FilterSummary {
  bool converged = false;
  int iterations = 0;
  int respreads = 0;  // times the cloud was re-spread on the rays (all weights 0)
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double generalized_variance = 0.0;  // m^6
  Ellipsoid ellipsoid;
  FilterTermination termination = FilterTermination::kMaxIterations;
  // The robust likelihood's spread around the mean (LikelihoodCovariance), and
  // the reported covariance: the cloud's plus this. The cloud alone shrinks
  // with every iteration whatever the rays' disagreement; the likelihood's
  // curvature says how far the rays let the point move.
  Eigen::Matrix3d likelihood_covariance = Eigen::Matrix3d::Zero();

  // One line: termination, iterations, mean, GV.
  std::string BriefReport() const;
};

// The ray segments of a set of paths in structure-of-arrays form, with the
// filter function's admissible range [lo, hi] of the foot parameter per segment
// (lo = near_field_radius on a path's first segment, else 0; hi = length).
struct SegmentSet {
  std::vector<double> ox, oy, oz;  // origin
  std::vector<double> dx, dy, dz;  // unit direction
  std::vector<double> lo, hi;      // admissible foot parameter, m
  std::vector<double> s0;          // path length travelled before the segment's origin, m
  // ln(relative energy x i^k / i^0): the signal's energy relative to its
  // frame's strongest, amplified by the inverse model up to the segment (air,
  // 1 / (1 - alpha_s) per reflection; Eqs. 2-3).
  std::vector<double> log_amp;
  std::vector<int> path_begin;            // segments of path n: [path_begin[n], path_begin[n+1])
  std::vector<double> relative_energy;    // per path, RayPath::relative_energy
  std::vector<double> direction_std_deg;  // per path, RayPath::direction_std_deg (0: default)
  std::vector<double> delay_length;       // per path, RayPath::delay_length (< 0: none)

  size_t num_segments() const { return ox.size(); }
  size_t num_paths() const { return path_begin.empty() ? 0 : path_begin.size() - 1; }
};

SegmentSet MakeSegmentSet(const std::vector<RayPath>& paths, double near_field_radius);

// Particle positions in structure-of-arrays form. The arrays are padded to a
// multiple of kParticleBlock (padding copies the last particle) so that the
// weighting loops run over whole blocks; size() is the real count.
class ParticleSet {
 public:
  static constexpr int kParticleBlock = 64;

  ParticleSet() = default;
  explicit ParticleSet(const std::vector<Eigen::Vector3d>& positions);

  size_t size() const { return size_; }
  size_t padded_size() const { return x_.size(); }
  Eigen::Vector3d operator[](size_t i) const { return {x_[i], y_[i], z_[i]}; }
  void Set(size_t i, const Eigen::Vector3d& p);
  void Resize(size_t n);  // keeps the first min(n, size()) particles; re-pads

  const double* x() const { return x_.data(); }
  const double* y() const { return y_.data(); }
  const double* z() const { return z_.data(); }

  std::vector<Eigen::Vector3d> Positions() const;
  Eigen::Vector3d Mean() const;
  Eigen::Matrix3d Covariance(const Eigen::Vector3d& mean) const;  // 1/W normalisation

 private:
  void Pad();
  size_t size_ = 0;
  std::vector<double> x_, y_, z_;
};

// The paper's likelihood (Eq. 7) up to the constant factor of the normal pdf,
// for every particle: w_i = sum_n max_k exp(-|x_i - foot_ik|^2 / (2 sigma_w^2)) F_ik,
// computed as sum_n exp(-min_k d_ik^2 / (2 sigma_w^2)) over admissible feet. The
// returned weights are not normalised (the 1/n_c of Eq. 7 is applied by the filter).
std::vector<double> ParticleLikelihoods(const ParticleSet& particles, const SegmentSet& segments,
                                        double sigma_w);

// The same likelihood for one point, written plainly from the paper's formula
// (a reference for tests).
double ReferenceLikelihood(const Eigen::Vector3d& p, const std::vector<RayPath>& paths,
                           double sigma_w, double near_field_radius);

// The robust likelihood's logarithm for every particle:
//   log L(x) = sum_n w_n log(eps + (1 - eps) exp(-q_n(x) / 2)),
//   q_n(x) = min over admissible feet k of |x - foot_k|^2 / (sigma_w^2 + (s_k sigma_theta,n)^2),
// s_k the path length from the array to the foot, w_n = relative_energy_n^gamma.
// Each signal contributes its best-matching segment once, and the signals
// multiply, so a point that explains several signals beats a point that
// explains one very well.
std::vector<double> RobustLogLikelihoods(const ParticleSet& particles, const SegmentSet& segments,
                                         double sigma_w, const ParticleFilterOptions& options);

// The same for one point, written plainly (a reference for tests, and the
// function the likelihood's curvature is taken of).
double ReferenceRobustLogLikelihood(const Eigen::Vector3d& p, const SegmentSet& segments,
                                    double sigma_w, const ParticleFilterOptions& options);

// The spread of the likelihood around a point, as a covariance: the inverse
// of minus the Hessian of log L (the Laplace approximation), by central
// differences of `step`. Directions in which log L is flat or convex get the
// variance `max_std`^2.
Eigen::Matrix3d LikelihoodCovariance(const Eigen::Vector3d& p, const SegmentSet& segments,
                                     double sigma_w, const ParticleFilterOptions& options,
                                     double step, double max_std);

// Systematic resampling (Thrun et al., Table 4.4): W indices drawn with one
// uniform offset. `weights` are normalised (sum 1).
std::vector<int> SystematicResample(const std::vector<double>& weights, std::mt19937_64& rng);

// What an observer of ParticleFilter::Run sees after each weighting step.
struct IterationInfo {
  int iteration = 0;
  double sigma_w = 0.0;                          // m
  const std::vector<double>* weights = nullptr;  // normalised, one per particle
  const ParticleSet* particles = nullptr;        // the particles the weights belong to
};

class ParticleFilter {
 public:
  explicit ParticleFilter(const ParticleFilterOptions& options);

  bool initialized() const { return particles_.size() > 0; }
  const ParticleSet& particles() const { return particles_; }
  const ParticleFilterOptions& options() const { return options_; }

  // Spreads W particles uniformly over the box.
  void InitializeUniform(const Eigen::AlignedBox3d& box, std::mt19937_64& rng);
  // Spreads W particles uniformly along the admissible parts of the segments,
  // by length. Returns false (and leaves the particles) if no segment has length.
  bool InitializeAlongRays(const std::vector<RayPath>& paths, std::mt19937_64& rng);
  // Replaces the particles (their count becomes the filter's W).
  void SetParticles(const std::vector<Eigen::Vector3d>& positions);

  // Adds N(0, std^2) per axis to every particle (process noise between frames).
  void Diffuse(double std_per_axis, std::mt19937_64& rng);

  // Runs predict / weight / resample until convergence or max_iterations, from
  // the current particles (which must be initialized). The first iteration
  // weights the particles as they are (no prediction) when `predict_first` is false.
  // If every weight is exactly 0 (no particle within ~37 sigma_w of an admissible
  // foot: the cloud is far from all rays, e.g. the source moved), the particles
  // are re-spread along the rays once and the iteration continues; if that
  // happens again the run stops with kNoLikelihood. Weights never silently reset.
  FilterSummary Run(const std::vector<RayPath>& paths, std::mt19937_64& rng,
                    bool predict_first = true,
                    const std::function<void(const IterationInfo&)>& on_iteration = {});

  // The cloud's current statistics (mean, covariance, GV, ellipsoid).
  FilterSummary Statistics() const;

 private:
  // A particle is an inlier of a signal where its term exceeds the floor by
  // this (in log units: the kernel above about 1e-9 of its peak).
  static constexpr double kInlierMargin = 1e-9;
  // The likelihood's curvature is taken by central differences of 5 cm (a
  // tenth of the cone's width at 6 m and 5 degrees); a direction the
  // likelihood does not bound gets a standard deviation of 5 m (a room).
  static constexpr double kCurvatureStep = 0.05;    // m
  static constexpr double kMaxLikelihoodStd = 5.0;  // m

  // Unnormalised weights of the current particles; all zero where no
  // particle is near any admissible foot.
  std::vector<double> Weights(const SegmentSet& segments, double sigma_w) const;
  // Sets summary.likelihood_covariance (robust model only).
  void AddLikelihoodSpread(const SegmentSet& segments, double sigma_w,
                           FilterSummary& summary) const;
  void Predict(double sigma_s, std::mt19937_64& rng);
  void Resample(const std::vector<double>& weights, std::mt19937_64& rng);

  ParticleFilterOptions options_;
  ParticleSet particles_;
};

}  // namespace rassl
