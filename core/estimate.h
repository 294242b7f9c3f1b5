// The localizer's answer for one frame (rassl.estimate/1).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string_view>

namespace rassl {

enum class EstimateStatus { kConverged, kTracking, kNoSignal, kDiverged };

std::string_view ToString(EstimateStatus status);

struct Estimate {
  int64_t frame = 0;
  double time = 0.0;
  EstimateStatus status = EstimateStatus::kNoSignal;
  std::optional<Eigen::Vector3d> position;    // world, m
  std::optional<Eigen::Matrix3d> covariance;  // world, m^2
  double generalized_variance = 0.0;          // det(covariance), m^6
  int iterations = 0;
  int paths = 0;
  double latency_ms = 0.0;
};

}  // namespace rassl
