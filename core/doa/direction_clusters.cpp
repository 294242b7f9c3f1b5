// Clustering a frame's hop peaks into directions. An arrival is loud for one
// to three hops (a 10 ms clap, 8 ms hops overlapping by half), and each of
// those hops finds it within the correlation's noise (a degree or so at
// 20 dB); a reflection or its mirror partner arrives from another direction,
// so it seeds its own cluster whether it comes in the same hop or a later one.
// The seed is the strongest peak (by score, core/doa/hop_peaks.cpp), not a running mean, so a
// cluster cannot drift along a chain of peaks toward a neighbour. The spread is what the hops
// disagree by; with one peak it is 0 (the caller floors it).
//
// A cluster's score, which ranks the frame's directions, is the sum of its
// peaks' (the hops' powers of a sound sum to its energy, core/doa/hop_peaks.h).
// The best peak's alone was measured instead (2026-12-23, `rassl evaluate
// --front-end audio --orders 4`, the nine audio scenes of the README's issue-10
// tables with 8 seeds, mean position error, sum -> best): behind_partition
// 1.74 -> 0.71 m (two of its three seeds on a wrong fix freed), stationary
// 0.12 -> 0.06 m (one), but hidden 0.37 -> 0.47 m (seed 102 onto a wrong
// fix, 0.20 -> 1.28 m), four obstacles 0.11 -> 0.12 m; through the audio
// chain on the standard suite's 216 worlds (order 4) around the corner
// moving improved (median 0.52 -> 0.41 m) and static lost (p90 1.64 -> 4.44
// m), all worlds 0.145 -> 0.148 m median: a different choice of the four
// kept, not a better one, so the sum stays.
#include "core/doa/direction_clusters.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>

namespace rassl {
namespace {

double Angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace

std::vector<DirectionCluster> ClusterHopPeaks(const std::vector<HopPeak>& peaks,
                                              double cluster_angle_deg) {
  // Peaks strongest (by score) first (ties keep their order).
  std::vector<size_t> order(peaks.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return peaks[a].score > peaks[b].score; });
  const double limit = cluster_angle_deg * M_PI / 180.0;
  std::vector<bool> taken(peaks.size(), false);
  std::vector<DirectionCluster> clusters;
  for (size_t i : order) {
    if (taken[i]) continue;
    // The seed's members, their energy-weighted mean direction.
    std::vector<size_t> members;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (size_t j : order) {
      if (taken[j] || Angle(peaks[i].direction, peaks[j].direction) > limit) continue;
      taken[j] = true;
      members.push_back(j);
      sum += peaks[j].energy * peaks[j].direction;
    }
    DirectionCluster c;
    c.direction = sum.norm() > 0.0 ? sum.normalized() : peaks[i].direction;
    c.frequency = peaks[i].frequency;
    c.first_hop = peaks[i].hop;
    double squares = 0.0;
    for (size_t j : members) {
      c.energy += peaks[j].energy;
      c.score += peaks[j].score;
      c.trust += peaks[j].trust;
      c.first_hop = std::min(c.first_hop, peaks[j].hop);
      const double a = Angle(c.direction, peaks[j].direction);
      squares += peaks[j].energy * a * a;
    }
    c.spread_deg = std::sqrt(squares / c.energy) * 180.0 / M_PI;
    c.peaks = static_cast<int>(members.size());
    clusters.push_back(c);
  }
  return clusters;
}

}  // namespace rassl
