// What the microphones record (method and choices: sim/audio_renderer.cpp):
// for each microphone, the sum over the specular paths seen from it of the
// source signal through a fractional delay, spreading, air attenuation and
// the band absorptions of its surfaces; a diffuse late tail matched to the
// room's reverberation time; and sensor noise at the scenario's SNR.
#pragma once

#include <cstdint>

#include "core/audio.h"
#include "core/microphone_array.h"
#include "sim/image_sources.h"
#include "sim/scenario.h"

namespace rassl::sim {

struct AudioSummary {
  int64_t samples = 0;               // per channel
  int64_t paths = 0;                 // specular paths rendered over all microphones and frames
  double reverberation_time = 0.0;   // s, T60 of the late tail (0 if off)
  double noise_std = 0.0;            // of the sensor noise, in the recording's units
  double seconds = 0.0;              // wall time
};

struct AudioRecording {
  AudioBuffer audio;        // one channel per microphone
  MicrophoneArray array;    // the microphones, at audio.sample_rate
  AudioSummary summary;
};

// Renders the scenario's audio (scenario.audio must be set) on the room of
// `solver`; deterministic in `seed`.
AudioRecording RenderAudio(const Scenario& scenario, const ImageSourceSolver& solver,
                           uint64_t seed);

}  // namespace rassl::sim
