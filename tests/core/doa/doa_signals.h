// Test helper: multichannel recordings for the direction finder, rendered
// here independently of sim/ (no shared code with the simulator): each source
// signal is delayed onto every microphone exactly, by a phase ramp
// exp(-i 2 pi f tau_m) on a zero-padded FFT of the whole signal, with
// tau_m = delay - p_m.d / c for a far-field source in direction d (unit,
// from the array centre toward the source), or the spherical delays of a
// point source at a given distance.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <complex>
#include <random>
#include <vector>

#include "core/audio.h"
#include "core/fft.h"
#include "core/formats/microphone_array.h"

namespace rassl::testing {

inline constexpr double kTestSpeedOfSound = 343.0;

struct FarFieldSource {
  Eigen::Vector3d direction_array;  // unit, toward the source
  std::vector<double> signal;       // at the array centre, from sample 0
  double delay = 0.0;               // s, added to every microphone
  double gain = 1.0;
  // A point source at this distance (m) from the centre, > 0: spherical
  // delays |s - p_m| / c and gains r / |s - p_m| relative to the centre.
  double distance = 0.0;
};

// Gaussian white noise of the given RMS.
inline std::vector<double> WhiteNoise(int64_t length, double rms, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, rms);
  std::vector<double> x(length);
  for (double& v : x) v = normal(rng);
  return x;
}

// A silent recording of `length` samples on the array's channels.
inline AudioBuffer SilentRecording(const MicrophoneArray& array, int64_t length) {
  AudioBuffer recording;
  recording.sample_rate = array.sample_rate;
  recording.channels.assign(array.size(), std::vector<float>(length, 0.0f));
  return recording;
}

// Adds the far-field source to every channel (exact fractional delays; the
// FFT is padded so that no delayed sample wraps into the recording).
inline void AddSource(const MicrophoneArray& array, const FarFieldSource& source,
                      AudioBuffer* recording) {
  const int64_t length = recording->FrameCount();
  const int64_t margin =
      static_cast<int64_t>(std::ceil(
          (std::abs(source.delay) + array.Aperture() / kTestSpeedOfSound) * array.sample_rate)) +
      64;
  const int size = NextPowerOfTwo(static_cast<int>(
      std::max<int64_t>(length, static_cast<int64_t>(source.signal.size())) + 2 * margin));
  RealFft fft(size);
  std::vector<double> time(size, 0.0);
  std::copy(source.signal.begin(), source.signal.end(), time.begin());
  std::vector<std::complex<double>> spectrum(fft.bins()), delayed(fft.bins());
  fft.Forward(time, spectrum);
  for (int m = 0; m < array.size(); ++m) {
    const double tau =
        source.delay - array.positions_array[m].dot(source.direction_array) / kTestSpeedOfSound;
    for (int k = 0; k < fft.bins(); ++k) {
      const double f = k * array.sample_rate / size;
      delayed[k] = spectrum[k] * std::polar(source.gain, -2.0 * M_PI * f * tau);
    }
    delayed.back() = std::complex<double>(delayed.back().real(), 0.0);
    fft.Inverse(delayed, time);
    for (int64_t t = 0; t < length; ++t) recording->channels[m][t] += static_cast<float>(time[t]);
  }
}

// Adds independent white noise of the given power to every channel.
inline void AddNoise(double power, std::mt19937_64& rng, AudioBuffer* recording) {
  std::normal_distribution<double> normal(0.0, std::sqrt(power));
  for (auto& channel : recording->channels) {
    for (float& v : channel) v += static_cast<float>(normal(rng));
  }
}

// The mean power over channels of samples begin .. end - 1.
inline double MeanPower(const AudioBuffer& recording, int64_t begin, int64_t end) {
  double sum = 0.0;
  for (const auto& channel : recording.channels) {
    for (int64_t t = begin; t < end; ++t) sum += static_cast<double>(channel[t]) * channel[t];
  }
  return sum / (static_cast<double>(end - begin) * recording.ChannelCount());
}

// A clap: white noise under an exponential decay of time constant `decay` s.
inline std::vector<double> Clap(double duration, double decay, double rms, double sample_rate,
                                std::mt19937_64& rng) {
  std::vector<double> x = WhiteNoise(static_cast<int64_t>(duration * sample_rate), rms, rng);
  for (size_t t = 0; t < x.size(); ++t)
    x[t] *= std::exp(-static_cast<double>(t) / (decay * sample_rate));
  return x;
}

// The angle between two directions, degrees.
inline double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

}  // namespace rassl::testing
