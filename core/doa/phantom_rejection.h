// Phantom rejection (issue 10): two coherent plane waves that arrive
// together put a steered-response peak between them, at their bisector,
// where no sound comes from (core/doa/phantom_rejection.cpp explains).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace rassl {

// One peak of one search: its direction (unit) and the delay-and-sum
// beam's energy toward it.
struct PhantomCandidate {
  Eigen::Vector3d direction;
  double energy = 0.0;
};

// For each candidate of one search, whether it is a phantom: it lies near
// the bisecting great circle of two other candidates of the same search
// (about as far from one as from the other, not much farther than they are
// apart), both stronger (by steered cross-power) and at least
// min_pair_angle_deg apart.
std::vector<bool> FindPhantoms(const std::vector<PhantomCandidate>& candidates,
                               double min_pair_angle_deg);

}  // namespace rassl
