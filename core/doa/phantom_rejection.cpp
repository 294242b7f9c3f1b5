// Phantom rejection. Two coherent plane waves a and b (a wall reflection and
// its mirror partner, or a direct sound and a reflection inside one hop)
// interfere on the array: where the array is small against the wavelength
// the summed wavefront's phase advances as that of one wave from their
// (amplitude-weighted) bisector, and the steered response has a peak there,
// often the strongest (the classroom's hidden benchmark: 69% of its frames'
// strongest direction, issue 10). The steered response alone cannot tell that
// peak from a real source, and neither can the beam's power alone. A candidate is dropped
// when two other candidates of the same search (a hop; the later peaks of
// the iterative search are a and b, since subtracting the phantom leaves
// their own lags) satisfy all of:
//   - a and b are at least min_pair_angle_deg apart (closer pairs are one
//     beam, nothing to explain);
//   - the candidate is (nearly) as far from a as from b: the interference
//     pattern of two waves is symmetric about the great circle that bisects
//     them, and its peaks lie near it, at their midpoint and off it (seen in
//     tests/core/doa/hop_directions_test.cpp); unequal amplitudes pull it
//     toward the stronger, so the two angles may differ by kEquidistantShare
//     of angle(a, b), and neither may exceed kReach times it;
//   - both are stronger (by steered cross-power) than the candidate, the
//     issue's rule ("explained by two stronger arrivals"). Half as strong
//     was tried, since a symmetric array's mirrored pairs align the two
//     waves' cross terms toward the bisector and the phantom can be as
//     strong as the waves (the stationary benchmark's south and north walls,
//     10.2 ms after the direct sound); it dropped one of two independent
//     sources 60 degrees apart in tests/tools/audio_doa_integration_test.
// The price: a real sound at the bisector of two stronger ones in the same
// hop is dropped too; a direct sound is the strongest of its hop.
#include "core/doa/phantom_rejection.h"

#include <Eigen/Geometry>
#include <cmath>

namespace rassl {
namespace {

constexpr double kEquidistantShare = 0.3;  // |angle(a, c) - angle(b, c)| / angle(a, b), at most
constexpr double kStrength = 1.0;          // a's and b's energy / the candidate's, above
constexpr double kReach = 1.25;            // max(angle(a, c), angle(b, c)) / angle(a, b), at most

double Angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace

std::vector<bool> FindPhantoms(const std::vector<PhantomCandidate>& candidates,
                               double min_pair_angle_deg) {
  const double min_pair = min_pair_angle_deg * M_PI / 180.0;
  const size_t n = candidates.size();
  std::vector<bool> phantom(n, false);
  for (size_t c = 0; c < n; ++c) {
    // Every pair of other, stronger candidates that could explain c.
    const PhantomCandidate& x = candidates[c];
    for (size_t a = 0; a < n && !phantom[c]; ++a) {
      if (a == c || !(candidates[a].energy > kStrength * x.energy)) continue;
      for (size_t b = a + 1; b < n && !phantom[c]; ++b) {
        if (b == c || !(candidates[b].energy > kStrength * x.energy)) continue;
        const Eigen::Vector3d& da = candidates[a].direction;
        const Eigen::Vector3d& db = candidates[b].direction;
        const double ab = Angle(da, db);
        if (ab < min_pair || (da + db).norm() < 1e-9) continue;
        const double to_a = Angle(da, x.direction), to_b = Angle(db, x.direction);
        phantom[c] =
            std::abs(to_a - to_b) <= kEquidistantShare * ab && std::max(to_a, to_b) <= kReach * ab;
      }
    }
  }
  return phantom;
}

}  // namespace rassl
