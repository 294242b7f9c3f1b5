// Tests of the front-end model: each step's measured effect matches its
// configured value, over seeded random configurations.
#include "sim/models/front_end_model.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "sim/scenario/presets.h"

namespace rassl::sim {
namespace {

double DegToRad(double deg) { return deg * std::numbers::pi / 180.0; }

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

PathTruth MakePath(const Eigen::Vector3d& direction, double energy, double frequency = 3150.0,
                   double delay = 0.0) {
  PathTruth path;
  path.delay = delay;
  path.direction_array = direction;
  path.energy = energy;
  path.frequency = frequency;
  return path;
}

Eigen::Vector3d RandomDirection(std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
}

// A spec that changes nothing; each test switches on one step.
FrontEndSpec Ideal() { return *FrontEndPreset("ideal"); }

// Directions far apart (more than 60 degrees between any two): the
// vertices of an octahedron, randomly rotated.
std::vector<Eigen::Vector3d> SpreadDirections(std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Matrix3d rotation =
      Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng))
          .normalized()
          .toRotationMatrix();
  std::vector<Eigen::Vector3d> directions;
  for (int i = 0; i < 3; ++i) {
    directions.push_back(rotation * Eigen::Vector3d::Unit(i));
    directions.push_back(-(rotation * Eigen::Vector3d::Unit(i)));
  }
  return directions;
}

TEST(FrontEndModel, RmsAngularErrorMatchesConfiguredDeviation) {
  // 20,000 samples: theta^2 is about 2 X with X ~ Exponential(kappa), so the
  // mean of theta^2 has a relative standard error of 1/sqrt(N) = 0.7% and
  // its square root 0.35%; the small-angle bias of E[theta^2] = 2/kappa is
  // 1/(6 kappa) < 0.3% up to 10 degrees. 2% is more than 5 standard errors.
  constexpr int kSamples = 20000;
  constexpr double kRelativeTolerance = 0.02;
  for (double sigma_deg : {1.0, 5.0, 10.0}) {
    std::mt19937_64 rng(42);
    FrontEndSpec spec = Ideal();
    spec.angular_noise_deg = sigma_deg;
    double sum_squares = 0.0;
    for (int i = 0; i < kSamples; ++i) {
      const Eigen::Vector3d truth = RandomDirection(rng);
      const FrontEndResult out = ApplyFrontEndModelWithSummary({MakePath(truth, 1.0)}, spec, rng);
      ASSERT_EQ(out.signals.size(), 1u);
      EXPECT_NEAR(out.signals[0].direction_array.norm(), 1.0, 1e-12);
      sum_squares += std::pow(AngleBetween(truth, out.signals[0].direction_array), 2);
    }
    const double rms = std::sqrt(sum_squares / kSamples);
    EXPECT_NEAR(rms, DegToRad(sigma_deg), kRelativeTolerance * DegToRad(sigma_deg))
        << "sigma " << sigma_deg << " deg: measured RMS " << rms * 180.0 / std::numbers::pi
        << " deg";
  }
}

TEST(VonMisesFisher, AngleCdfAndMeanMatchClosedForm) {
  // For the 3D von Mises-Fisher distribution P(theta <= t) =
  // (1 - exp(-kappa (1 - cos t))) / (1 - exp(-2 kappa)). A binomial fraction
  // of N = 20,000 has a standard deviation <= 0.0036: tolerance 0.015. The
  // mean direction's offset from the mean has a standard deviation of about
  // sigma / sqrt(2 N): tolerance 5 of those.
  constexpr int kSamples = 20000;
  constexpr double kFractionTolerance = 0.015;
  std::mt19937_64 rng(7);
  for (double sigma_deg : {2.0, 5.0, 30.0}) {
    const double kappa = VonMisesFisherKappa(sigma_deg);
    const Eigen::Vector3d mean = RandomDirection(rng);
    for (double t_deg : {0.5 * sigma_deg, sigma_deg, 2.0 * sigma_deg}) {
      int inside = 0;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (int i = 0; i < kSamples; ++i) {
        const Eigen::Vector3d d = SampleVonMisesFisher(mean, kappa, rng);
        sum += d;
        if (AngleBetween(mean, d) <= DegToRad(t_deg)) ++inside;
      }
      const double expected = (1.0 - std::exp(-kappa * (1.0 - std::cos(DegToRad(t_deg))))) /
                              (1.0 - std::exp(-2.0 * kappa));
      EXPECT_NEAR(static_cast<double>(inside) / kSamples, expected, kFractionTolerance)
          << "sigma " << sigma_deg << " deg, t " << t_deg << " deg";
      EXPECT_LT(AngleBetween(mean, sum.normalized()),
                5.0 * DegToRad(sigma_deg) / std::sqrt(2.0 * kSamples))
          << "sigma " << sigma_deg << " deg: the samples' mean direction is biased";
    }
  }
}

TEST(FrontEndModel, ArrivalsCloserThanResolutionMergeEnergyWeighted) {
  // Two arrivals 10 degrees apart with a 20 degree resolution: one signal
  // at the energy-weighted mean direction, energies summed, the stronger's
  // frequency. 30 degrees apart: two signals, unchanged.
  constexpr double kTolerance = 1e-12;  // rounding of a few vector operations
  std::mt19937_64 rng(3);
  FrontEndSpec spec = Ideal();
  spec.merge_angle_deg = 20.0;
  std::uniform_real_distribution<double> energy(0.1, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d a = RandomDirection(rng);
    const Eigen::Vector3d axis = a.cross(RandomDirection(rng)).normalized();
    const double e_strong = 1.0 + energy(rng), e_weak = energy(rng);
    for (double separation_deg : {10.0, 30.0}) {
      const Eigen::Vector3d b = Eigen::AngleAxisd(DegToRad(separation_deg), axis) * a;
      const FrontEndResult out = ApplyFrontEndModelWithSummary(
          {MakePath(b, e_weak, 500.0), MakePath(a, e_strong, 3150.0)}, spec, rng);
      if (separation_deg < spec.merge_angle_deg) {
        ASSERT_EQ(out.signals.size(), 1u) << "separation " << separation_deg;
        const Eigen::Vector3d expected = (e_strong * a + e_weak * b).normalized();
        EXPECT_LT((out.signals[0].direction_array - expected).norm(), kTolerance);
        EXPECT_NEAR(out.signals[0].energy, e_strong + e_weak, kTolerance);
        EXPECT_EQ(out.signals[0].frequency, 3150.0);
        EXPECT_EQ(out.summary.merged, 1);
      } else {
        ASSERT_EQ(out.signals.size(), 2u) << "separation " << separation_deg;
        EXPECT_LT((out.signals[0].direction_array - a).norm(), kTolerance);
        EXPECT_LT((out.signals[1].direction_array - b).norm(), kTolerance);
        EXPECT_EQ(out.signals[0].energy, e_strong);
        EXPECT_EQ(out.signals[1].energy, e_weak);
        EXPECT_EQ(out.summary.merged, 0);
      }
    }
  }
}

TEST(FrontEndModel, DetectionFloorDropsArrivalsFarBelowTheStrongest) {
  std::mt19937_64 rng(5);
  const std::vector<Eigen::Vector3d> d = SpreadDirections(rng);
  // -20 (on the floor: kept), 0, -10, -19.9, -20.1 and -30 dB relative to the strongest.
  const std::vector<PathTruth> paths = {MakePath(d[0], 0.01),
                                        MakePath(d[1], 1.0),
                                        MakePath(d[2], 0.1),
                                        MakePath(d[3], std::pow(10.0, -1.99)),
                                        MakePath(d[4], std::pow(10.0, -2.01)),
                                        MakePath(d[5], 0.001)};
  FrontEndSpec spec = Ideal();
  spec.detection_floor_db = 20.0;
  const FrontEndResult out = ApplyFrontEndModelWithSummary(paths, spec, rng);
  ASSERT_EQ(out.signals.size(), 4u);
  EXPECT_EQ(out.signals[0].energy, 1.0);
  EXPECT_EQ(out.signals[1].energy, 0.1);
  EXPECT_EQ(out.signals[2].energy, std::pow(10.0, -1.99));
  EXPECT_EQ(out.signals[3].energy, 0.01);
  EXPECT_EQ(out.summary.below_floor, 2);

  // A floor <= 0 drops nothing.
  spec.detection_floor_db = 0.0;
  EXPECT_EQ(ApplyFrontEndModelWithSummary(paths, spec, rng).signals.size(), paths.size());
}

TEST(FrontEndModel, CapKeepsTheStrongestInOrder) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> energy(0.01, 1.0);
  FrontEndSpec spec = Ideal();
  spec.max_directions = 4;
  for (int trial = 0; trial < 100; ++trial) {
    std::vector<PathTruth> paths;
    std::vector<double> energies;
    for (const Eigen::Vector3d& d : SpreadDirections(rng)) {
      paths.push_back(MakePath(d, energy(rng)));
      energies.push_back(paths.back().energy);
    }
    std::sort(energies.rbegin(), energies.rend());
    const FrontEndResult out = ApplyFrontEndModelWithSummary(paths, spec, rng);
    ASSERT_EQ(out.signals.size(), 4u);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(out.signals[i].energy, energies[i]) << "rank " << i;
    EXPECT_EQ(out.summary.capped, 2);
  }
}

TEST(FrontEndModel, MeasuredMissRateMatchesConfigured) {
  // 4,000 frames of 6 arrivals: a binomial fraction of 24,000 trials at
  // p = 0.3 has a standard deviation of 0.003; tolerance 5 of those.
  constexpr int kFrames = 4000;
  constexpr double kTolerance = 0.015;
  std::mt19937_64 rng(13);
  FrontEndSpec spec = Ideal();
  spec.miss_probability = 0.3;
  int arrivals = 0, reported = 0;
  for (int frame = 0; frame < kFrames; ++frame) {
    std::vector<PathTruth> paths;
    for (const Eigen::Vector3d& d : SpreadDirections(rng)) paths.push_back(MakePath(d, 1.0));
    const FrontEndResult out = ApplyFrontEndModelWithSummary(paths, spec, rng);
    arrivals += static_cast<int>(paths.size());
    reported += static_cast<int>(out.signals.size());
    EXPECT_EQ(out.summary.missed + out.summary.reported, 6);
  }
  EXPECT_NEAR(1.0 - static_cast<double>(reported) / arrivals, spec.miss_probability, kTolerance);
}

TEST(FrontEndModel, MeasuredClutterMeanMatchesRateAndSitsWithinTenDbOfTheStrongest) {
  // 20,000 frames of one arrival: the mean of a Poisson(0.7) count has a
  // standard deviation of sqrt(0.7 / N) = 0.006; tolerance 5 of those. The
  // variance of a Poisson count equals its mean: tolerance 0.05 (its
  // standard error is about sqrt((2 m^2 + m) / N) = 0.009).
  constexpr int kFrames = 20000;
  constexpr double kMeanTolerance = 0.03;
  constexpr double kVarianceTolerance = 0.05;
  std::mt19937_64 rng(17);
  FrontEndSpec spec = Ideal();
  spec.clutter_rate = 0.7;
  double sum = 0.0, sum_squares = 0.0;
  for (int frame = 0; frame < kFrames; ++frame) {
    const FrontEndResult out =
        ApplyFrontEndModelWithSummary({MakePath(RandomDirection(rng), 0.5, 2000.0)}, spec, rng);
    const double clutter = static_cast<double>(out.signals.size()) - 1.0;
    EXPECT_EQ(clutter, out.summary.clutter);
    sum += clutter;
    sum_squares += clutter * clutter;
    // The true arrival is the strongest; clutter is within 10 dB below it.
    EXPECT_EQ(out.signals[0].energy, 0.5);
    for (size_t i = 1; i < out.signals.size(); ++i) {
      EXPECT_LE(out.signals[i].energy, 0.5);
      EXPECT_GE(out.signals[i].energy, 0.05);
      EXPECT_EQ(out.signals[i].frequency, 2000.0);
      EXPECT_NEAR(out.signals[i].direction_array.norm(), 1.0, 1e-12);
    }
  }
  const double mean = sum / kFrames;
  EXPECT_NEAR(mean, spec.clutter_rate, kMeanTolerance);
  EXPECT_NEAR(sum_squares / kFrames - mean * mean, spec.clutter_rate, kVarianceTolerance);
}

TEST(FrontEndModel, MeasuredEnergyErrorMatchesConfiguredDeviation) {
  // The error in dB is N(0, 3): over 20,000 samples its standard deviation
  // has a relative standard error of 1/sqrt(2 N) = 0.5%; tolerance 3%. Its
  // mean has a standard error of 3/sqrt(N) = 0.02 dB; tolerance 0.1 dB.
  constexpr int kSamples = 20000;
  std::mt19937_64 rng(19);
  FrontEndSpec spec = Ideal();
  spec.energy_noise_db = 3.0;
  double sum = 0.0, sum_squares = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    const FrontEndResult out =
        ApplyFrontEndModelWithSummary({MakePath(RandomDirection(rng), 0.2)}, spec, rng);
    ASSERT_EQ(out.signals.size(), 1u);
    const double error_db = 10.0 * std::log10(out.signals[0].energy / 0.2);
    sum += error_db;
    sum_squares += error_db * error_db;
  }
  const double mean = sum / kSamples;
  EXPECT_NEAR(mean, 0.0, 0.1);
  EXPECT_NEAR(std::sqrt(sum_squares / kSamples - mean * mean), 3.0, 0.03 * 3.0);
}

TEST(FrontEndModel, ClutterUnderTheCapReplacesWeakArrivalsAtTheRateItSays) {
  // Six arrivals 0 .. -10 dB (the direct sound and reflections) under the
  // paper preset's cap of 4: clutter drawn within 10 dB of the strongest
  // beats the weakest kept arrival in most frames, so a clutter_rate of 0.3
  // shows as spurious reported directions, and clutter_rate 0 differs.
  constexpr int kFrames = 4000;
  FrontEndSpec spec = Ideal();
  spec.max_directions = 4;
  spec.clutter_rate = 0.3;
  FrontEndSpec quiet = spec;
  quiet.clutter_rate = 0.0;
  std::mt19937_64 rng(41), rng_quiet(41);
  int reported_clutter = 0, differing_frames = 0;
  for (int frame = 0; frame < kFrames; ++frame) {
    std::vector<PathTruth> paths;
    for (int i = 0; i < 6; ++i) {
      paths.push_back(MakePath(RandomDirection(rng), std::pow(10.0, -0.2 * i), 3150.0, 0.001 * i));
    }
    const FrontEndResult out = ApplyFrontEndModelWithSummary(paths, spec, rng);
    const FrontEndResult none = ApplyFrontEndModelWithSummary(paths, quiet, rng_quiet);
    for (const Signal& s : out.signals) {
      bool is_path = false;
      for (const PathTruth& p : paths) {
        is_path |= (s.direction_array - p.direction_array).norm() < 1e-12;
      }
      reported_clutter += !is_path;
    }
    differing_frames +=
        out.signals.size() != none.signals.size() ||
        (out.signals.back().direction_array - none.signals.back().direction_array).norm() > 1e-12;
  }
  // Poisson(0.3) per frame, about 0.26 clutter directions a frame; the
  // upper 10 dB's draws beat the 4th arrival (-6 dB) in 40% of cases and
  // the 3rd and 2nd less often: expect about a tenth of frames, tolerate
  // 0.05 .. 0.3 (the point is: not none).
  const double share = static_cast<double>(reported_clutter) / kFrames;
  EXPECT_GT(share, 0.05);
  EXPECT_LT(share, 0.3);
  EXPECT_GT(differing_frames, kFrames / 20);
}

TEST(FrontEndModel,
     DelaysAreAfterTheEarliestWithTheConfiguredNoiseAndSpreadIsTheAngularNoiseOnRequest) {
  // Two arrivals 3 ms apart: the earliest reported has delay 0, the other
  // 3 ms plus the difference of two N(0, sigma) errors (standard deviation
  // sqrt(2) sigma, estimated from 20,000 frames to about 1%: tolerance 5%).
  constexpr int kFrames = 20000;
  constexpr double kSigma = 2e-5;
  constexpr double kStdTolerance = 0.05;
  FrontEndSpec spec = Ideal();
  spec.delay_noise = kSigma;
  spec.angular_noise_deg = 2.0;
  spec.report_direction_std = true;
  std::mt19937_64 rng(43);
  double sum = 0.0, sum_squares = 0.0;
  for (int frame = 0; frame < kFrames; ++frame) {
    const Eigen::Vector3d d = RandomDirection(rng);
    const FrontEndResult out = ApplyFrontEndModelWithSummary(
        {MakePath(d, 1.0, 3150.0, 0.010), MakePath(-d, 0.5, 3150.0, 0.013)}, spec, rng);
    ASSERT_EQ(out.signals.size(), 2u);
    ASSERT_TRUE(out.signals[0].delay && out.signals[1].delay);
    EXPECT_EQ(std::min(*out.signals[0].delay, *out.signals[1].delay), 0.0);
    const double difference = *out.signals[1].delay - *out.signals[0].delay - 0.003;
    sum += difference;
    sum_squares += difference * difference;
    for (const Signal& s : out.signals) EXPECT_EQ(s.direction_std_deg, 2.0);
  }
  const double mean = sum / kFrames;
  EXPECT_NEAR(mean, 0.0, 5.0 * std::sqrt(2.0) * kSigma / std::sqrt(kFrames));
  EXPECT_NEAR(std::sqrt(sum_squares / kFrames - mean * mean) / (std::sqrt(2.0) * kSigma), 1.0,
              kStdTolerance);
  // Without angular noise there is no spread to report, and without
  // report_direction_std none is written.
  FrontEndSpec ideal_reporting = Ideal();
  ideal_reporting.report_direction_std = true;
  const FrontEndResult ideal = ApplyFrontEndModelWithSummary(
      {MakePath(Eigen::Vector3d::UnitX(), 1.0)}, ideal_reporting, rng);
  EXPECT_FALSE(ideal.signals[0].direction_std_deg.has_value());
  EXPECT_EQ(ideal.signals[0].delay, 0.0);
  const FrontEndResult quiet = ApplyFrontEndModelWithSummary(
      {MakePath(Eigen::Vector3d::UnitX(), 1.0)}, *FrontEndPreset("paper"), rng);
  ASSERT_FALSE(quiet.signals.empty());
  EXPECT_FALSE(quiet.signals[0].direction_std_deg.has_value());
  ASSERT_TRUE(quiet.signals[0].delay.has_value());
}

TEST(FrontEndModel, IdealPresetReportsEveryArrivalUnchanged) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> energy(1e-9, 1.0);
  std::uniform_int_distribution<int> count(1, 40);
  const FrontEndSpec spec = Ideal();
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<PathTruth> paths;
    const int n = count(rng);
    for (int i = 0; i < n; ++i) paths.push_back(MakePath(RandomDirection(rng), energy(rng)));
    std::vector<PathTruth> sorted = paths;
    std::stable_sort(sorted.begin(), sorted.end(),
                     [](const PathTruth& a, const PathTruth& b) { return a.energy > b.energy; });
    const FrontEndResult out = ApplyFrontEndModelWithSummary(paths, spec, rng);
    ASSERT_EQ(out.signals.size(), paths.size()) << "trial " << trial;
    for (size_t i = 0; i < sorted.size(); ++i) {
      EXPECT_EQ(out.signals[i].energy, sorted[i].energy);
      EXPECT_EQ(out.signals[i].frequency, sorted[i].frequency);
      EXPECT_EQ(out.signals[i].direction_array, sorted[i].direction_array.normalized());
    }
  }
}

TEST(FrontEndModel, SilentFrameGivesNoSignalsEvenWithClutter) {
  std::mt19937_64 rng(29);
  FrontEndSpec spec = *FrontEndPreset("paper");
  spec.clutter_rate = 5.0;  // clutter would appear in any frame with sound
  EXPECT_TRUE(ApplyFrontEndModelWithSummary({}, spec, rng).signals.empty());
  // A path that brings no energy (a fully absorbing wall) is not heard.
  EXPECT_TRUE(ApplyFrontEndModelWithSummary({MakePath(Eigen::Vector3d::UnitX(), 0.0)}, spec, rng)
                  .signals.empty());
  EXPECT_FALSE(ApplyFrontEndModelWithSummary({MakePath(Eigen::Vector3d::UnitX(), 1.0)}, spec, rng)
                   .signals.empty());
}

TEST(FrontEndModel, PaperPresetIsDeterministicAndAccountsForEveryArrival) {
  std::uniform_real_distribution<double> energy(1e-4, 1.0);
  const FrontEndSpec spec = *FrontEndPreset("paper");
  std::mt19937_64 scene(31);
  std::vector<std::vector<PathTruth>> frames(300);
  for (auto& paths : frames) {
    for (int i = 0; i < 30; ++i) paths.push_back(MakePath(RandomDirection(scene), energy(scene)));
  }
  std::mt19937_64 rng_a(99), rng_b(99), rng_c(100);
  bool any_difference = false;
  for (const auto& paths : frames) {
    const FrontEndResult a = ApplyFrontEndModelWithSummary(paths, spec, rng_a);
    const FrontEndResult b = ApplyFrontEndModelWithSummary(paths, spec, rng_b);
    const FrontEndResult c = ApplyFrontEndModelWithSummary(paths, spec, rng_c);
    ASSERT_EQ(a.signals.size(), b.signals.size());
    for (size_t i = 0; i < a.signals.size(); ++i) {
      EXPECT_EQ(a.signals[i].direction_array, b.signals[i].direction_array);
      EXPECT_EQ(a.signals[i].energy, b.signals[i].energy);
    }
    if (a.signals.size() != c.signals.size() ||
        (!a.signals.empty() && a.signals[0].energy != c.signals[0].energy)) {
      any_difference = true;
    }
    // At most 4, strongest first, and every arrival accounted for.
    const FrontEndSummary& s = a.summary;
    EXPECT_LE(a.signals.size(), 4u);
    for (size_t i = 1; i < a.signals.size(); ++i) {
      EXPECT_GE(a.signals[i - 1].energy, a.signals[i].energy);
    }
    EXPECT_EQ(s.arrivals, 30);
    EXPECT_EQ(s.arrivals, s.below_floor + s.merged + s.missed + s.reported + s.capped - s.clutter);
  }
  EXPECT_TRUE(any_difference) << "another seed gave the same 300 frames";
}

}  // namespace
}  // namespace rassl::sim
