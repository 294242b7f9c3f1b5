#include "core/localize/metrics.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace rassl {

std::optional<double> Percentile(std::vector<double> values, double p) {
  if (values.empty()) return std::nullopt;
  std::sort(values.begin(), values.end());
  // Rank p/100 * (n - 1) between the two nearest order statistics.
  const double rank = std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(values.size() - 1);
  const size_t below = static_cast<size_t>(std::floor(rank));
  const size_t above = std::min(below + 1, values.size() - 1);
  const double fraction = rank - static_cast<double>(below);
  return values[below] + fraction * (values[above] - values[below]);
}

ErrorStats SummarizeErrors(std::vector<double> errors) {
  ErrorStats stats;
  if (errors.empty()) return stats;
  const double n = static_cast<double>(errors.size());
  stats.count = static_cast<int>(errors.size());

  // Moments and shares.
  double sum = 0.0;
  for (double e : errors) {
    sum += e;
    stats.within_0_5 += e <= 0.5 ? 1.0 : 0.0;
    stats.within_1 += e <= 1.0 ? 1.0 : 0.0;
  }
  stats.mean = sum / n;
  double squares = 0.0;
  for (double e : errors) squares += (e - stats.mean) * (e - stats.mean);
  stats.stddev = std::sqrt(squares / n);
  stats.within_0_5 /= n;
  stats.within_1 /= n;

  // Order statistics.
  stats.median = *Percentile(errors, 50.0);
  stats.p90 = *Percentile(errors, 90.0);
  return stats;
}

bool InsideEllipsoid95(const Eigen::Vector3d& mean, const Eigen::Matrix3d& covariance,
                       const Eigen::Vector3d& truth) {
  const Eigen::LLT<Eigen::Matrix3d> llt(covariance);
  if (llt.info() != Eigen::Success) return false;
  const Eigen::Vector3d delta = truth - mean;
  const double mahalanobis_squared = delta.dot(llt.solve(delta));
  return std::isfinite(mahalanobis_squared) && mahalanobis_squared <= kChiSquare3Dof95;
}

}  // namespace rassl
