// Multichannel audio in memory: what a microphone array records and what
// `rassl doa` reads. Samples are float, one vector per channel (planar), all
// of one length, at one sample rate.
#pragma once

#include <cstdint>
#include <vector>

namespace rassl {

// What a recording may be (shared/spec/bad-input.md: refuse the implausible
// instead of allocating for it): WAV files, array files and the recordings
// rassl writes share these limits.
inline constexpr int kMaxAudioChannels = 64;
inline constexpr double kMinAudioSampleRate = 1000.0;    // Hz
inline constexpr double kMaxAudioSampleRate = 768000.0;  // Hz
// Samples (frames x channels) in one recording: 2^29, 2 GiB as float; 70
// minutes of 8 channels at 16 kHz, 23 minutes at 48 kHz.
inline constexpr int64_t kMaxAudioSamples = int64_t{1} << 29;

struct AudioBuffer {
  double sample_rate = 0.0;                  // Hz, > 0
  std::vector<std::vector<float>> channels;  // channels[c][n]; equal lengths

  int ChannelCount() const { return static_cast<int>(channels.size()); }
  int64_t FrameCount() const {
    return channels.empty() ? 0 : static_cast<int64_t>(channels.front().size());
  }
  double Duration() const { return sample_rate > 0 ? FrameCount() / sample_rate : 0.0; }
};

}  // namespace rassl
