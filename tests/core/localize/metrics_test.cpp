#include "core/localize/metrics.h"

#include <gtest/gtest.h>

#include <random>

namespace rassl {
namespace {

TEST(Metrics, SummaryOfKnownSample) {
  const ErrorStats stats = SummarizeErrors({0.2, 0.4, 0.6, 0.8, 1.0, 3.0});
  EXPECT_EQ(stats.count, 6);
  EXPECT_DOUBLE_EQ(stats.mean, 1.0);
  EXPECT_DOUBLE_EQ(stats.median, 0.7);
  EXPECT_DOUBLE_EQ(stats.within_0_5, 2.0 / 6.0);
  EXPECT_DOUBLE_EQ(stats.within_1, 5.0 / 6.0);
  // p90: rank 0.9 * 5 = 4.5, halfway between 1.0 and 3.0.
  EXPECT_DOUBLE_EQ(stats.p90, 2.0);
  EXPECT_NEAR(stats.stddev, std::sqrt((0.64 + 0.36 + 0.16 + 0.04 + 0 + 4.0) / 6.0), 1e-12);
}

TEST(Metrics, EmptySampleHasNoStatistics) {
  EXPECT_EQ(SummarizeErrors({}).count, 0);
  EXPECT_FALSE(Percentile({}, 50.0).has_value());
}

// Samples drawn from N(0, C) fall inside the 95% ellipsoid 95% of the time.
TEST(Metrics, EllipsoidCoverageOfGaussianSamplesIsNinetyFivePercent) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  Eigen::Matrix3d a;
  a << 0.5, 0.1, 0.0, 0.0, 0.2, 0.05, 0.0, 0.0, 0.1;
  const Eigen::Matrix3d covariance = a * a.transpose();
  const Eigen::Vector3d mean(1.0, 2.0, 3.0);
  const int n = 20000;
  int inside = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d z(normal(rng), normal(rng), normal(rng));
    inside += InsideEllipsoid95(mean, covariance, mean + a * z) ? 1 : 0;
  }
  // Binomial standard error at n = 20000 is 0.0015; 0.006 is four of them.
  constexpr double kCoverageTolerance = 0.006;
  EXPECT_NEAR(static_cast<double>(inside) / n, 0.95, kCoverageTolerance);
}

TEST(Metrics, SingularCovarianceHoldsNothing) {
  EXPECT_FALSE(
      InsideEllipsoid95(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero(), Eigen::Vector3d::Zero()));
}

}  // namespace
}  // namespace rassl
