// Test helper: random geometry for seeded property loops.
#pragma once

#include <Eigen/Core>
#include <random>

namespace rassl::testing {

// A direction uniform on the unit sphere (a normalised Gaussian vector).
inline Eigen::Vector3d RandomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  Eigen::Vector3d d;
  do d = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
  while (d.norm() < 1e-6);
  return d.normalized();
}

}  // namespace rassl::testing
