// The time-resolved search's second stage: one frame's hop peaks
// (core/doa/hop_peaks.h) gathered into directions (core/doa/direction_clusters.cpp).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/doa/hop_peaks.h"

namespace rassl {

struct DirectionCluster {
  Eigen::Vector3d direction;  // unit, the energy-weighted mean of its peaks
  double energy = 0.0;        // the sum of its peaks' hop energies
  double score = 0.0;         // the sum of its peaks' scores (HopPeak::score)
  double trust = 0.0;         // the sum of its peaks' trusts (HopPeak::trust)
  double frequency = 0.0;     // Hz, of its strongest peak
  double spread_deg = 0.0;    // energy-weighted RMS angle of its peaks about `direction`
  int first_hop = 0;          // the earliest hop it was seen in
  int peaks = 0;
};

// Greedy from the strongest peak (by score): each peak not yet taken seeds a
// cluster of every untaken peak within cluster_angle_deg of the seed.
// Clusters strongest (by score) first.
std::vector<DirectionCluster> ClusterHopPeaks(const std::vector<HopPeak>& peaks,
                                              double cluster_angle_deg);

}  // namespace rassl
