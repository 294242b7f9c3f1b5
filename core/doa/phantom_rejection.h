// Phantom rejection (issue 10): coherent plane waves that arrive together
// put steered-response peaks where no sound comes from: at the bisector of
// two, in the mirror plane of waves mirrored across a plane of the array's
// symmetry, and at a strong wave's mirror image across such a plane
// (core/doa/phantom_rejection.cpp explains the three rules).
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

// The second rule: whether the pairs that hear a peak are only those whose
// baselines lie in one plane. A plane wave is heard by every pair (each
// pair's whitened correlation at its lag is its share of the hop's power);
// an interference peak by the pairs that cannot tell the waves apart, those
// whose baselines are perpendicular to the difference of their directions.
// The least PlanarSupport::Ratio of a peak that is kept, in the hops and in
// the continuous mode (core/doa/hop_peaks.cpp gives the measurements that
// set it).
inline constexpr double kPlanarShare = 0.2;

class PlanarSupport {
 public:
  // The pairs' baselines (p_i - p_j, any length; a zero baseline counts in
  // no direction).
  explicit PlanarSupport(const std::vector<Eigen::Vector3d>& baselines);

  // For the pairs' correlations at a peak's lags (in the baselines' order):
  // the lowest over unit normals n of their mean weighted by (b.n)^2 (the
  // pairs along n), over their plain mean; 0 when the mean is <= 0, 1 when
  // no normal is seen by any pair. A plane wave gives about 1, a peak heard
  // only by the pairs perpendicular to some n about 0.
  double Ratio(const std::vector<double>& pair_values) const;

 private:
  // Per normal, the pairs' weights (b.n)^2 / |b|^2 over their sum; normals
  // no pair sees are left out.
  std::vector<std::vector<double>> weights_;
};

// The third rule's planes: the unit normals (one of each sign pair) of the
// planes through the microphones' centroid across which the array is its
// own mirror image (every microphone reflects onto one within 1e-3 of the
// array's radius). A cube has nine: its three mid-planes and six diagonal
// planes; a ring of eight, eight through its axis; an array with no such
// plane, none. A plane that holds every microphone (a planar array's own)
// is not one of them: there every pair hears a wave and its image alike.
std::vector<Eigen::Vector3d> ArrayMirrorPlanes(const std::vector<Eigen::Vector3d>& microphones);

// For each peak of one search (directions unit, scores > 0), whether it is
// a mirror ghost: within kGhostAngleDeg of the mirror image, across one of
// the planes (normals as ArrayMirrorPlanes gives them), of another peak of
// the same search at least kGhostStrength times its score.
inline constexpr double kGhostAngleDeg = 6.0;
inline constexpr double kGhostStrength = 2.0;
std::vector<bool> FindMirrorGhosts(const std::vector<Eigen::Vector3d>& directions,
                                   const std::vector<double>& scores,
                                   const std::vector<Eigen::Vector3d>& mirror_normals);

// The pairs' correlations at a peak's lags (as PlanarSupport::Ratio takes
// them): their coefficient of variation, standard deviation over mean;
// infinite when the mean is <= 0. A lone plane wave gives every pair its
// share of the power, so little; an interference peak more. It orders the
// reported directions, most trusted first (core/doa/hop_peaks.cpp,
// core/doa/continuous_directions.cpp).
double PairSpread(const std::vector<double>& pair_values);

// A peak's trust, what both modes order their directions by: its strength
// (the hops' score, the continuous mode's SRP) over (1 + PairSpread)^2 (the
// power measured in core/doa/hop_peaks.cpp and continuous_directions.cpp).
double SpreadTrust(double strength, const std::vector<double>& pair_values);

}  // namespace rassl
