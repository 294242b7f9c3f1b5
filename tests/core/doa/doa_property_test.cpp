// Properties of the SRP-PHAT direction finder (core/doa/doa.h) over seeded random
// geometries, on recordings rendered in the test (tests/core/doa/doa_signals.h).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "core/doa/doa.h"
#include "tests/core/doa/doa_signals.h"
#include "tests/core/random_geometry.h"

namespace rassl {
namespace {

using testing::AddNoise;
using testing::AddSource;
using testing::AngleDeg;
using testing::FarFieldSource;
using testing::RandomUnit;
using testing::SilentRecording;
using testing::WhiteNoise;

constexpr double kRate = 16000.0;
constexpr int64_t kLength = 3200;  // 0.2 s of sound: frames at 0 and 0.1 s hold it
constexpr int64_t kTotal = 9600;   // 0.6 s: the rest is the noise the floor is taken from
constexpr double kRms = 0.1;       // source amplitude at the microphones
constexpr double kSnr20 = 0.01;    // noise power / signal power at 20 dB

// Both weightings must meet the single- and two-source properties.
constexpr DoaWeighting kWeightings[] = {DoaWeighting::kPhat, DoaWeighting::kWhitened};
const char* Name(DoaWeighting w) { return w == DoaWeighting::kPhat ? "phat" : "whitened"; }

// The frames whose window lies inside the sound (its first `duration` s).
std::vector<DoaFrame> InsideFrames(const std::vector<DoaFrame>& frames, const DoaOptions& o,
                                   double duration) {
  std::vector<DoaFrame> inside;
  for (const DoaFrame& f : frames) {
    if (f.time + o.window <= duration + 1e-9) inside.push_back(f);
  }
  return inside;
}

// The smallest angle from `truth` to a reported direction, degrees.
double NearestDeg(const DoaFrame& frame, const Eigen::Vector3d& truth) {
  double best = 180.0;
  for (const Signal& s : frame.signals) best = std::min(best, AngleDeg(s.direction_array, truth));
  return best;
}

// A direction at `angle_deg` from d, about a random perpendicular axis.
Eigen::Vector3d Rotated(const Eigen::Vector3d& d, double angle_deg, std::mt19937_64& rng) {
  const Eigen::Vector3d axis = d.cross(RandomUnit(rng)).normalized();
  return Eigen::AngleAxisd(angle_deg * M_PI / 180.0, axis) * d;
}

TEST(DirectionFinder, OneSourceAtSnr20IsWithinTwoDegreesOnAverage) {
  // 50 random directions, white noise bursts; the first direction of each frame.
  constexpr double kMeanToleranceDeg = 2.0;  // the accuracy target
  constexpr double kMaxToleranceDeg = 5.0;   // no frame may pick a side lobe
  const MicrophoneArray array = CubeArray(0.2, kRate);
  for (DoaWeighting weighting : kWeightings) {
    SCOPED_TRACE(Name(weighting));
    DoaOptions options;
    options.weighting = weighting;
    const DirectionFinder finder(array, options);
    std::mt19937_64 rng(1);
    double sum = 0.0, worst = 0.0;
    int count = 0, reported = 0;
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::Vector3d d = RandomUnit(rng);
      AudioBuffer recording = SilentRecording(array, kTotal);
      AddSource(array, {d, WhiteNoise(kLength, kRms, rng)}, &recording);
      AddNoise(kSnr20 * kRms * kRms, rng, &recording);
      for (const DoaFrame& f : InsideFrames(finder.Run(recording), options, 0.2)) {
        ASSERT_FALSE(f.signals.empty()) << "trial " << trial << " frame " << f.frame;
        const double error = AngleDeg(f.signals.front().direction_array, d);
        EXPECT_LE(error, kMaxToleranceDeg) << "trial " << trial << " d " << d.transpose();
        sum += error;
        worst = std::max(worst, error);
        ++count;
        reported += static_cast<int>(f.signals.size());
      }
    }
    const double mean = sum / count;
    std::cout << "[ measured ] " << Name(weighting) << ", one source, SNR 20 dB, " << count
              << " frames: mean error " << mean << " deg, max " << worst << " deg, "
              << static_cast<double>(reported) / count << " directions per frame\n";
    ::testing::Test::RecordProperty(std::string(Name(weighting)) + "_mean_error_deg",
                                    std::to_string(mean));
    ::testing::Test::RecordProperty(std::string(Name(weighting)) + "_max_error_deg",
                                    std::to_string(worst));
    EXPECT_LE(mean, kMeanToleranceDeg);
  }
}

TEST(DirectionFinder, NoiseFreeSourceIsWellUnderOneDegree) {
  // Without noise only the interpolation and the search limit the accuracy.
  constexpr double kToleranceDeg = 0.25;
  const MicrophoneArray array = CubeArray(0.2, kRate);
  const DoaOptions options;
  const DirectionFinder finder(array, options);
  std::mt19937_64 rng(2);
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d d = RandomUnit(rng);
    AudioBuffer recording = SilentRecording(array, kTotal);
    AddSource(array, {d, WhiteNoise(kLength, kRms, rng)}, &recording);
    const std::vector<DoaFrame> frames = finder.Run(recording);
    ASSERT_FALSE(frames.front().signals.empty()) << "trial " << trial;
    const double error = AngleDeg(frames.front().signals.front().direction_array, d);
    EXPECT_LE(error, kToleranceDeg) << "trial " << trial << " d " << d.transpose();
    worst = std::max(worst, error);
  }
  std::cout << "[ measured ] noise-free source: max error " << worst << " deg\n";
  ::testing::Test::RecordProperty("noise_free_max_error_deg", std::to_string(worst));
}

TEST(DirectionFinder, NearFieldSourceAtOneMetreIsWithinOneDegree) {
  // A point source 1 m from the centre (spherical wavefronts, 1/r gains) in
  // the far-field model: the cube is centrally symmetric, so the wavefront's
  // curvature shifts pair delays almost symmetrically (0.02 degrees measured);
  // the tolerance is what the localizer needs, not this case's error.
  constexpr double kToleranceDeg = 1.0;
  const MicrophoneArray array = CubeArray(0.2, kRate);
  const DoaOptions options;
  const DirectionFinder finder(array, options);
  std::mt19937_64 rng(5);
  double sum = 0.0, worst = 0.0;
  int count = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d d = RandomUnit(rng);
    AudioBuffer recording = SilentRecording(array, kTotal);
    AddSource(array, {d, WhiteNoise(kLength, kRms, rng), 0.0, 1.0, 1.0}, &recording);
    AddNoise(kSnr20 * kRms * kRms, rng, &recording);
    for (const DoaFrame& f : InsideFrames(finder.Run(recording), options, 0.2)) {
      ASSERT_FALSE(f.signals.empty()) << "trial " << trial << " frame " << f.frame;
      const double error = AngleDeg(f.signals.front().direction_array, d);
      EXPECT_LE(error, kToleranceDeg) << "trial " << trial << " d " << d.transpose();
      sum += error;
      worst = std::max(worst, error);
      ++count;
    }
  }
  std::cout << "[ measured ] near field, 1 m: mean error " << sum / count << " deg, max " << worst
            << " deg\n";
}

TEST(DirectionFinder, TwoSourcesSixtyDegreesApartAreBothFound) {
  // Two independent equal-level noise sources; each within 5 degrees of a report.
  constexpr double kToleranceDeg = 5.0;  // the two lobes overlap a little at 60 degrees
  const MicrophoneArray array = CubeArray(0.2, kRate);
  for (DoaWeighting weighting : kWeightings) {
    SCOPED_TRACE(Name(weighting));
    DoaOptions options;
    options.weighting = weighting;
    const DirectionFinder finder(array, options);
    std::mt19937_64 rng(3);
    double worst = 0.0;
    for (int trial = 0; trial < 10; ++trial) {
      const Eigen::Vector3d d1 = RandomUnit(rng);
      const Eigen::Vector3d d2 = Rotated(d1, 60.0, rng);
      AudioBuffer recording = SilentRecording(array, kTotal);
      AddSource(array, {d1, WhiteNoise(kLength, kRms, rng)}, &recording);
      AddSource(array, {d2, WhiteNoise(kLength, kRms, rng)}, &recording);
      AddNoise(kSnr20 * kRms * kRms, rng, &recording);
      for (const DoaFrame& f : InsideFrames(finder.Run(recording), options, 0.2)) {
        const double e1 = NearestDeg(f, d1), e2 = NearestDeg(f, d2);
        EXPECT_LE(e1, kToleranceDeg) << "trial " << trial << " frame " << f.frame;
        EXPECT_LE(e2, kToleranceDeg) << "trial " << trial << " frame " << f.frame;
        worst = std::max({worst, e1, e2});
      }
    }
    std::cout << "[ measured ] " << Name(weighting) << ", two sources 60 deg apart: max error "
              << worst << " deg\n";
    ::testing::Test::RecordProperty(std::string(Name(weighting)) + "_two_sources_max_error_deg",
                                    std::to_string(worst));
  }
}

TEST(DirectionFinder, DelayedWeakerCopyIsASecondDirection) {
  // A "reflection": the same signal at 0.5 amplitude, 3 ms later, from elsewhere.
  constexpr double kToleranceDeg = 5.0;
  const MicrophoneArray array = CubeArray(0.2, kRate);
  // PHAT divides each pair by |X_i||X_j|, which for a coherent copy leaves
  // its term only at second order (SRP ~0.05 of the direct's, measured):
  // PHAT's known suppression of reflections. The whitened weighting is
  // linear in the sources, so the copy keeps about its power ratio (0.25,
  // less what the direct peak's removal takes: 0.12 .. 0.22 measured), and a
  // peak ratio of 0.1 admits it.
  DoaOptions options;
  options.weighting = DoaWeighting::kWhitened;
  options.min_peak_ratio = 0.1;
  const DirectionFinder finder(array, options);
  std::mt19937_64 rng(4);
  double worst_direct = 0.0, worst_reflection = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Vector3d d1 = RandomUnit(rng);
    const Eigen::Vector3d d2 = Rotated(d1, 45.0 + 90.0 * (trial % 5) / 4.0, rng);
    const std::vector<double> burst = WhiteNoise(kLength, kRms, rng);
    AudioBuffer recording = SilentRecording(array, kTotal);
    AddSource(array, {d1, burst}, &recording);
    AddSource(array, {d2, burst, 0.003, 0.5}, &recording);
    AddNoise(kSnr20 * kRms * kRms, rng, &recording);
    for (const DoaFrame& f : InsideFrames(finder.Run(recording), options, 0.2)) {
      ASSERT_GE(f.signals.size(), 2u) << "trial " << trial << " frame " << f.frame;
      const double direct = AngleDeg(f.signals.front().direction_array, d1);
      double reflection = 180.0;
      for (size_t s = 1; s < f.signals.size(); ++s) {
        reflection = std::min(reflection, AngleDeg(f.signals[s].direction_array, d2));
      }
      EXPECT_LE(direct, kToleranceDeg) << "trial " << trial << " frame " << f.frame;
      EXPECT_LE(reflection, kToleranceDeg) << "trial " << trial << " frame " << f.frame;
      for (size_t s = 0; s < f.signals.size(); ++s) {
        EXPECT_GT(f.signals[s].energy, 0.0);
        if (s > 0) {
          EXPECT_LE(f.signals[s].energy, f.signals[s - 1].energy);
        }
      }
      worst_direct = std::max(worst_direct, direct);
      worst_reflection = std::max(worst_reflection, reflection);
    }
  }
  std::cout << "[ measured ] direct + reflection: max error " << worst_direct << " / "
            << worst_reflection << " deg\n";
}

// White noise limited to [f_lo, f_hi] Hz (bins outside zeroed), RMS `rms`.
std::vector<double> BandNoise(int64_t length, double rms, double f_lo, double f_hi,
                              std::mt19937_64& rng) {
  const int size = NextPowerOfTwo(static_cast<int>(length));
  std::vector<double> x = WhiteNoise(size, 1.0, rng);
  const RealFft fft(size);
  std::vector<std::complex<double>> spectrum(fft.bins());
  fft.Forward(x, spectrum);
  for (int k = 0; k < fft.bins(); ++k) {
    const double f = k * kRate / size;
    if (f < f_lo || f > f_hi) spectrum[k] = 0.0;
  }
  fft.Inverse(spectrum, x);
  x.resize(length);
  double power = 0.0;
  for (double v : x) power += v * v;
  const double scale = rms / std::sqrt(power / length);
  for (double& v : x) v *= scale;
  return x;
}

// A clap-like sound (2 to 6 kHz, as the paper's clapping) and three coherent
// copies (reflections at 0.7, 0.6 and 0.5 amplitude, 2 to 6 ms later) on the
// default 0.3 m cube. The correlation of a band-limited sound rings at the
// band's centre, with side lobes beyond the +-1 / (f_lo + f_hi) that zeroing
// clears (that width suits the whole used band, 300 Hz to Nyquist); they then
// pass as directions. Subtracting each peak's kernel takes part of them out
// with it: only part, since the kernel assumes a flat spectrum over the used
// band (measured: 22 phantoms of 96 directions against 31 of 96 when zeroing).
// (Measured on the classroom: directions within 10 degrees of a true path
// rose from 44% to 75% with kSubtract, tools/evaluation.)
TEST(DirectionFinder, SubtractingAPeakLeavesFewerSideLobePhantomsThanZeroing) {
  constexpr double kToleranceDeg = 5.0;
  const MicrophoneArray array = CubeArray();
  std::mt19937_64 rng(11);
  int phantoms[2] = {0, 0};
  int reported[2] = {0, 0};
  for (int trial = 0; trial < 12; ++trial) {
    // Four arrivals at least 30 degrees apart.
    std::vector<Eigen::Vector3d> arrivals = {RandomUnit(rng)};
    while (arrivals.size() < 4) {
      const Eigen::Vector3d d = RandomUnit(rng);
      bool apart = true;
      for (const auto& a : arrivals) apart = apart && AngleDeg(a, d) > 30.0;
      if (apart) arrivals.push_back(d);
    }
    const std::vector<double> burst = BandNoise(kLength, kRms, 2000.0, 6000.0, rng);
    AudioBuffer recording = SilentRecording(array, kTotal);
    const double gains[] = {1.0, 0.7, 0.6, 0.5};
    for (int a = 0; a < 4; ++a) {
      AddSource(array, {arrivals[a], burst, 0.002 * a, gains[a]}, &recording);
    }
    AddNoise(kSnr20 * kRms * kRms, rng, &recording);

    for (int removal = 0; removal < 2; ++removal) {
      DoaOptions options;
      options.mode = DoaMode::kWindow;  // the whole window's peak removal is measured
      options.peak_removal = removal == 0 ? DoaPeakRemoval::kSubtract : DoaPeakRemoval::kZero;
      options.min_peak_ratio = 0.1;
      const DirectionFinder finder(array, options);
      for (const DoaFrame& f : InsideFrames(finder.Run(recording), options, 0.2)) {
        for (const Signal& signal : f.signals) {
          double nearest = 180.0;
          for (const auto& a : arrivals) {
            nearest = std::min(nearest, AngleDeg(signal.direction_array, a));
          }
          ++reported[removal];
          phantoms[removal] += nearest > kToleranceDeg;
        }
      }
    }
  }
  std::cout << "[ measured ] phantom directions: subtract " << phantoms[0] << " of " << reported[0]
            << ", zero " << phantoms[1] << " of " << reported[1] << "\n";
  ASSERT_GT(reported[0], 0);
  ASSERT_GT(reported[1], 0);
  EXPECT_LE(phantoms[0], reported[0] * 3 / 10) << "at most 30% phantoms when subtracting";
  EXPECT_LT(phantoms[0], phantoms[1]) << "subtracting leaves fewer phantoms than zeroing";
}

}  // namespace
}  // namespace rassl
