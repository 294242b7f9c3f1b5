#include "core/localize/particle_filter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include "tests/core/localize/shoebox_paths.h"

namespace rassl {
namespace {

using testing::ShoeboxImages;
using testing::TraceShoebox;

const Eigen::Vector3d kRoom(7.0, 7.0, 3.0);

Eigen::Vector3d RandomPointInRoom(std::mt19937_64& rng, double margin) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  return Eigen::Vector3d(margin + u(rng) * (kRoom.x() - 2 * margin),
                         margin + u(rng) * (kRoom.y() - 2 * margin),
                         margin + u(rng) * (kRoom.z() - 2 * margin));
}

// Paths toward every image of the source up to `image_order`, each traced with
// `reflections` reflections: noise-free, every one passes through the source.
std::vector<RayPath> ShoeboxFrame(const Eigen::Vector3d& array, const Eigen::Vector3d& source,
                                  int image_order, int reflections) {
  std::vector<RayPath> paths;
  for (const auto& image : ShoeboxImages(kRoom, source, image_order)) {
    paths.push_back(TraceShoebox(kRoom, array, (image.position - array).normalized(), reflections,
                                 static_cast<int>(paths.size())));
  }
  return paths;
}

// Bounds of the room, for the uniform initialisation.
Eigen::AlignedBox3d RoomBox() { return Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), kRoom); }

// A converged noise-free cloud's mean lies within this of the crossing: the
// paper's sigma_c = 0.01 m^6 stops the filter once the cloud's geometric std
// is below 0.46 m, and the cloud's mean is off by a fraction of that (0.29 m
// at most over 20 seeded 60-path frames).
constexpr double kCrossingTolerance = 0.4;  // m

TEST(ParticleFilter, WeightsFiniteAndNormalisedAfterEveryUpdate) {
  // Normalised: the sum of W doubles in [0, 1] is 1 up to W rounding errors.
  constexpr double kSumTolerance = 1e-12;
  for (ParticleInit init : {ParticleInit::kAlongRays, ParticleInit::kUniform}) {
    for (uint64_t seed = 0; seed < 4; ++seed) {
      std::mt19937_64 rng(seed);
      const Eigen::Vector3d array = RandomPointInRoom(rng, 0.5);
      const Eigen::Vector3d source = RandomPointInRoom(rng, 0.5);
      const auto paths = ShoeboxFrame(array, source, 2, 3);
      ParticleFilterOptions options;
      options.init = init;
      ParticleFilter filter(options);
      if (init == ParticleInit::kUniform) {
        filter.InitializeUniform(RoomBox(), rng);
      } else {
        ASSERT_TRUE(filter.InitializeAlongRays(paths, rng));
      }
      int updates = 0;
      filter.Run(paths, rng, false, [&](const IterationInfo& info) {
        ++updates;
        ASSERT_EQ(info.weights->size(), static_cast<size_t>(options.num_particles));
        double sum = 0.0;
        for (double w : *info.weights) {
          ASSERT_TRUE(std::isfinite(w) && w >= 0.0) << "weight " << w << " seed " << seed;
          sum += w;
        }
        EXPECT_NEAR(sum, 1.0, kSumTolerance) << "iteration " << info.iteration << " seed " << seed;
      });
      EXPECT_GT(updates, 0) << "seed " << seed;
    }
  }
}

TEST(SystematicResample, KeepsWAndCopiesEachParticleFloorOrCeilOfWTimesWeight) {
  std::mt19937_64 rng(7);
  for (int w_count : {1, 2, 7, 100, 2000}) {
    // Random normalised weights, some exactly zero.
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<double> weights(w_count);
    for (double& w : weights) w = u(rng) < 0.3 ? 0.0 : u(rng);
    weights[0] += 1e-3;  // never all zero
    const double sum = std::accumulate(weights.begin(), weights.end(), 0.0);
    for (double& w : weights) w /= sum;

    const std::vector<int> indices = SystematicResample(weights, rng);
    ASSERT_EQ(indices.size(), static_cast<size_t>(w_count));
    std::vector<int> copies(w_count, 0);
    for (int i : indices) {
      ASSERT_GE(i, 0);
      ASSERT_LT(i, w_count);
      ++copies[i];
    }
    // Systematic resampling copies particle i floor(W w_i) or ceil(W w_i) times
    // (up to the rounding of the cumulative sum: allow one more either side).
    for (int i = 0; i < w_count; ++i) {
      const double expected = w_count * weights[i];
      EXPECT_GE(copies[i], std::floor(expected) - 1) << "W " << w_count << " i " << i;
      EXPECT_LE(copies[i], std::ceil(expected) + 1) << "W " << w_count << " i " << i;
      if (weights[i] == 0.0) {
        EXPECT_EQ(copies[i], 0) << "W " << w_count << " i " << i;
      }
    }
  }
}

TEST(ParticleFilter, RunKeepsTheParticleCount) {
  std::mt19937_64 rng(3);
  const auto paths = ShoeboxFrame({1.5, 2.0, 0.6}, {4.2, 5.1, 1.2}, 2, 3);
  for (int w_count : {1, 13, 500}) {
    ParticleFilterOptions options;
    options.num_particles = w_count;
    ParticleFilter filter(options);
    ASSERT_TRUE(filter.InitializeAlongRays(paths, rng));
    filter.Run(paths, rng);
    EXPECT_EQ(filter.particles().size(), static_cast<size_t>(w_count));
  }
}

TEST(ParticleFilter, SameSeedGivesBitwiseTheSameEstimate) {
  const auto paths = ShoeboxFrame({1.5, 2.0, 0.6}, {4.2, 5.1, 1.2}, 2, 3);
  FilterSummary runs[2];
  for (FilterSummary& run : runs) {
    std::mt19937_64 rng(42);
    ParticleFilter filter(ParticleFilterOptions{});
    ASSERT_TRUE(filter.InitializeAlongRays(paths, rng));
    run = filter.Run(paths, rng);
  }
  EXPECT_EQ(std::memcmp(runs[0].mean.data(), runs[1].mean.data(), sizeof(double) * 3), 0);
  EXPECT_EQ(std::memcmp(runs[0].covariance.data(), runs[1].covariance.data(), sizeof(double) * 9),
            0);
  EXPECT_EQ(runs[0].iterations, runs[1].iterations);
}

TEST(ParticleFilter, EstimateDoesNotDependOnParticleOrder) {
  // Resampling and prediction pair random numbers with particles by index, so a
  // permutation changes the bits but not the distribution: both estimates lie
  // within kCrossingTolerance of the same crossing, so within twice that of each
  // other.
  for (uint64_t seed = 0; seed < 5; ++seed) {
    std::mt19937_64 rng(seed);
    const Eigen::Vector3d array = RandomPointInRoom(rng, 0.5);
    const Eigen::Vector3d source = RandomPointInRoom(rng, 0.5);
    const auto paths = ShoeboxFrame(array, source, 2, 3);
    ParticleFilter filter(ParticleFilterOptions{});
    ASSERT_TRUE(filter.InitializeAlongRays(paths, rng));
    std::vector<Eigen::Vector3d> initial = filter.particles().Positions();
    std::vector<Eigen::Vector3d> permuted = initial;
    std::shuffle(permuted.begin(), permuted.end(), rng);

    Eigen::Vector3d means[2];
    for (int r = 0; r < 2; ++r) {
      std::mt19937_64 run_rng(100 + seed);
      filter.SetParticles(r == 0 ? initial : permuted);
      const FilterSummary summary = filter.Run(paths, run_rng, false);
      ASSERT_TRUE(summary.converged) << summary.BriefReport() << " seed " << seed;
      means[r] = summary.mean;
    }
    EXPECT_LT((means[0] - means[1]).norm(), 2 * kCrossingTolerance)
        << "seed " << seed << " means " << means[0].transpose() << " / " << means[1].transpose();
  }
}

TEST(ParticleFilter, ThreeRaysCrossingAtAPointConvergeThere) {
  for (uint64_t seed = 0; seed < 10; ++seed) {
    std::mt19937_64 rng(seed);
    const Eigen::Vector3d crossing = RandomPointInRoom(rng, 1.5);
    // Three single-segment paths from different origins through the crossing, 2 m beyond.
    std::vector<RayPath> paths;
    for (int n = 0; n < 3; ++n) {
      const Eigen::Vector3d origin = RandomPointInRoom(rng, 0.2);
      const Eigen::Vector3d d = (crossing - origin).normalized();
      const double length = (crossing - origin).norm() + 2.0;
      paths.push_back(RayPath{n, {RaySegment{origin, d, length, 1.0, 0}}});
    }
    ParticleFilterOptions options;
    options.near_field_radius = 0.0;  // no array here: the origins are unrelated
    ParticleFilter filter(options);
    ASSERT_TRUE(filter.InitializeAlongRays(paths, rng));
    const FilterSummary summary = filter.Run(paths, rng);
    ASSERT_TRUE(summary.converged) << summary.BriefReport() << " seed " << seed;
    EXPECT_LT((summary.mean - crossing).norm(), kCrossingTolerance)
        << "seed " << seed << " crossing " << crossing.transpose() << " estimate "
        << summary.mean.transpose();
  }
}

// 60 paths toward the lowest-order images, 4 reflections each, every arrival
// direction perturbed by `noise_deg` (a front end's error).
std::vector<RayPath> NoisyFrame(const Eigen::Vector3d& array, const Eigen::Vector3d& source,
                                double noise_deg, std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, noise_deg * M_PI / 180.0);
  auto images = ShoeboxImages(kRoom, source, 3);
  images.resize(60);
  std::vector<RayPath> paths;
  for (const auto& image : images) {
    const Eigen::Vector3d d = ((image.position - array).normalized() +
                               Eigen::Vector3d(noise(rng), noise(rng), noise(rng)))
                                  .normalized();
    paths.push_back(TraceShoebox(kRoom, array, d, 4, static_cast<int>(paths.size())));
  }
  return paths;
}

TEST(ParticleFilter, NearFieldRadiusKeepsTheEstimateAwayFromTheArray) {
  // All first segments start at the array, where they cross exactly; with 3
  // degrees of direction noise the reflected segments cross at the source only
  // roughly. With the near field excluded the filter finds the source; without
  // it, it settles on the microphones.
  constexpr double kNoiseDeg = 3.0;
  // 3 degrees over the 2-10 m of a path scatter the rays by 0.1-0.5 m.
  constexpr double kNoisyTolerance = 0.6;  // m
  int at_array_without = 0;
  constexpr int kRuns = 8;
  for (uint64_t seed = 0; seed < kRuns; ++seed) {
    std::mt19937_64 rng(seed);
    const Eigen::Vector3d array = RandomPointInRoom(rng, 0.5);
    Eigen::Vector3d source = RandomPointInRoom(rng, 0.5);
    while ((source - array).norm() < 1.5) source = RandomPointInRoom(rng, 0.5);
    const std::vector<RayPath> paths = NoisyFrame(array, source, kNoiseDeg, rng);
    for (double radius : {ParticleFilterOptions{}.near_field_radius, 0.0}) {
      // The problem and its remedy as the paper's likelihood has them (the
      // robust one, a product over signals, ends on the array less often).
      ParticleFilterOptions options;
      options.likelihood = LikelihoodModel::kPaper;
      options.near_field_radius = radius;
      ParticleFilter filter(options);
      std::mt19937_64 run_rng(seed + 1000);
      ASSERT_TRUE(filter.InitializeAlongRays(paths, run_rng));
      const FilterSummary summary = filter.Run(paths, run_rng);
      const double to_array = (summary.mean - array).norm();
      if (radius > 0.0) {
        EXPECT_GT(to_array, radius) << "seed " << seed << " " << summary.BriefReport();
        EXPECT_LT((summary.mean - source).norm(), kNoisyTolerance)
            << "seed " << seed << " source " << source.transpose() << " " << summary.BriefReport();
      } else if (to_array < 0.7) {
        ++at_array_without;
      }
    }
  }
  // The problem is real: without the near field most runs end on the array.
  EXPECT_GE(at_array_without, kRuns / 2);
}

TEST(ParticleFilter, AlongRaysInitialisationConvergesFasterThanUniform) {
  // The measurement behind the default: same frames (1 degree noise), same
  // seeds, mean iterations to convergence for each initialisation.
  constexpr int kRuns = 12;
  double iterations[2] = {0, 0};
  int converged[2] = {0, 0};
  for (uint64_t seed = 0; seed < kRuns; ++seed) {
    std::mt19937_64 rng(seed);
    const Eigen::Vector3d array = RandomPointInRoom(rng, 0.5);
    Eigen::Vector3d source = RandomPointInRoom(rng, 0.5);
    while ((source - array).norm() < 1.5) source = RandomPointInRoom(rng, 0.5);
    const std::vector<RayPath> paths = NoisyFrame(array, source, 1.0, rng);
    for (int mode = 0; mode < 2; ++mode) {
      ParticleFilterOptions options;
      options.likelihood = LikelihoodModel::kPaper;  // the model the measurement was made with
      ParticleFilter filter(options);
      std::mt19937_64 run_rng(seed + 77);
      if (mode == 0) {
        ASSERT_TRUE(filter.InitializeAlongRays(paths, run_rng));
      } else {
        filter.InitializeUniform(RoomBox(), run_rng);
      }
      const FilterSummary summary = filter.Run(paths, run_rng, false);
      iterations[mode] += summary.iterations;
      converged[mode] += summary.converged;
    }
  }
  EXPECT_EQ(ParticleFilterOptions{}.init, ParticleInit::kAlongRays);
  EXPECT_GE(converged[0], converged[1]);
  EXPECT_LT(iterations[0], iterations[1]) << "mean iterations along rays " << iterations[0] / kRuns
                                          << ", uniform " << iterations[1] / kRuns;
}

TEST(ParticleLikelihoods, FastWeightingEqualsThePapersFormula) {
  // The kernel's exp is a degree-13 polynomial (relative error ~1e-16 per
  // term) and returns 0 below exp(-708) where std::exp returns subnormals. It
  // computes d^2 as |v|^2 - t^2, which cancels: an absolute error of up to
  // ~100 m^2 * 1e-15 in d^2, i.e. a relative error of that / (2 sigma_w^2).
  constexpr double kRelativeTolerance = 1e-13;
  constexpr double kSquaredDistanceError = 1e-13;  // m^2
  constexpr double kAbsoluteTolerance = 1e-300;
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    // Random paths of 1 to 5 segments and random particles, some near the array.
    std::uniform_int_distribution<int> num_segments(1, 5);
    std::normal_distribution<double> normal(0.0, 1.0);
    const Eigen::Vector3d array = RandomPointInRoom(rng, 0.5);
    std::vector<RayPath> paths;
    for (int n = 0; n < 7; ++n) {
      const Eigen::Vector3d d = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
      paths.push_back(TraceShoebox(kRoom, array, d, num_segments(rng) - 1, n));
    }
    std::vector<Eigen::Vector3d> points;
    for (int i = 0; i < 137; ++i) {  // three blocks of 64, the last padded
      points.push_back(i % 5 == 0
                           ? array + 0.3 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng))
                           : RandomPointInRoom(rng, -0.5));
    }
    const double sigma_w = std::uniform_real_distribution<double>(0.01, 1.5)(rng);
    const double near_field = trial % 2 == 0 ? 0.5 : 0.0;
    const std::vector<double> fast =
        ParticleLikelihoods(ParticleSet(points), MakeSegmentSet(paths, near_field), sigma_w);
    ASSERT_EQ(fast.size(), points.size());
    for (size_t i = 0; i < points.size(); ++i) {
      const double reference = ReferenceLikelihood(points[i], paths, sigma_w, near_field);
      const double relative = kRelativeTolerance + kSquaredDistanceError / (2 * sigma_w * sigma_w);
      EXPECT_NEAR(fast[i], reference, relative * reference + kAbsoluteTolerance)
          << "trial " << trial << " point " << points[i].transpose() << " sigma_w " << sigma_w;
    }
  }
}

TEST(ParticleFilter, CloudFarFromEveryRayIsReSpreadOnTheRays) {
  // A tight cloud 3 m from every ray has the paper's likelihood exactly 0
  // everywhere: the filter re-spreads it on the rays (reported) and still
  // converges.
  const Eigen::Vector3d source(4.2, 5.1, 1.2);
  const auto paths = ShoeboxFrame({1.5, 2.0, 0.6}, source, 1, 1);
  std::mt19937_64 rng(5);
  ParticleFilterOptions options;
  options.likelihood = LikelihoodModel::kPaper;
  ParticleFilter filter(options);
  std::vector<Eigen::Vector3d> far(2000, Eigen::Vector3d(6.5, 0.5, 2.8));
  std::normal_distribution<double> tiny(0.0, 0.01);
  for (auto& p : far) p += Eigen::Vector3d(tiny(rng), tiny(rng), tiny(rng));
  filter.SetParticles(far);
  const FilterSummary summary = filter.Run(paths, rng, false);
  EXPECT_EQ(summary.respreads, 1) << summary.BriefReport();
  ASSERT_TRUE(summary.converged) << summary.BriefReport();
  EXPECT_LT((summary.mean - source).norm(), kCrossingTolerance) << summary.BriefReport();
}

TEST(ParticleFilter, NoAdmissibleSegmentReportsNoPaths) {
  // Every path ends inside the near field: nothing to localize from.
  std::mt19937_64 rng(1);
  std::vector<RayPath> paths = {RayPath{0, {RaySegment{{1, 1, 1}, {1, 0, 0}, 0.3, 1.0, 0}}}};
  ParticleFilter filter(ParticleFilterOptions{});
  filter.InitializeUniform(RoomBox(), rng);
  const FilterSummary summary = filter.Run(paths, rng);
  EXPECT_FALSE(summary.converged);
  EXPECT_EQ(summary.termination, FilterTermination::kNoPaths);
  EXPECT_FALSE(filter.InitializeAlongRays(paths, rng));
}

TEST(ParticleFilterOptions, ValidateNamesTheBadOption) {
  ParticleFilterOptions options;
  EXPECT_EQ(options.Validate(), "");
  options.num_particles = 0;
  EXPECT_NE(options.Validate().find("num_particles"), std::string::npos);
  options = {};
  options.sigma_c = std::nan("");
  EXPECT_NE(options.Validate().find("sigma_c"), std::string::npos);
  options = {};
  options.near_field_radius = -1;
  EXPECT_NE(options.Validate().find("near_field_radius"), std::string::npos);
  for (double bad : {-1.0, 91.0, std::nan("")}) {
    options = {};
    options.elevation_std_deg = bad;
    EXPECT_NE(options.Validate().find("elevation_std_deg"), std::string::npos) << bad;
  }
}

TEST(ConfidenceEllipsoid, RadiiAreTheChiSquareQuantileOfTheEigenvalues) {
  const Eigen::Matrix3d covariance = Eigen::Vector3d(4.0, 1.0, 0.25).asDiagonal();
  const Ellipsoid e = ConfidenceEllipsoid(Eigen::Vector3d::Zero(), covariance);
  // Eigen sorts eigenvalues in increasing order.
  EXPECT_NEAR(e.radii[0], std::sqrt(kChiSquare3Dof95 * 0.25), 1e-12);
  EXPECT_NEAR(e.radii[2], std::sqrt(kChiSquare3Dof95 * 4.0), 1e-12);
  EXPECT_NEAR(std::abs(e.axes.col(2).x()), 1.0, 1e-12);
}

}  // namespace
}  // namespace rassl

namespace rassl {
namespace {

// One straight single-segment path from `origin` along `d`, `length` long.
RayPath Straight(int signal, const Eigen::Vector3d& origin, const Eigen::Vector3d& d, double length,
                 double relative_energy = 1.0) {
  RayPath path{signal, {RaySegment{origin, d.normalized(), length, 1.0, 0}}};
  path.relative_energy = relative_energy;
  return path;
}

TEST(RobustLikelihood, FastKernelEqualsThePlainFormula) {
  // The kernel's log is a series to z^21 and its exp a degree-13 polynomial
  // (both ~1e-16 relative); d^2 = |v|^2 - t^2 cancels, as in the paper's
  // kernel, by up to ~1e-13 m^2, i.e. ~1e-13 / sigma^2 in q.
  constexpr double kTolerance = 1e-9;
  std::mt19937_64 rng(21);
  for (int trial = 0; trial < 20; ++trial) {
    std::uniform_int_distribution<int> num_segments(1, 5);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::normal_distribution<double> normal(0.0, 1.0);
    const Eigen::Vector3d array = RandomPointInRoom(rng, 0.5);
    std::vector<RayPath> paths;
    for (int n = 0; n < 7; ++n) {
      const Eigen::Vector3d d = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
      paths.push_back(TraceShoebox(kRoom, array, d, num_segments(rng) - 1, n));
      paths.back().relative_energy = 0.05 + 0.95 * unit(rng);
      paths.back().direction_std_deg = n % 3 == 0 ? 1.0 + 4.0 * unit(rng) : 0.0;
      // Some signals with a delay (as a length), some without.
      paths.back().delay_length = n % 2 == 0 ? 6.0 * unit(rng) : -1.0;
    }
    std::vector<Eigen::Vector3d> points;
    for (int i = 0; i < 137; ++i) points.push_back(RandomPointInRoom(rng, -0.5));
    ParticleFilterOptions options;
    options.outlier_share = 0.01 + 0.5 * unit(rng);
    options.energy_exponent = 2.0 * unit(rng);
    options.energy_std_db = trial % 2 == 0 ? 0.0 : 2.0 + 8.0 * unit(rng);
    options.delay_std_m = trial % 3 == 0 ? 0.0 : 0.05 + unit(rng);
    options.elevation_std_deg = trial % 4 == 0 ? 0.0 : 10.0 * unit(rng);
    const double sigma_w = 0.02 + unit(rng);
    const SegmentSet segments = MakeSegmentSet(paths, trial % 2 == 0 ? 1.0 : 0.0);
    const std::vector<double> fast =
        RobustLogLikelihoods(ParticleSet(points), segments, sigma_w, options);
    ASSERT_EQ(fast.size(), points.size());
    for (size_t i = 0; i < points.size(); ++i) {
      const double reference = ReferenceRobustLogLikelihood(points[i], segments, sigma_w, options);
      EXPECT_NEAR(fast[i], reference, kTolerance * (1.0 + std::abs(reference)))
          << "trial " << trial << " point " << points[i].transpose();
    }
  }
}

TEST(RobustLikelihood, ConeWidensWithTheLengthTravelled) {
  // A point at distance d beside a ray, s along it: the term is
  // log(eps + (1 - eps) exp(-d^2 / (2 (sigma_w^2 + (s sigma_theta)^2)))), and
  // the same miss costs less the farther along the path it lies; a signal's
  // own direction_std_deg replaces the option.
  constexpr double kTolerance = 1e-12;
  ParticleFilterOptions options;
  const double sigma_w = 0.05, d = 0.3;
  const Eigen::Vector3d origin(1, 1, 1), along(1, 0, 0), side(0, 1, 0);
  for (double own_std : {0.0, 7.0}) {
    RayPath path = Straight(0, origin, along, 10.0);
    path.direction_std_deg = own_std;
    const SegmentSet segments = MakeSegmentSet({path}, 0.0);
    const double theta = (own_std > 0 ? own_std : options.direction_std_deg) * M_PI / 180.0;
    double previous = -std::numeric_limits<double>::infinity();
    for (double s : {1.0, 2.0, 4.0, 8.0}) {
      const double var = sigma_w * sigma_w + s * s * theta * theta;
      const double expected = std::log(options.outlier_share + (1.0 - options.outlier_share) *
                                                                   std::exp(-0.5 * d * d / var));
      const double got =
          ReferenceRobustLogLikelihood(origin + s * along + d * side, segments, sigma_w, options);
      EXPECT_NEAR(got, expected, kTolerance) << "s " << s << " own std " << own_std;
      EXPECT_GT(got, previous) << "s " << s;
      previous = got;
    }
  }
}

TEST(RobustLikelihood, ConeIsWiderInTheVerticalForASignalWithoutItsOwnStd) {
  // A miss d beside a horizontal ray, s along it: a horizontal one is judged
  // against direction_std_deg, a vertical one against elevation_std_deg; on
  // a ray tilted up by 30 degrees the vertical across it is tilted back by
  // 30 degrees; a signal's own direction_std_deg, elevation_std_deg 0 and a
  // vertical ray (no vertical across it) give a round cone.
  constexpr double kTolerance = 1e-12;
  constexpr double kDeg = M_PI / 180.0;
  const double sigma_w = 0.05, d = 0.3, s = 4.0;
  const Eigen::Vector3d origin(1, 1, 1);
  const auto term = [&](const ParticleFilterOptions& options, double std_deg) {
    const double var = sigma_w * sigma_w + s * s * std::pow(std_deg * kDeg, 2);
    return std::log(options.outlier_share +
                    (1.0 - options.outlier_share) * std::exp(-0.5 * d * d / var));
  };
  const double tilt = 30.0 * kDeg;
  const Eigen::Vector3d level(1, 0, 0), tilted(std::cos(tilt), 0, std::sin(tilt));
  const Eigen::Vector3d up_across_tilted(-std::sin(tilt), 0, std::cos(tilt));
  for (const auto& [along, up] :
       {std::pair{level, Eigen::Vector3d(0, 0, 1)}, std::pair{tilted, up_across_tilted}}) {
    ParticleFilterOptions options;
    options.elevation_std_deg = 8.0;
    const SegmentSet segments = MakeSegmentSet({Straight(0, origin, along, 10.0)}, 0.0);
    const Eigen::Vector3d side(0, 1, 0);
    const double horizontal =
        ReferenceRobustLogLikelihood(origin + s * along + d * side, segments, sigma_w, options);
    const double vertical =
        ReferenceRobustLogLikelihood(origin + s * along + d * up, segments, sigma_w, options);
    EXPECT_NEAR(horizontal, term(options, options.direction_std_deg), kTolerance);
    EXPECT_NEAR(vertical, term(options, 8.0), kTolerance);
    EXPECT_GT(vertical, horizontal);
    // Halfway between: the two parts, each over its own variance.
    const Eigen::Vector3d diagonal = (side + up).normalized();
    const double var_h = sigma_w * sigma_w + s * s * std::pow(options.direction_std_deg * kDeg, 2);
    const double var_v = sigma_w * sigma_w + s * s * std::pow(8.0 * kDeg, 2);
    const double q = 0.5 * d * d / var_h + 0.5 * d * d / var_v;
    EXPECT_NEAR(
        ReferenceRobustLogLikelihood(origin + s * along + d * diagonal, segments, sigma_w, options),
        std::log(options.outlier_share + (1.0 - options.outlier_share) * std::exp(-0.5 * q)),
        kTolerance);
    // The fast kernel agrees.
    const std::vector<double> fast = RobustLogLikelihoods(
        ParticleSet({origin + s * along + d * side, origin + s * along + d * up}), segments,
        sigma_w, options);
    EXPECT_NEAR(fast[0], horizontal, 1e-9);
    EXPECT_NEAR(fast[1], vertical, 1e-9);

    // A signal's own std: round at that std.
    RayPath own = Straight(0, origin, along, 10.0);
    own.direction_std_deg = 2.0;
    const SegmentSet own_segments = MakeSegmentSet({own}, 0.0);
    EXPECT_NEAR(
        ReferenceRobustLogLikelihood(origin + s * along + d * up, own_segments, sigma_w, options),
        term(options, 2.0), kTolerance);
    // elevation_std_deg 0, or below direction_std_deg: round at direction_std_deg.
    for (double elevation : {0.0, 1.0}) {
      options.elevation_std_deg = elevation;
      EXPECT_NEAR(
          ReferenceRobustLogLikelihood(origin + s * along + d * up, segments, sigma_w, options),
          term(options, options.direction_std_deg), kTolerance);
    }
  }
  // A vertical ray: every miss is across it in the horizontal.
  ParticleFilterOptions options;
  options.elevation_std_deg = 8.0;
  const Eigen::Vector3d up(0, 0, 1);
  const SegmentSet segments = MakeSegmentSet({Straight(0, origin, up, 10.0)}, 0.0);
  const Eigen::Vector3d point = origin + s * up + d * Eigen::Vector3d(0.6, 0.8, 0.0);
  EXPECT_NEAR(ReferenceRobustLogLikelihood(point, segments, sigma_w, options),
              term(options, options.direction_std_deg), kTolerance);
  EXPECT_NEAR(RobustLogLikelihoods(ParticleSet({point}), segments, sigma_w, options)[0],
              term(options, options.direction_std_deg), 1e-9);
}

TEST(RobustLikelihood, ThreeConsistentSignalsBeatOneStrongSpuriousOne) {
  // Three rays cross at the source; a fourth, the strongest, passes 2 m away
  // through a point of its own. The product over signals converges on the
  // crossing.
  // Run to a cloud of 0.1 m geometric std (sigma_c = 1e-6 m^6), so the test
  // judges where the likelihood peaks, not where the paper's 0.46 m rule stops.
  constexpr double kSigmaC = 1e-6;     // m^6
  constexpr double kTolerance = 0.15;  // m
  for (uint64_t seed = 0; seed < 8; ++seed) {
    std::mt19937_64 rng(seed);
    const Eigen::Vector3d source = RandomPointInRoom(rng, 1.5);
    std::vector<RayPath> paths;
    for (int n = 0; n < 3; ++n) {
      const Eigen::Vector3d origin = RandomPointInRoom(rng, 0.2);
      paths.push_back(Straight(n, origin, source - origin, (source - origin).norm() + 2.0, 0.3));
    }
    const Eigen::Vector3d decoy = source + Eigen::Vector3d(0.0, 0.0, 2.0).cwiseMin(kRoom - source);
    const Eigen::Vector3d origin = RandomPointInRoom(rng, 0.2);
    paths.push_back(Straight(3, origin, decoy - origin, (decoy - origin).norm() + 2.0, 1.0));
    ParticleFilterOptions options;
    options.near_field_radius = 0.0;
    options.sigma_c = kSigmaC;
    ParticleFilter filter(options);
    std::mt19937_64 run_rng(seed + 100);
    ASSERT_TRUE(filter.InitializeAlongRays(paths, run_rng));
    const FilterSummary summary = filter.Run(paths, run_rng);
    ASSERT_TRUE(summary.converged) << summary.BriefReport() << " seed " << seed;
    EXPECT_LT((summary.mean - source).norm(), kTolerance)
        << "seed " << seed << " " << summary.BriefReport();
  }
}

TEST(RobustLikelihood, EnergyTermCostsNothingWhereTheEnergiesAgreeAndActsWhereTheyDoNot) {
  // Two rays from the array's neighbourhood cross at the source, 2 m and 4 m
  // away. Energies falling as 1 / s^2 imply one source level there: the
  // energy term adds nothing. The same rays with equal energies imply levels
  // 6 dB apart (ln 4 in ln units): it costs w^2 r^2 spread / (2 sigma_E^2).
  constexpr double kTolerance = 1e-9;
  const Eigen::Vector3d source(4.0, 4.0, 1.5);
  const Eigen::Vector3d a = source - Eigen::Vector3d(2.0, 0.0, 0.0);
  const Eigen::Vector3d b = source - Eigen::Vector3d(0.0, 4.0, 0.0);
  ParticleFilterOptions off, on;
  off.energy_std_db = 0.0;
  on.energy_std_db = 6.0;
  auto log_l = [&](double energy_b, const ParticleFilterOptions& options) {
    const std::vector<RayPath> paths = {Straight(0, a, source - a, 3.0, 1.0),
                                        Straight(1, b, source - b, 5.0, energy_b)};
    return ReferenceRobustLogLikelihood(source, MakeSegmentSet(paths, 0.0), 0.05, options);
  };
  // 1 / s^2: the far ray's energy is a quarter of the near one's.
  EXPECT_NEAR(log_l(0.25, on), log_l(0.25, off), kTolerance);
  EXPECT_LT(log_l(1.0, on), log_l(1.0, off) - 0.1);
  // And the inverse model's absorption enters through i^k: a path whose
  // segment carries 1 / (1 - alpha_s) more energy implies a higher level.
  std::vector<RayPath> paths = {Straight(0, a, source - a, 3.0, 1.0),
                                Straight(1, b, source - b, 5.0, 0.25)};
  paths[1].segments[0].energy = 1.0 / 0.9;  // as after one reflection at alpha_s = 0.1
  paths[1].segments.insert(paths[1].segments.begin(), RaySegment{b, {0, 0, 1}, 0.0, 1.0, 0});
  EXPECT_LT(ReferenceRobustLogLikelihood(source, MakeSegmentSet(paths, 0.0), 0.05, on),
            log_l(0.25, on) - kTolerance);
}

TEST(RobustLikelihood, DelayTermCostsNothingWhereTheTimesAgreeAndMakesALateSignalAnOutlier) {
  // Three rays cross at the source, 2, 3 and 4 m from where they start (as
  // from an array, the first arrival being 2 m long). Delays that say 0, 1
  // and 2 m (over c) agree with the crossing: with the delay term the point
  // scores as without it. A delay 1.5 m off makes that signal all but an
  // outlier there: its term falls toward log(eps), the others' barely move.
  constexpr double kTolerance = 1e-9;
  const Eigen::Vector3d source(4.0, 4.0, 1.5);
  const std::vector<Eigen::Vector3d> starts = {source - Eigen::Vector3d(2.0, 0.0, 0.0),
                                               source - Eigen::Vector3d(0.0, 3.0, 0.0),
                                               source - Eigen::Vector3d(0.0, 0.0, 4.0) * 0.3};
  const std::vector<double> lengths = {2.0, 3.0, 1.2};
  ParticleFilterOptions off, on;
  off.delay_std_m = 0.0;
  on.delay_std_m = 0.2;
  off.energy_std_db = on.energy_std_db = 0.0;  // the delays' term alone
  auto log_l = [&](const std::vector<double>& delay_lengths, const ParticleFilterOptions& options) {
    std::vector<RayPath> paths;
    for (int n = 0; n < 3; ++n) {
      paths.push_back(Straight(n, starts[n], source - starts[n], lengths[n] + 1.0));
      paths.back().delay_length = delay_lengths[n];
    }
    return ReferenceRobustLogLikelihood(source, MakeSegmentSet(paths, 0.0), 0.05, options);
  };
  // First arrival 1.2 m long: the others come 0.8 m and 1.8 m later.
  const std::vector<double> agree = {0.8, 1.8, 0.0};
  EXPECT_NEAR(log_l(agree, on), log_l(agree, off), kTolerance);
  const std::vector<double> late = {0.8, 3.3, 0.0};
  const double eps = on.outlier_share;
  const double one_term = std::log(eps + (1.0 - eps));  // a signal the point explains: 0
  EXPECT_NEAR(log_l(late, off), 3.0 * one_term, 1e-6);
  EXPECT_LT(log_l(late, on), log_l(agree, on) + 0.5 * std::log(eps));
  // No delays: the term is off whatever delay_std_m says.
  EXPECT_NEAR(log_l({-1.0, -1.0, -1.0}, on), log_l({-1.0, -1.0, -1.0}, off), kTolerance);
}

TEST(LikelihoodCovariance, ThreeOrthogonalRaysGiveTheClosedForm) {
  // At the crossing of three orthogonal rays each axis is perpendicular to
  // two of them, each of curvature (1 - eps) / sigma^2 there, so the Laplace
  // variance is sigma^2 / (2 (1 - eps)) per axis, sigma^2 = sigma_w^2 +
  // (s sigma_theta)^2. Central differences of 5 cm on a Gaussian of sigma
  // ~0.2 m are within ~1% of the curvature. The z axis is across the x and
  // y rays in their vertical planes, so its sigma_theta is the elevation's;
  // x and y are across every ray in the horizontal (the z ray has no vertical).
  constexpr double kRelativeTolerance = 0.03;
  ParticleFilterOptions options;
  const double sigma_w = 0.1, s = 3.0;
  const Eigen::Vector3d p(3.5, 3.5, 1.5);
  std::vector<RayPath> paths;
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector3d d = Eigen::Vector3d::Unit(a);
    paths.push_back(Straight(a, p - s * d, d, 2 * s));
  }
  const SegmentSet segments = MakeSegmentSet(paths, 0.0);
  const Eigen::Matrix3d covariance = LikelihoodCovariance(p, segments, sigma_w, options, 0.05, 5.0);
  ASSERT_GT(options.elevation_std_deg, options.direction_std_deg);
  const auto variance = [&](double std_deg) {
    const double theta = std_deg * M_PI / 180.0;
    return (sigma_w * sigma_w + s * s * theta * theta) / (2.0 * (1.0 - options.outlier_share));
  };
  const double expected = variance(options.direction_std_deg);
  for (int a = 0; a < 3; ++a) {
    const double axis = variance(a == 2 ? options.elevation_std_deg : options.direction_std_deg);
    EXPECT_NEAR(covariance(a, a), axis, kRelativeTolerance * axis) << "axis " << a;
    for (int b = 0; b < 3; ++b) {
      if (a != b) {
        EXPECT_NEAR(covariance(a, b), 0.0, kRelativeTolerance * expected);
      }
    }
  }
  // One ray alone bounds nothing along itself: that axis gets max_std^2.
  const Eigen::Matrix3d one =
      LikelihoodCovariance(p, MakeSegmentSet({paths[0]}, 0.0), sigma_w, options, 0.05, 5.0);
  EXPECT_NEAR(one(0, 0), 25.0, 1e-9);
}

}  // namespace
}  // namespace rassl
