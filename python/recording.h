// Recordings between rassl (AudioBuffer: one std::vector<float> per channel)
// and numpy (one float32 array of shape (channels, samples), C order).
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <cstring>
#include <utility>

#include "core/audio.h"
#include "core/error.h"

namespace rassl::python {

namespace py = pybind11;

// The recording as one numpy array. Each channel is copied into it once and
// freed as soon as it is copied, so the samples are held twice only one
// channel at a time: what remains is the numpy buffer alone.
inline py::array_t<float> ToNumpy(AudioBuffer&& audio) {
  const auto channels = static_cast<py::ssize_t>(audio.ChannelCount());
  const auto samples = static_cast<py::ssize_t>(audio.FrameCount());
  py::array_t<float> out({channels, samples});
  float* data = out.mutable_data();
  for (py::ssize_t c = 0; c < channels; ++c) {
    std::vector<float> channel = std::move(audio.channels[c]);
    std::memcpy(data + c * samples, channel.data(), sizeof(float) * channel.size());
  }
  return out;
}

// A numpy recording (channels, samples) as rassl's AudioBuffer (a copy: the
// direction finder reads channels as separate vectors).
inline AudioBuffer FromNumpy(const py::array_t<float, py::array::c_style | py::array::forcecast>& a,
                             double sample_rate) {
  if (a.ndim() != 2) throw Error("recording", 0, "must be a 2-D array (channels, samples)");
  if (!(sample_rate >= kMinAudioSampleRate && sample_rate <= kMaxAudioSampleRate)) {
    throw Error("recording", 0, "sample_rate out of range");
  }
  if (a.shape(0) < 1 || a.shape(0) > kMaxAudioChannels) {
    throw Error("recording", 0, "channels (the first axis) must be 1 .. 64");
  }
  if (a.shape(0) * a.shape(1) > kMaxAudioSamples) {
    throw Error("recording", 0, "more samples than a recording may have (2^29)");
  }
  AudioBuffer audio;
  audio.sample_rate = sample_rate;
  const float* data = a.data();
  for (py::ssize_t c = 0; c < a.shape(0); ++c) {
    audio.channels.emplace_back(data + c * a.shape(1), data + (c + 1) * a.shape(1));
    for (float v : audio.channels.back()) {
      if (!std::isfinite(v)) throw Error("recording", 0, "a sample is not finite");
    }
  }
  return audio;
}

}  // namespace rassl::python
