// Phantom rejection. Two coherent plane waves a and b (a wall reflection and
// its mirror partner, or a direct sound and a reflection inside one hop)
// interfere on the array: where the array is small against the wavelength
// the summed wavefront's phase advances as that of one wave from their
// (amplitude-weighted) bisector, and the steered response has a peak there,
// often the strongest (the classroom's hidden benchmark: 69% of its frames'
// strongest direction, issue 10). The steered response alone cannot tell that
// peak from a real source, but the delay-and-sum beam can: toward a or b one
// wave adds up coherently on every microphone, toward the bisector neither
// does, so the bisector beam's energy is below both. A candidate is dropped
// when two other candidates of the same search (a hop; the later peaks of
// the iterative search are a and b, since subtracting the phantom leaves
// their own lags) satisfy all of:
//   - a and b are at least min_pair_angle_deg apart (closer pairs are one
//     beam, nothing to explain);
//   - the candidate lies between them: angle(a, c) + angle(c, b) is within
//     kBetweenSlack of angle(a, b), and its angle to their midpoint is at
//     most kBisectorShare of angle(a, b) (unequal amplitudes pull the
//     phantom toward the stronger);
//   - both beams are stronger than the candidate's.
// A real source at the bisector of two simultaneous reflections is louder
// than they are (a reflection loses energy to its surfaces and to its longer
// path), so it is kept; its reflections arrive later than it, in later hops.
#include "core/doa/phantom_rejection.h"

#include <Eigen/Geometry>
#include <cmath>

namespace rassl {
namespace {

constexpr double kBisectorShare = 0.25;   // of angle(a, b), the phantom's offset from the midpoint
constexpr double kBetweenSlack = 0.05;    // rad (2.9 degrees) beyond the great circle a-b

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
      if (a == c || !(candidates[a].energy > x.energy)) continue;
      for (size_t b = a + 1; b < n && !phantom[c]; ++b) {
        if (b == c || !(candidates[b].energy > x.energy)) continue;
        const Eigen::Vector3d& da = candidates[a].direction;
        const Eigen::Vector3d& db = candidates[b].direction;
        const double ab = Angle(da, db);
        if (ab < min_pair || (da + db).norm() < 1e-9) continue;
        const double off_midpoint = Angle(x.direction, (da + db).normalized());
        const double detour = Angle(da, x.direction) + Angle(x.direction, db) - ab;
        phantom[c] = off_midpoint <= kBisectorShare * ab && detour <= kBetweenSlack;
      }
    }
  }
  return phantom;
}

}  // namespace rassl
