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
// bias (half the rise of the smoothed onset) cancels. (0.35 and 0.7 of the
// maximum instead of half, 2026-12-24, `rassl evaluate` on the nine audio
// scenes of the README's issue-10 tables: delays within 0.2 ms the same
// within a point on all nine, positions within 0.013 m: after the
// refinement below, the fraction hardly matters.)
//
// An onset is an envelope's: a reflection 5-15 ms after the direct sound
// rises while the direct sound's decay and other arrivals' products are
// still there, which moved it by up to 1.5 ms (stationary classroom: 63% of
// the delays within 0.2 ms). A reflection is a copy of the sound it
// reflects, so each delay after the earliest direction's is then refined
// on the waveforms: the cross-correlation of the two directions' whitened
// beams, pairs of different microphones only, peaks at their arrivals'
// difference, 0.1 ms wide for 2-7 kHz. (The same pair-product rule as
// above: a microphone's product with itself, its own noise and every pair
// of arrivals at their lag, is not filtered by direction at all; with it,
// 53% of the stationary classroom's delays were within 0.2 ms, not 86%.)
// It is searched within kDelayRefineWindow of the onsets' difference (a
// wider search finds other arrivals' peaks) and interpolated by a parabola.
// Share of delays within 0.2 ms of their path's (`rassl evaluate
// --front-end audio --seeds 3 --orders 4`, dly<0.2), onsets alone ->
// refined: stationary classroom 0.72 -> 0.89, moving 0.72 -> 0.82, four
// obstacles 0.73 -> 0.80, hidden 0.48 -> 0.51; the two-arrival test of
// tests/core/doa/hop_directions_test.cpp: 8 -> 18 of its 19 found
// reflections within 0.1 ms. The window was chosen on the first, second,
// third and hidden benchmarks' recordings (one seed, a script over `rassl
// doa`'s output, each delay but the earliest's; within 0.2 ms at 1 / 1.5 /
// 2 ms: 83 / 86 / 80%, 81 / 82 / 81%, 70 / 72 / 69%, 31 / 29 / 29%; onsets
// alone 63, 62, 66, 24%).
//
// What is left on the stationary recording (seed 101, 480 directions, 425
// within 0.2 ms) was a direction nearest a weak order-4 path (18), which
// turned out to be a ghost, the floor reflection's mirror image across the
// cube's y = 0 plane (since dropped, core/doa/phantom_rejection.h: 435
// within 0.2 ms), and one reflection whose onset and correlation peak are
// taken from the mirror pair of wall reflections 1.9 ms before it, 48
// degrees away (25).
// Leaving out of P(t), and of the refinement's cross-correlation, the pairs
// that hear another of the frame's hop directions (at least 0.2 / 1 / 2x as
// loud) within 0.07-0.2 ms of this direction's lag, at least 10 pairs kept,
// gave 400-429 (2026-12-23): the leak is not confined to a few pairs.
//
// Continuous sound has no onset to start from (CopyDelays, for
// core/doa/continuous_directions.h): the same cross-correlation, over the
// frame's whole period, searched within +-max_delay of zero, each direction
// against the first given (the strongest), then counted from the least.
// Its FFT is padded by the lags searched, so that none wraps around.
#include "core/doa/arrival_times.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <span>
#include <vector>

#include "core/complex_product.h"
#include "core/fft.h"

namespace rassl {
namespace {

using Complex = std::complex<double>;

constexpr double kSmoothing = 0.0005;     // s
constexpr double kWhiteningFloor = 1e-8;  // of the largest mean power

// The search half-width of the cross-correlation around the onsets'
// difference (see the top of this file).
constexpr double kDelayRefineWindow = 0.0015;  // s

// x[k] exp(i w_k advance), w_k = 2 pi k fs / size, for k = 0 .. bins - 1:
// a delay as a phase ramp, the phasor advanced by rotations. Four phasors
// take every fourth bin each, rotated by step^4: one phasor's chain of
// products, bin after bin, was this loop's latency (a twentieth of `rassl
// doa`'s run time). The rounding error grows by ~1e-16 a rotation: 1e-12
// after 8k bins, a quarter of that here.
void Align(std::span<const Complex> x, double advance, double fs, int size,
           std::span<Complex> out) {
  constexpr int kStreams = 4;
  const Complex step = std::polar(1.0, 2.0 * M_PI * fs / size * advance);
  std::array<Complex, kStreams> phasor;
  phasor[0] = Complex(1.0, 0.0);
  for (int s = 1; s < kStreams; ++s) phasor[s] = Product(phasor[s - 1], step);
  const Complex stride = Product(phasor[kStreams - 1], step);
  const size_t whole = x.size() - x.size() % kStreams;
  for (size_t k = 0; k < whole; k += kStreams) {
    for (int s = 0; s < kStreams; ++s) {
      out[k + s] = Product(x[k + s], phasor[s]);
      phasor[s] = Product(phasor[s], stride);
    }
  }
  for (size_t k = whole; k < x.size(); ++k) out[k] = Product(x[k], phasor[k - whole]);
}

}  // namespace

struct ArrivalTimes::Spectra {
  RealFft fft;
  std::vector<Complex> channels;  // whitened, channel after channel, fft.bins() each

  std::span<const Complex> Channel(int c) const {
    return {channels.data() + static_cast<size_t>(c) * fft.bins(), static_cast<size_t>(fft.bins())};
  }
};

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

ArrivalTimes::Spectra ArrivalTimes::Whitened(const AudioBuffer& recording, int64_t start,
                                             int64_t span, int padding) const {
  const int m = static_cast<int>(positions_.size());
  Spectra spectra{RealFft(NextPowerOfTwo(static_cast<int>(span) + 2 * margin_ + padding)), {}};
  const int size = spectra.fft.size();
  const int bins = spectra.fft.bins();

  // Every channel's spectrum over the span and its margins.
  std::vector<Complex>& channels = spectra.channels;
  channels.resize(static_cast<size_t>(m) * bins);
  std::vector<double> time(size);
  const int64_t length = recording.FrameCount();
  for (int c = 0; c < m; ++c) {
    std::fill(time.begin(), time.end(), 0.0);
    for (int t = 0; t < size; ++t) {
      const int64_t at = start - margin_ + t;
      if (at >= 0 && at < length && t < span + 2 * margin_) time[t] = recording.channels[c][at];
    }
    spectra.fft.Forward(time,
                        std::span<Complex>(channels.data() + static_cast<size_t>(c) * bins, bins));
  }

  // The whitening weights, zero outside the band.
  std::vector<double> weight(bins, 0.0);
  double largest = 0.0;
  for (int k = 0; k < bins; ++k) {
    for (int c = 0; c < m; ++c) weight[k] += std::norm(channels[static_cast<size_t>(c) * bins + k]);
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
  for (int c = 0; c < m; ++c) {
    for (int k = 0; k < bins; ++k) channels[static_cast<size_t>(c) * bins + k] *= weight[k];
  }
  return spectra;
}

std::vector<double> ArrivalTimes::Onsets(const AudioBuffer& recording, int64_t start, int64_t span,
                                         const std::vector<OnsetQuery>& queries) const {
  if (queries.empty() || span <= 0) return std::vector<double>(queries.size(), 0.0);
  return Onsets(Whitened(recording, start, span), queries);
}

std::vector<double> ArrivalTimes::Onsets(const Spectra& spectra,
                                         const std::vector<OnsetQuery>& queries) const {
  std::vector<double> onsets(queries.size(), 0.0);
  const int m = static_cast<int>(positions_.size());
  const int size = spectra.fft.size();
  const int bins = spectra.fft.bins();
  std::vector<Complex> shifted(bins);
  std::vector<double> time(size), sum(size), squares(size), power(size), smooth(size);
  for (size_t q = 0; q < queries.size(); ++q) {
    // The channels whitened and aligned toward the direction, and P(t).
    std::fill(sum.begin(), sum.end(), 0.0);
    std::fill(squares.begin(), squares.end(), 0.0);
    for (int c = 0; c < m; ++c) {
      // Microphone c hears the direction's sound -p_c.d / c earlier than the centre.
      const double advance = -positions_[c].dot(queries[q].direction) / speed_of_sound_;
      Align(spectra.Channel(c), advance, fs_, size, shifted);
      spectra.fft.Inverse(shifted, time);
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

ArrivalTimes::Reference ArrivalTimes::Aligned(const Spectra& spectra,
                                              const Eigen::Vector3d& direction) const {
  // Every channel advanced by its delay toward the direction, and their sum.
  const int m = static_cast<int>(positions_.size());
  const int size = spectra.fft.size();
  const int bins = spectra.fft.bins();
  Reference reference;
  reference.aligned.resize(static_cast<size_t>(m) * bins);
  reference.beam.assign(bins, Complex(0.0));
  for (int c = 0; c < m; ++c) {
    const double advance = -positions_[c].dot(direction) / speed_of_sound_;
    std::span<Complex> channel(reference.aligned.data() + static_cast<size_t>(c) * bins, bins);
    Align(spectra.Channel(c), advance, fs_, size, channel);
    for (int k = 0; k < bins; ++k) reference.beam[k] += channel[k];
  }
  return reference;
}

void ArrivalTimes::BeamCorrelation(const Spectra& spectra, const Reference& reference,
                                   const Eigen::Vector3d& direction,
                                   std::vector<double>* correlation) const {
  // The beams' cross-spectrum without each microphone's product with
  // itself: B conj(B_ref) - sum_c A_c conj(A_c,ref).
  const int m = static_cast<int>(positions_.size());
  const int size = spectra.fft.size();
  const int bins = spectra.fft.bins();
  std::vector<Complex> aligned(bins), beam(bins, Complex(0.0)), cross(bins, Complex(0.0));
  for (int c = 0; c < m; ++c) {
    const double advance = -positions_[c].dot(direction) / speed_of_sound_;
    Align(spectra.Channel(c), advance, fs_, size, aligned);
    const Complex* b = reference.aligned.data() + static_cast<size_t>(c) * bins;
    for (int k = 0; k < bins; ++k) {
      beam[k] += aligned[k];
      cross[k] -= Product(aligned[k], std::conj(b[k]));
    }
  }
  for (int k = 0; k < bins; ++k) cross[k] += Product(beam[k], std::conj(reference.beam[k]));
  correlation->resize(size);
  spectra.fft.Inverse(cross, *correlation);
}

double ArrivalTimes::PeakLag(const std::vector<double>& correlation, int lo, int hi) {
  // The largest value over lags lo .. hi (circular), refined by a parabola
  // through it and its neighbours where it is inside the range.
  const int size = static_cast<int>(correlation.size());
  const auto at = [&](int lag) { return correlation[((lag % size) + size) % size]; };
  int best = lo;
  for (int lag = lo; lag <= hi; ++lag) {
    if (at(lag) > at(best)) best = lag;
  }
  double lag = best;
  const double below = at(best - 1), peak = at(best), above = at(best + 1);
  const double curvature = below - 2.0 * peak + above;
  if (best > lo && best < hi && curvature < 0.0) lag += 0.5 * (below - above) / curvature;
  return lag;
}

std::vector<double> ArrivalTimes::Delays(const AudioBuffer& recording, int64_t start, int64_t span,
                                         const std::vector<OnsetQuery>& queries) const {
  std::vector<double> delays(queries.size(), 0.0);
  if (queries.empty() || span <= 0) return delays;
  const Spectra spectra = Whitened(recording, start, span);
  const std::vector<double> onsets = Onsets(spectra, queries);
  const size_t first =
      static_cast<size_t>(std::min_element(onsets.begin(), onsets.end()) - onsets.begin());

  // Each later direction's beam against the earliest one's (lag > 0: later),
  // its peak near the onsets' difference.
  const Reference reference = Aligned(spectra, queries[first].direction);
  std::vector<double> correlation;
  const int window = std::max(1, static_cast<int>(std::lround(kDelayRefineWindow * fs_)));
  for (size_t q = 0; q < queries.size(); ++q) {
    if (q == first) continue;
    BeamCorrelation(spectra, reference, queries[q].direction, &correlation);
    const int centre = static_cast<int>(std::lround((onsets[q] - onsets[first]) * fs_));
    delays[q] = PeakLag(correlation, centre - window, centre + window) / fs_;
  }
  // A refined delay can come out below the earliest's: count from the least.
  const double least = *std::min_element(delays.begin(), delays.end());
  for (double& d : delays) d -= least;
  return delays;
}

std::vector<double> ArrivalTimes::CopyDelays(const AudioBuffer& recording, int64_t start,
                                             int64_t span,
                                             const std::vector<Eigen::Vector3d>& directions,
                                             double max_delay) const {
  std::vector<double> delays(directions.size(), 0.0);
  if (directions.size() < 2 || span <= 0) return delays;
  // Each direction's beam against the first one's, over the whole span (its
  // FFT padded by the lags searched, so that none of them wraps around).
  const int window = std::max(1, static_cast<int>(std::lround(max_delay * fs_)));
  const Spectra spectra = Whitened(recording, start, span, window);
  const Reference reference = Aligned(spectra, directions[0]);
  std::vector<double> correlation;
  for (size_t q = 1; q < directions.size(); ++q) {
    BeamCorrelation(spectra, reference, directions[q], &correlation);
    delays[q] = PeakLag(correlation, -window, window) / fs_;
  }
  const double least = *std::min_element(delays.begin(), delays.end());
  for (double& d : delays) d -= least;
  return delays;
}

}  // namespace rassl
