// Scores of estimates against ground truth, as `rassl evaluate` reports them
// (issue 4): error statistics and the 95% ellipsoid's coverage.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace rassl {

struct ErrorStats {
  int count = 0;            // samples (frames with an estimate)
  double mean = 0.0;        // m
  double median = 0.0;      // m
  double p90 = 0.0;         // m, 90th percentile
  double stddev = 0.0;      // m, population standard deviation
  double within_0_5 = 0.0;  // share of samples with error <= 0.5 m
  double within_1 = 0.0;    // share of samples with error <= 1 m
};

// Statistics of a sample of non-negative errors; count 0 (and zeros) if empty.
ErrorStats SummarizeErrors(std::vector<double> errors);

// The p-th percentile (0..100) by linear interpolation between order
// statistics; nullopt for an empty sample.
std::optional<double> Percentile(std::vector<double> values, double p);

// The chi-square quantile of 3 degrees of freedom at 0.95: a point x lies in
// the 95% ellipsoid of N(mean, covariance) iff its squared Mahalanobis
// distance is at most this.
inline constexpr double kChiSquare3Dof95 = 7.814727903251178;

// Whether `truth` lies inside the 95% ellipsoid of (mean, covariance); false
// for a covariance that is not positive definite.
bool InsideEllipsoid95(const Eigen::Vector3d& mean, const Eigen::Matrix3d& covariance,
                       const Eigen::Vector3d& truth);

}  // namespace rassl
