// Microphone-array geometry (see core/microphone_array.h).
//
// The default array is a 0.3 m cube of eight microphones. The paper's robot
// carries a cube-shaped eight-microphone array with the embedded auditory
// system of Briere et al. (2008) running ManyEars, but gives no size; the
// direction-level `paper` front-end model (sim/presets.cpp) assumes the same
// 0.3 m cube for its merge angle, and the audio chain must hear through the
// same array. Its longest baseline, 0.52 m, is 24 samples of delay at 16 kHz.
#include "core/microphone_array.h"

#include <algorithm>

#include "core/check.h"

namespace rassl {

double MicrophoneArray::Aperture() const {
  double aperture = 0.0;
  for (size_t i = 0; i < positions_array.size(); ++i) {
    for (size_t j = i + 1; j < positions_array.size(); ++j) {
      aperture = std::max(aperture, (positions_array[i] - positions_array[j]).norm());
    }
  }
  return aperture;
}

MicrophoneArray CubeArray(double edge, double sample_rate) {
  RASSL_CHECK_MSG(edge > 0 && sample_rate > 0, "edge " << edge << ", rate " << sample_rate);
  MicrophoneArray array;
  array.sample_rate = sample_rate;
  const double h = 0.5 * edge;
  for (int corner = 0; corner < 8; ++corner) {
    array.positions_array.emplace_back((corner & 1) ? h : -h, (corner & 2) ? h : -h,
                                       (corner & 4) ? h : -h);
  }
  return array;
}

}  // namespace rassl
