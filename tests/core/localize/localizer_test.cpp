#include "core/localize/localizer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/air.h"
#include "core/error.h"
#include "tests/core/localize/shoebox_paths.h"

namespace rassl {
namespace {

using testing::ShoeboxImages;

const Eigen::Vector3d kRoom(7.0, 7.0, 3.0);
constexpr double kResolution = 0.1;  // m

VoxelMap BoxMap() { return testing::ShoeboxWallMap(kRoom, kResolution); }

// A frame's signals from the closed-form image sources of the box, order
// 0..max_order: each arrives from the direction of its image, with the energy
// of spherical spreading over the image distance.
Observation BoxFrame(int64_t frame, double time, const Pose& world_T_array,
                     const Eigen::Vector3d& source, int max_order) {
  Observation observation;
  observation.frame = frame;
  observation.time = time;
  observation.world_T_array = world_T_array;
  for (const auto& image : ShoeboxImages(kRoom, source, max_order)) {
    const Eigen::Vector3d to_image = image.position - world_T_array.position;
    observation.signals.push_back({world_T_array.DirectionToArray(to_image.normalized()),
                                   1.0 / (4.0 * M_PI * to_image.squaredNorm()), 1000.0});
  }
  return observation;
}

Pose ArrayPose(const Eigen::Vector3d& position) {
  Pose pose;
  pose.position = position;
  // Rotated, so a frame mix-up between array and world would show.
  pose.orientation =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d(0.2, 0.3, 1.0).normalized()));
  return pose;
}

// Options for a two-voxel claim: the paper's sigma_c = 0.01 m^6 stops once
// the cloud's geometric std is below 0.46 m (4.6 voxels here), so a claim of
// two voxels needs the cloud itself within two voxels: GV < (2 res)^6.
LocalizerOptions TwoVoxelOptions() {
  LocalizerOptions options;
  options.filter.sigma_c = std::pow(2.0 * kResolution, 6);
  return options;
}

constexpr double kTwoVoxels = 2.0 * kResolution;  // m

TEST(Localizer, NoiseFreeFrameInABoxIsWithinTwoVoxelsOfTheSource) {
  const VoxelMap map = BoxMap();
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 6; ++trial) {
    const Eigen::Vector3d array(0.8 + 5.4 * u(rng), 0.8 + 5.4 * u(rng), 0.5 + 2.0 * u(rng));
    Eigen::Vector3d source = array;
    while ((source - array).norm() < 1.5) {
      source = Eigen::Vector3d(0.8 + 5.4 * u(rng), 0.8 + 5.4 * u(rng), 0.5 + 2.0 * u(rng));
    }
    LocalizerOptions options = TwoVoxelOptions();
    options.seed = trial;
    Localizer localizer(map, options);
    const Estimate e = localizer.ProcessFrame(BoxFrame(0, 0.0, ArrayPose(array), source, 2));
    ASSERT_EQ(e.status, EstimateStatus::kConverged)
        << "trial " << trial << " " << localizer.last_summary()->BriefReport();
    ASSERT_TRUE(e.position);
    EXPECT_LT((*e.position - source).norm(), kTwoVoxels)
        << "trial " << trial << " array " << array.transpose() << " source " << source.transpose()
        << " estimate " << e.position->transpose();
    EXPECT_EQ(e.paths, 25);
    EXPECT_GT(e.latency_ms, 0.0);
  }
}

TEST(Localizer, TrueDelaysKeepTheFixAndAbsurdOnesAreOutliers) {
  // The box frame's signals with their true delays (image distance over c,
  // after the direct sound's) still give a fix within two voxels; with a
  // delay of 1e308 s on every other signal (a valid number in a file) the
  // filter neither aborts nor loses the fix: those signals are outliers.
  const VoxelMap map = BoxMap();
  const Eigen::Vector3d array(1.5, 2.0, 1.2), source(5.0, 4.5, 1.6);
  const double c = SpeedOfSound(LocalizerOptions().tracer.air);
  for (const bool absurd : {false, true}) {
    Observation frame = BoxFrame(0, 0.0, ArrayPose(array), source, 2);
    const auto images = ShoeboxImages(kRoom, source, 2);
    ASSERT_EQ(images.size(), frame.signals.size());
    const double direct = (source - array).norm();
    for (size_t n = 0; n < images.size(); ++n) {
      frame.signals[n].delay = ((images[n].position - array).norm() - direct) / c;
      if (absurd && n % 2 == 1) frame.signals[n].delay = 1e308;
    }
    Localizer localizer(map, TwoVoxelOptions());
    const Estimate e = localizer.ProcessFrame(frame);
    ASSERT_EQ(e.status, EstimateStatus::kConverged) << localizer.last_summary()->BriefReport();
    EXPECT_LT((*e.position - source).norm(), kTwoVoxels) << "absurd " << absurd;
  }
}

TEST(Localizer, AChallengerFindsASourceThatJumpedAwayFromTheTrackedFix) {
  // Three frames of a source at A, then frames of one 3.4 m away at B (another
  // talker, no silence between): the tracked cloud at A explains none of B's
  // rays, but under the outlier floor it keeps its weight, and the process
  // noise (0.25 m a frame) carries it to B only over several frames (seen:
  // 3.4, 3.4, 3.2, 2.7, 1.6, 0.8, 0.2 m). The challenger's fresh cloud
  // explains B's 25 signals where the tracked one explains none: its lead
  // passes challenge_evidence on B's second frame (the first is pooled with
  // A's last, which the tracked cloud explains as well as B's explains B's).
  const VoxelMap map = BoxMap();
  const Pose pose = ArrayPose({3.5, 1.2, 1.0});
  const Eigen::Vector3d a(1.5, 5.2, 1.4), b(4.9, 5.4, 1.6);
  for (const bool challenge : {false, true}) {
    LocalizerOptions options;
    if (!challenge) options.challenge_evidence = 0.0;
    options.seed = 5;
    Localizer localizer(map, options);
    std::vector<double> errors;
    for (int f = 0; f < 10; ++f) {
      const Eigen::Vector3d source = f < 3 ? a : b;
      const Estimate e = localizer.ProcessFrame(BoxFrame(f, 0.25 * f, pose, source, 2));
      ASSERT_TRUE(e.position) << "frame " << f;
      errors.push_back((*e.position - source).norm());
    }
    EXPECT_LT(errors[2], kTwoVoxels) << "challenge " << challenge;  // A found
    if (!challenge) {
      EXPECT_GT(errors[6], 1.0) << "the lag this guards against did not happen";
    } else {
      EXPECT_GT(errors[3], 2.0);
      for (int f = 4; f < 10; ++f) EXPECT_LT(errors[f], kTwoVoxels) << "frame " << f;
    }
  }
}

TEST(Localizer, SilentFramesReportTrackingWithGrowingCovariance) {
  const VoxelMap map = BoxMap();
  Localizer localizer(map, LocalizerOptions{});
  const Pose pose = ArrayPose({1.5, 2.0, 0.6});
  const Eigen::Vector3d source(4.2, 5.1, 1.2);

  // Nothing yet: no_signal, no position.
  Observation silent{0, 0.0, pose, {}};
  const Estimate first = localizer.ProcessFrame(silent);
  EXPECT_EQ(first.status, EstimateStatus::kNoSignal);
  EXPECT_FALSE(first.position);
  EXPECT_FALSE(first.covariance);

  // A fix, then silence: the same position, covariance growing with time.
  const Estimate fix = localizer.ProcessFrame(BoxFrame(1, 0.1, pose, source, 2));
  ASSERT_EQ(fix.status, EstimateStatus::kConverged);
  double last_trace = fix.covariance->trace();
  double last_gv = fix.generalized_variance;
  for (int f = 2; f < 6; ++f) {
    const Estimate e = localizer.ProcessFrame(Observation{f, 0.1 * f, pose, {}});
    EXPECT_EQ(e.status, EstimateStatus::kTracking) << "frame " << f;
    ASSERT_TRUE(e.position && e.covariance);
    EXPECT_EQ(*e.position, *fix.position) << "frame " << f;
    EXPECT_EQ(e.iterations, 0);
    // q^2 dt per axis: trace grows by 3 q^2 dt.
    const double dt = 0.1 * f - 0.1;
    constexpr double kRoundingTolerance = 1e-12;
    const double q = LocalizerOptions{}.process_noise;
    EXPECT_NEAR(e.covariance->trace(), fix.covariance->trace() + 3 * q * q * dt,
                kRoundingTolerance);
    EXPECT_GT(e.covariance->trace(), last_trace) << "frame " << f;
    EXPECT_GT(e.generalized_variance, last_gv) << "frame " << f;
    last_trace = e.covariance->trace();
    last_gv = e.generalized_variance;
  }
}

TEST(Localizer, ReConvergesWhenSoundReturnsFromAMovedSource) {
  // The paper's likelihood is exactly 0 around the old fix, so the cloud is
  // re-spread on the new rays and lands within two voxels. The robust one is
  // never 0: the diffused cloud walks to the new crossing and the first fix
  // ends short of it (measured: 0.35 m with the local SVD normals, 0.53 m with
  // the segmented planes; 0.69-1.05 m over seeds 0-3 since every signal
  // weighs the same, energy_exponent 0, as the many weak second-order
  // signals then hold the walk back), and the next frame's lands near it
  // (0.10-0.45 m), hence its looser bounds.
  constexpr double kRobustFirstReturnTolerance = 1.2;  // m, 2.6 m from the old fix
  constexpr double kRobustReturnTolerance = 0.6;       // m
  const VoxelMap map = BoxMap();
  const Pose pose = ArrayPose({1.5, 2.0, 0.6});
  const Eigen::Vector3d before(4.2, 5.1, 1.2), after(5.5, 3.0, 2.0);
  for (LikelihoodModel model : {LikelihoodModel::kPaper, LikelihoodModel::kRobust}) {
    LocalizerOptions options = TwoVoxelOptions();
    options.filter.likelihood = model;
    Localizer localizer(map, options);
    ASSERT_EQ(localizer.ProcessFrame(BoxFrame(0, 0.0, pose, before, 2)).status,
              EstimateStatus::kConverged);
    for (int f = 1; f < 10; ++f) localizer.ProcessFrame(Observation{f, 0.1 * f, pose, {}});
    const Estimate e = localizer.ProcessFrame(BoxFrame(10, 1.0, pose, after, 2));
    ASSERT_EQ(e.status, EstimateStatus::kConverged) << localizer.last_summary()->BriefReport();
    EXPECT_LT((*e.position - after).norm(),
              model == LikelihoodModel::kPaper ? kTwoVoxels : kRobustFirstReturnTolerance)
        << ToString(model) << " " << e.position->transpose();
    const Estimate next = localizer.ProcessFrame(BoxFrame(11, 1.1, pose, after, 2));
    ASSERT_EQ(next.status, EstimateStatus::kConverged);
    EXPECT_LT((*next.position - after).norm(),
              model == LikelihoodModel::kPaper ? kTwoVoxels : kRobustReturnTolerance)
        << ToString(model) << " " << next.position->transpose();
  }
}

TEST(Localizer, TracksAMovingSource) {
  // 0.5 m/s at 10 frames per second: every frame's fix near that frame's source.
  const VoxelMap map = BoxMap();
  const Pose pose = ArrayPose({1.5, 2.0, 0.6});
  Localizer localizer(map, TwoVoxelOptions());
  for (int f = 0; f < 15; ++f) {
    const Eigen::Vector3d source =
        Eigen::Vector3d(2.5, 5.0, 1.2) + 0.05 * f * Eigen::Vector3d::UnitX();
    const Estimate e = localizer.ProcessFrame(BoxFrame(f, 0.1 * f, pose, source, 2));
    ASSERT_EQ(e.status, EstimateStatus::kConverged) << "frame " << f;
    EXPECT_LT((*e.position - source).norm(), kTwoVoxels)
        << "frame " << f << " source " << source.transpose() << " estimate "
        << e.position->transpose();
  }
}

TEST(Localizer, DirectOnlyBaselineRuns) {
  // --max-order 0: one straight segment per signal. From one array pose the
  // direct ray alone cannot fix the range, and the reflected arrivals' straight
  // rays meet nowhere; the baseline must still run and report honestly.
  const VoxelMap map = BoxMap();
  LocalizerOptions options;
  options.tracer.max_order = 0;
  Localizer localizer(map, options);
  const Estimate e =
      localizer.ProcessFrame(BoxFrame(0, 0.0, ArrayPose({1.5, 2.0, 0.6}), {4.2, 5.1, 1.2}, 2));
  EXPECT_EQ(e.paths, 25);
  ASSERT_TRUE(e.position);
  EXPECT_TRUE(e.position->allFinite());
  EXPECT_TRUE(e.covariance->allFinite());
  EXPECT_GT(e.iterations, 0);
}

TEST(Localizer, SameSeedGivesTheSameEstimates) {
  const VoxelMap map = BoxMap();
  const Pose pose = ArrayPose({1.5, 2.0, 0.6});
  Estimate runs[2];
  for (Estimate& run : runs) {
    Localizer localizer(map, LocalizerOptions{});
    localizer.ProcessFrame(BoxFrame(0, 0.0, pose, {4.2, 5.1, 1.2}, 2));
    run = localizer.ProcessFrame(BoxFrame(1, 0.1, pose, {4.3, 5.1, 1.2}, 2));
  }
  ASSERT_TRUE(runs[0].position && runs[1].position);
  EXPECT_EQ(std::memcmp(runs[0].position->data(), runs[1].position->data(), 3 * sizeof(double)), 0);
  EXPECT_EQ(runs[0].iterations, runs[1].iterations);
}

TEST(Localizer, TheSignalsOrderDoesNotMatter) {
  // Three frames of the box's signals (order 2, with delays), each run as
  // given and with its signals shuffled: the same estimates, bit for bit.
  // The particle draws follow the signals, so before they were taken in one
  // order a front end that wrote the same signals in another order moved
  // the estimate as another seed would.
  const VoxelMap map = BoxMap();
  const Pose pose = ArrayPose({1.5, 2.0, 0.6});
  const Eigen::Vector3d source(4.2, 5.1, 1.2);
  const double c = SpeedOfSound(LocalizerOptions().tracer.air);
  std::mt19937_64 rng(31);
  std::vector<Observation> frames;
  for (int k = 0; k < 3; ++k) {
    Observation frame = BoxFrame(k, 0.25 * k, pose, source, 2);
    const auto images = ShoeboxImages(kRoom, source, 2);
    for (size_t n = 0; n < images.size(); ++n) {
      frame.signals[n].delay =
          ((images[n].position - pose.position).norm() - (source - pose.position).norm()) / c;
    }
    frames.push_back(frame);
  }
  for (int shuffle = 0; shuffle < 3; ++shuffle) {
    SCOPED_TRACE(shuffle);
    Localizer as_given(map, LocalizerOptions{}), shuffled(map, LocalizerOptions{});
    for (const Observation& frame : frames) {
      Observation other = frame;
      std::shuffle(other.signals.begin(), other.signals.end(), rng);
      const Estimate a = as_given.ProcessFrame(frame);
      const Estimate b = shuffled.ProcessFrame(other);
      ASSERT_EQ(a.status, b.status);
      ASSERT_TRUE(a.position && b.position);
      EXPECT_EQ(std::memcmp(a.position->data(), b.position->data(), 3 * sizeof(double)), 0);
      EXPECT_EQ(a.iterations, b.iterations);
      EXPECT_EQ(a.paths, b.paths);
    }
  }
}

TEST(Localizer, TheLastFrameScorePrefersTheSourceAndNeedsAFilterRun) {
  const VoxelMap map = BoxMap();
  Localizer localizer(map, LocalizerOptions{});
  const Pose pose = ArrayPose({1.5, 2.0, 0.6});
  const Eigen::Vector3d source(4.2, 5.1, 1.2);
  EXPECT_FALSE(localizer.LastFrameScore());  // no update yet
  localizer.ProcessFrame(Observation{0, 0.0, pose, {}});
  EXPECT_FALSE(localizer.LastFrameScore());  // silent: no filter ran

  localizer.ProcessFrame(BoxFrame(1, 0.25, pose, source, 2));
  const std::optional<FrameScore> score = localizer.LastFrameScore();
  ASSERT_TRUE(score);
  EXPECT_GT((*score)(source), (*score)(source + Eigen::Vector3d(0.0, -2.0, 0.0)) + 1.0);

  // The ascent from 0.3 m off climbs and stays within its radius.
  const Eigen::Vector3d start = source + Eigen::Vector3d(0.3, 0.0, 0.0);
  double top = 0.0;
  const Eigen::Vector3d peak = score->Ascend(start, 0.4, 0.1, 0.0125, &top);
  EXPECT_LE((peak - start).norm(), 0.4);
  EXPECT_GT(top, (*score)(start));
  EXPECT_DOUBLE_EQ(top, (*score)(peak));
  EXPECT_LT((peak - source).norm(), 0.15);

  localizer.ProcessFrame(Observation{2, 0.5, pose, {}});
  EXPECT_FALSE(localizer.LastFrameScore());  // silent again
}

TEST(Localizer, ArrayOutsideTheMapIsAnErrorNamingTheFrame) {
  const VoxelMap map = BoxMap();
  Localizer localizer(map, LocalizerOptions{});
  try {
    localizer.ProcessFrame(BoxFrame(17, 1.7, ArrayPose({9.0, 2.0, 0.6}), {4.2, 5.1, 1.2}, 1));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("frame 17"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("outside the map"));
  }
}

TEST(LocalizerOptions, ValidateNamesTheBadOption) {
  LocalizerOptions options;
  EXPECT_EQ(options.Validate(), "");
  options.pool_frames = 0;
  EXPECT_THAT(options.Validate(), ::testing::HasSubstr("pool_frames"));
  options = {};
  options.process_noise = std::nan("");
  EXPECT_THAT(options.Validate(), ::testing::HasSubstr("process_noise"));
  options = {};
  options.filter.num_particles = 0;
  EXPECT_THAT(options.Validate(), ::testing::HasSubstr("num_particles"));
  for (const double bad : {-0.5, std::nan(""), 1e300}) {
    options = {};
    options.challenge_evidence = bad;
    EXPECT_THAT(options.Validate(), ::testing::HasSubstr("challenge_evidence")) << bad;
    options = {};
    options.challenge_drift = bad;
    EXPECT_THAT(options.Validate(), ::testing::HasSubstr("challenge_drift")) << bad;
  }
  options = {};
  options.challenge_evidence = 0.0;
  options.challenge_drift = 0.0;
  EXPECT_EQ(options.Validate(), "");
}

}  // namespace
}  // namespace rassl
