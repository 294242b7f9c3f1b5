// Arrival times from the steered cross-power. A hop (8 ms) is far coarser
// than the delays between a direct sound and its first reflections (1-20 ms,
// and 0.1 ms wanted), so the time of a direction's arrival is measured on
// the samples themselves: every channel is whitened (divided by the root of
// the microphones' mean power spectrum over the span, zero outside the
// used band) and advanced by its delay toward the direction (exactly, as a
// phase ramp on the span's FFT), and the pairs' products summed,
//   P(t) = sum_{i<j} a_i(t) a_j(t) = ((sum_m a_m)^2 - sum_m a_m^2) / 2.
// The aligned sound adds up in every pair; a sound from another direction
// is misaligned by more than its correlation time (1/bandwidth, 0.2 ms for
// 2-7 kHz) in most pairs, so its products average out: unlike the beam's
// power, P carries no leakage floor from a stronger arrival. P is smoothed
// by a centred moving average of kSmoothing (0.5 ms), its maximum is taken
// where the direction was loud (its first hop), and the onset is where P
// last rises through half that maximum before it, interpolated linearly
// between samples. The onsets' differences are the delays; their common
// bias (half the rise of the smoothed onset) cancels.
#include "core/doa/arrival_times.h"

#include <algorithm>
#include <cmath>
#include <complex>

#include "core/fft.h"

namespace rassl {
namespace {

constexpr double kSmoothing = 0.0005;     // s
constexpr double kWhiteningFloor = 1e-8;  // of the largest mean power

}  // namespace

ArrivalTimes::ArrivalTimes(const MicrophoneArray& array, const DoaOptions& options)
    : positions_(array.positions_array),
      fs_(array.sample_rate),
      speed_of_sound_(options.speed_of_sound),
      min_frequency_(options.min_frequency),
      max_frequency_(options.max_frequency) {
  double largest = 0.0;
  for (const Eigen::Vector3d& p : positions_) largest = std::max(largest, p.norm());
  margin_ = static_cast<int>(std::ceil(largest / speed_of_sound_ * fs_)) + 16;
  smoothing_ = std::max(1, static_cast<int>(std::lround(kSmoothing * fs_)));
}

std::vector<double> ArrivalTimes::Onsets(const AudioBuffer& recording, int64_t start, int64_t span,
                                         const std::vector<OnsetQuery>& queries) const {
  using Complex = std::complex<double>;
  std::vector<double> onsets(queries.size(), 0.0);
  if (queries.empty() || span <= 0) return onsets;
  const int m = static_cast<int>(positions_.size());
  const int size = NextPowerOfTwo(static_cast<int>(span) + 2 * margin_);
  const RealFft fft(size);
  const int bins = fft.bins();

  // Every channel's spectrum over the span and its margins.
  std::vector<Complex> spectra(static_cast<size_t>(m) * bins);
  std::vector<double> time(size);
  const int64_t length = recording.FrameCount();
  for (int c = 0; c < m; ++c) {
    std::fill(time.begin(), time.end(), 0.0);
    for (int t = 0; t < size; ++t) {
      const int64_t at = start - margin_ + t;
      if (at >= 0 && at < length && t < span + 2 * margin_) time[t] = recording.channels[c][at];
    }
    fft.Forward(time, std::span<Complex>(spectra.data() + static_cast<size_t>(c) * bins, bins));
  }

  // The whitening weights, zero outside the band.
  std::vector<double> weight(bins, 0.0);
  double largest = 0.0;
  for (int k = 0; k < bins; ++k) {
    for (int c = 0; c < m; ++c) weight[k] += std::norm(spectra[static_cast<size_t>(c) * bins + k]);
    weight[k] /= m;
    largest = std::max(largest, weight[k]);
  }
  const double f_hi = max_frequency_ > 0.0 ? max_frequency_ : 0.5 * fs_;
  for (int k = 0; k < bins; ++k) {
    const double f = k * fs_ / size;
    const bool inside = k > 0 && k < bins - 1 && f >= min_frequency_ && f <= f_hi;
    weight[k] =
        inside ? 1.0 / std::sqrt(std::max(weight[k], kWhiteningFloor * largest + 1e-300)) : 0.0;
  }

  std::vector<Complex> shifted(bins);
  std::vector<double> sum(size), squares(size), power(size), smooth(size);
  for (size_t q = 0; q < queries.size(); ++q) {
    // The channels whitened and aligned toward the direction, and P(t).
    std::fill(sum.begin(), sum.end(), 0.0);
    std::fill(squares.begin(), squares.end(), 0.0);
    for (int c = 0; c < m; ++c) {
      // Microphone c hears the direction's sound -p_c.d / c earlier than the centre.
      const double advance = -positions_[c].dot(queries[q].direction) / speed_of_sound_;
      for (int k = 0; k < bins; ++k) {
        const double w = 2.0 * M_PI * k * fs_ / size;
        shifted[k] =
            spectra[static_cast<size_t>(c) * bins + k] * weight[k] * std::polar(1.0, w * advance);
      }
      fft.Inverse(shifted, time);
      for (int t = 0; t < size; ++t) {
        sum[t] += time[t];
        squares[t] += time[t] * time[t];
      }
    }
    for (int t = 0; t < size; ++t) power[t] = 0.5 * (sum[t] * sum[t] - squares[t]);

    // The centred moving average.
    const int half = smoothing_ / 2;
    double running = 0.0;
    for (int t = 0; t < size; ++t) {
      running += power[t];
      if (t >= smoothing_) running -= power[t - smoothing_];
      const int centre = t - half;
      if (centre >= 0) smooth[centre] = running / smoothing_;
    }
    for (int t = size - half; t < size; ++t) smooth[t] = smooth[std::max(0, size - half - 1)];

    // The maximum where the direction was loud, then back to half of it.
    const int64_t lo = std::clamp<int64_t>(margin_ + queries[q].search_begin, 0, size - 1);
    const int64_t hi =
        std::clamp<int64_t>(lo + std::max<int64_t>(1, queries[q].search_length), lo + 1, size);
    int64_t peak = lo;
    for (int64_t t = lo; t < hi; ++t) {
      if (smooth[t] > smooth[peak]) peak = t;
    }
    const double half_max = 0.5 * smooth[peak];
    int64_t t = peak;
    while (t > 0 && smooth[t - 1] > half_max) --t;
    double onset = static_cast<double>(t);
    if (t > 0 && smooth[t] > smooth[t - 1]) {
      onset = (t - 1) + (half_max - smooth[t - 1]) / (smooth[t] - smooth[t - 1]);
    }
    onsets[q] = (onset - margin_) / fs_;
  }
  return onsets;
}

}  // namespace rassl
