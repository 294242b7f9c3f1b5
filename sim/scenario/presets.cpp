#include "sim/scenario/presets.h"

#include <cmath>

namespace rassl::sim {

std::optional<FrontEndSpec> FrontEndPreset(std::string_view name) {
  FrontEndSpec spec;
  spec.preset = std::string(name);
  if (name == "ideal") {
    spec.detection_floor_db = 0.0;  // report every arrival, however weak
    return spec;
  }
  if (name == "paper") {
    // ManyEars' beamformer with a cube array of about 0.3 m edge: at 3 kHz
    // (lambda = 0.11 m) its main lobe is about lambda / D = 0.38 rad wide,
    // so arrivals within about 20 degrees are one peak.
    spec.merge_angle_deg = 20.0;
    // ManyEars and ODAS track at most 4 sources per frame by default.
    spec.max_directions = 4;
    // Valin et al. report a few degrees of error for a direct source and
    // more under reverberation; 5 degrees is their reverberant-room figure.
    spec.angular_noise_deg = 5.0;
    // Peaks more than 20 dB below the strongest fall under the detection
    // threshold of the steered-response power search.
    spec.detection_floor_db = 20.0;
    // Energy of a beamformer peak scatters by a few dB between frames.
    spec.energy_noise_db = 2.0;
    // A weak frame misses about one reported arrival in ten.
    spec.miss_probability = 0.1;
    // Reverberation and noise give about one spurious peak every 3 frames.
    spec.clutter_rate = 0.3;
    // An arrival time read off a cross-correlation sampled at 16 kHz is
    // resolved to one sample, T = 62.5 us: read to the nearest lag, its error
    // is uniform in [-T/2, T/2], standard deviation T / sqrt(12) = 18 us. A
    // reported delay is the difference of two such readings (the arrival's
    // and the frame's first), so its error has sqrt(2) times that, 25.5 us.
    spec.delay_noise = 1.0 / (16000.0 * std::sqrt(12.0));
    return spec;
  }
  return std::nullopt;
}

std::optional<MapModelSpec> MapModelPreset(std::string_view name) {
  MapModelSpec spec;
  if (name == "ideal") return spec;
  if (name == "slam") {
    // RTAB-Map OctoMaps are commonly published at 5-10 cm voxels.
    spec.resolution = 0.1;
    // Depth noise of a Kinect at 2-4 m is a few cm: a voxel in 20 lands
    // in a neighbour.
    spec.jitter = 0.05;
    // Dark, glossy or unseen patches leave 2% of the surface unmapped.
    spec.hole_rate = 0.02;
    // Spurious returns (speckle, people passing) add 0.5% stray voxels.
    spec.outlier_rate = 0.005;
    // Loop-closed indoor SLAM drifts a few cm and under a degree.
    spec.pose_error_position = 0.03;
    spec.pose_error_angle_deg = 0.5;
    return spec;
  }
  return std::nullopt;
}

}  // namespace rassl::sim
