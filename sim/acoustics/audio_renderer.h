// What the microphones record (method and choices: sim/acoustics/audio_renderer.cpp):
// for each microphone, the sum over the specular paths seen from it of the
// source signal through a fractional delay, spreading, air attenuation and
// the band absorptions of its surfaces; a diffuse late tail matched to the
// room's reverberation time; and sensor noise at the scenario's SNR.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/audio.h"
#include "core/formats/microphone_array.h"
#include "sim/acoustics/image_sources.h"
#include "sim/scenario/scenario.h"

namespace rassl::sim {

struct AudioSummary {
  int64_t samples = 0;              // per channel
  int64_t paths = 0;                // specular paths rendered over all microphones and frames
  double reverberation_time = 0.0;  // s, T60 of the late tail at 1 kHz (0 if off)
  std::array<double, 7> reverberation_times{};  // s, per octave band (zeros if off)
  double tail_start = 0.0;    // s after emission where the late tail begins (0 if off)
  double signal_power = 0.0;  // of the noise-free sound where it arrives, before `gain`
  double noise_std = 0.0;     // of the sensor noise, in the recording's units
  // Per source: the path energy (truth.jsonl's `energy`) at which an
  // arrival's power at its loudest equals the sensor noise's; 0 without
  // noise. An arrival's level above the noise floor is 10 log10(energy /
  // this). The emitted sound's power at its loudest is its level^2 x power
  // times, for a clap, its envelope's peak squared (unit-RMS noise; the
  // peak ends the onset: 0.51 for 10 ms), for a tone 1/2 (a sine at the
  // window's peak), for a file the WAV's mean square (its loudness while it
  // plays).
  std::vector<double> noise_floor_energy;
  double gain = 1.0;     // the one factor that puts the peak at -6 dBFS (0.5)
  double seconds = 0.0;  // wall time
};

struct AudioRecording {
  AudioBuffer audio;      // one channel per microphone
  MicrophoneArray array;  // the microphones, at audio.sample_rate
  AudioSummary summary;
};

// Renders the scenario's audio (scenario.audio must be set) on the room of
// `solver`; deterministic in `seed`. The microphones must be in the air at
// every frame (Simulator::RenderAudio checks). Throws rassl::Error naming
// the scenario file for a sound the rendering cannot use: a WAV file that
// is unreadable, not mono or at another sample rate, a tone at or above
// half the sample rate, a mesh surface without absorption.
AudioRecording RenderAudio(const Scenario& scenario, const ImageSourceSolver& solver,
                           uint64_t seed);

}  // namespace rassl::sim
