// The steered response of one analysis block (core/doa/srp_search.h); the
// method and the reason for every constant are in the opening comment of
// core/doa/doa.cpp.
#include "core/doa/srp_search.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <complex>
#include <limits>
#include <optional>

#include "core/check.h"
#include "core/complex_product.h"
#include "core/doa/sphere_grid.h"
#include "core/error.h"
#include "core/fft.h"

namespace rassl {
namespace {

using Complex = std::complex<double>;

constexpr int kInterpolation = 4;         // inverse FFT length / fft_size
constexpr int kLagMargin = 3;             // lags kept beyond the largest delay
constexpr int kCoarseLevel = 3;           // 642 coarse points
constexpr double kCapScale = 0.6;         // coarse cap radius / largest neighbour angle
constexpr int kCandidates = 3;            // coarse maxima refined per search
constexpr int kMaxNeighbours = 6;         // an icosphere point's, at most
constexpr int kScoreGroup = 4;            // pairs scored together (their tables fit in L1)
constexpr int kMaxRingRounds = 100;       // bounds the climb at the cap radius
constexpr int kMaxNewtonIterations = 50;  // bounds the Newton finish (5.5 taken, mean)
constexpr double kMinNewtonStep = 1e-4;   // rad: a step shorter ends the search
constexpr double kPhatFloor = 1e-8;       // of a pair's largest |R_ij|
constexpr int kKernelOversample = 16;     // kernel table steps per interpolated lag

struct Pair {
  int i = 0, j = 0;
  Eigen::Vector3d delay;  // (p_i - p_j) / c, s per unit direction
};

struct Band {
  double centre = 0.0;      // Hz, nominal
  int first = 0, last = 0;  // bins, inclusive, in the used band's indexing
};

struct Peak {
  Eigen::Vector3d direction;
  double srp = 0.0;
};

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// Two unit vectors completing d to an orthonormal basis.
std::pair<Eigen::Vector3d, Eigen::Vector3d> TangentBasis(const Eigen::Vector3d& d) {
  const Eigen::Vector3d helper =
      std::abs(d.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d u = d.cross(helper).normalized();
  return {u, d.cross(u)};
}

// The Catmull-Rom cubic through samples p[-1..2] at t in [0, 1), with its
// first and second derivatives in t.
struct Cubic {
  double value, slope, curvature;
};
Cubic CubicWithDerivatives(const double* p, double t) {
  const double p0 = p[-1], p1 = p[0], p2 = p[1], p3 = p[2];
  const double a = p2 - p0, b = 2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3, c = 3.0 * (p1 - p2) + p3 - p0;
  return {p1 + 0.5 * t * (a + t * (b + t * c)), 0.5 * (a + t * (2.0 * b + 3.0 * t * c)),
          b + 3.0 * t * c};
}

// Its value alone, written out (the same expression): through
// CubicWithDerivatives `rassl doa` took 0.64 s instead of 0.63 s on a 30 s
// recording, the same bits.
double CubicAt(const double* p, double t) {
  const double p0 = p[-1], p1 = p[0], p2 = p[1], p3 = p[2];
  return p1 + 0.5 * t *
                  (p2 - p0 +
                   t * (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3 + t * (3.0 * (p1 - p2) + p3 - p0)));
}

}  // namespace

struct SrpSearch::Impl {
  MicrophoneArray array;
  DoaOptions options;
  SrpEmphasis emphasis = SrpEmphasis::kNone;
  int n = 0;  // fft_size
  int window_samples = 0;
  int stft_frames = 0;  // per analysis window
  double fs = 0.0;
  RealFft forward;
  RealFft inverse;  // kInterpolation * n
  std::vector<double> hann;
  double power_scale = 0.0;     // band power per |X|^2 and STFT frame
  int first_bin = 0, bins = 0;  // the used band: bins first_bin .. first_bin + bins - 1
  std::vector<Band> bands;
  std::vector<Pair> pairs;
  int max_lag = 0;            // interpolated samples; lags -max_lag .. max_lag kept
  int lag_count = 0;          // 2 max_lag + 1
  double lag_rate = 0.0;      // interpolated samples per second
  double removal_lags = 0.0;  // peak removal half-width, interpolated samples
  // One coherent source's correlation shape (the kernel, at lag offsets of
  // 1 / kKernelOversample interpolated samples, entry i at offset (i -
  // lag_count kKernelOversample) / kKernelOversample), by phase for
  // RemovePeak: kernel_phases[phi * phase_stride + j] = entry
  // kKernelOversample j - phi, phi = 0 .. kKernelOversample, so that one
  // peak's kernel values at the kept lags are contiguous (indexed entry by
  // entry they did not vectorise; `rassl doa` on a 30 s recording
  // 0.68-0.70 -> 0.64-0.66 s).
  std::vector<double> kernel_phases;
  int phase_stride = 0;
  SphereGrid coarse;
  double cap_radius = 0.0;
  // A cap's lag range [lo, hi] as two look-ups into a pair's sparse max
  // table (level j holds the maxima of 2^j consecutive lags): entries
  // [pair * coarse.size() + point], offsets into the pair's table.
  int table_levels = 0;
  std::vector<int> cap_a, cap_b;
  std::vector<int> coarse_neighbours;  // kMaxNeighbours per coarse point

  Impl(const MicrophoneArray& a, const DoaOptions& o, SrpTaper taper, SrpEmphasis e);
  void SetUpBand();
  void SetUpPairs();
  void SetUpCoarseCaps();

  // Per frame: the accumulated cross-spectra (pair-major, `bins` each) and
  // auto-spectra (microphone-major), and the PHAT correlations.
  using Spectra = SrpBlock;  // its cross- and auto-spectra
  // The STFT frame at offset samples from start, every channel's spectrum.
  void Transform(const AudioBuffer& recording, int64_t start, int offset,
                 std::vector<double>* scratch, std::vector<Complex>* channel_spectra) const;
  // Over the used bins, the microphones' mean power of a Transform.
  void MeanPower(const std::vector<Complex>& channel_spectra, std::vector<double>* power) const;
  // The window's spectra and, with onsets (SrpEmphasis::kOnsets), the same
  // sums with each frame's bins weighted by their new power.
  void Accumulate(const AudioBuffer& recording, int64_t start, Spectra* spectra, Spectra* onsets,
                  std::vector<double>* scratch, std::vector<Complex>* channel_spectra) const;
  std::vector<double> WhiteningWeights(const Spectra& spectra) const;
  void Correlations(const Spectra& spectra, std::vector<double>* correlations) const;
  // Pair p's lag toward d, in interpolated samples from the first kept lag
  // (not clamped).
  double Lag(size_t p, const Eigen::Vector3d& d) const {
    return pairs[p].delay.dot(d) * lag_rate + max_lag;
  }
  double Srp(const std::vector<double>& correlations, const Eigen::Vector3d& d) const;
  // The SRP at d with its gradient and Hessian in 3D (of the interpolated
  // correlations; 0 where a lag is clamped).
  struct Local {
    double srp = 0.0;
    Eigen::Vector3d gradient;
    Eigen::Matrix3d hessian;
  };
  Local SrpWithDerivatives(const std::vector<double>& correlations, const Eigen::Vector3d& d) const;
  Peak NewtonFinish(const std::vector<double>& correlations, const Peak& start,
                    double radius) const;
  Peak Refine(const std::vector<double>& correlations, const Eigen::Vector3d& start) const;
  std::optional<Peak> FindPeak(const std::vector<double>& correlations,
                               const std::vector<Peak>& accepted, double min_srp) const;
  void RemovePeak(const Eigen::Vector3d& d, std::vector<double>* correlations) const;
  Signal Describe(const Spectra& spectra, const Eigen::Vector3d& d, double* coherent_power) const;
};

SrpSearch::Impl::Impl(const MicrophoneArray& a, const DoaOptions& o, SrpTaper taper, SrpEmphasis e)
    : array(a),
      options(o),
      emphasis(e),
      n(o.fft_size),
      fs(a.sample_rate),
      forward(o.fft_size),
      inverse(kInterpolation * o.fft_size) {
  // STFT geometry and the periodic window (Hann, or sine for hops).
  window_samples = std::max(1, static_cast<int>(std::lround(options.window * fs)));
  stft_frames = window_samples <= n ? 1 : 1 + (window_samples - n) / (n / 2);
  hann.resize(n);
  double sum_w2 = 0.0;
  for (int t = 0; t < n; ++t) {
    hann[t] = taper == SrpTaper::kHann ? 0.5 - 0.5 * std::cos(2.0 * M_PI * t / n)
                                       : std::sin(M_PI * t / n);
    sum_w2 += hann[t] * hann[t];
  }
  power_scale = 2.0 / (n * sum_w2 * stft_frames);
  SetUpBand();
  SetUpPairs();
  SetUpCoarseCaps();
}

void SrpSearch::Impl::SetUpBand() {
  // The used bins, DC and Nyquist excluded.
  const double nyquist = 0.5 * fs;
  const double f_hi =
      options.max_frequency > 0.0 ? std::min(options.max_frequency, nyquist) : nyquist;
  const double df = fs / n;
  first_bin = std::max(1, static_cast<int>(std::ceil(options.min_frequency / df)));
  const int last_bin = std::min(n / 2 - 1, static_cast<int>(std::floor(f_hi / df)));
  bins = last_bin - first_bin + 1;
  // A band with no bin is the options' fault (the array's rate decides it),
  // not a broken invariant.
  RequireOption(bins >= 1, "min-frequency",
                fmt::format("with --max-frequency, the band {:g} .. {:g} Hz holds no frequency of "
                            "the {}-sample FFTs (one every {:g} Hz at {:g} Hz sampling)",
                            options.min_frequency, f_hi, n, df, fs));

  // Third-octave bands (nominal centres 1000 x 2^(b/3)) with at least one used bin.
  const double f_lo_used = first_bin * df, f_hi_used = last_bin * df;
  const int b_lo = static_cast<int>(std::floor(3.0 * std::log2(f_lo_used / 1000.0))) - 1;
  const int b_hi = static_cast<int>(std::ceil(3.0 * std::log2(f_hi_used / 1000.0))) + 1;
  for (int b = b_lo; b <= b_hi; ++b) {
    const double centre = 1000.0 * std::exp2(b / 3.0);
    const double lo = centre * std::exp2(-1.0 / 6.0), hi = centre * std::exp2(1.0 / 6.0);
    Band band{centre, -1, -1};
    for (int k = 0; k < bins; ++k) {
      const double f = (first_bin + k) * df;
      if (f < lo || f >= hi) continue;
      if (band.first < 0) band.first = k;
      band.last = k;
    }
    if (band.first >= 0) bands.push_back(band);
  }
  RASSL_CHECK(!bands.empty());
}

void SrpSearch::Impl::SetUpPairs() {
  // Every microphone pair and the lags its delays need.
  const int m = array.size();
  double largest = 0.0;
  for (int i = 0; i < m; ++i) {
    for (int j = i + 1; j < m; ++j) {
      Pair pair{i, j,
                (array.positions_array[i] - array.positions_array[j]) / options.speed_of_sound};
      largest = std::max(largest, pair.delay.norm());
      pairs.push_back(pair);
    }
  }
  lag_rate = kInterpolation * fs;
  // Delays beyond half the inverse FFT cannot be told apart; they are clamped.
  const int half = kInterpolation * n / 2;
  max_lag = std::min(static_cast<int>(std::ceil(largest * lag_rate)) + kLagMargin, half - 2);
  lag_count = 2 * max_lag + 1;
  const double df = fs / n;
  const double f_lo = first_bin * df, f_hi = (first_bin + bins - 1) * df;
  removal_lags = lag_rate / (f_lo + f_hi);

  // The kernel: a unit source's weighted correlation, (1/bins) sum over the
  // used bins b of cos(b theta), theta = 2 pi u / (kInterpolation n), u in
  // interpolated samples, tabulated over every offset two kept lags can
  // have. The sum in closed form (the Dirichlet kernel's), (sin((b_hi + 1/2)
  // theta) - sin((b_lo - 1/2) theta)) / (2 sin(theta / 2)): summed bin by
  // bin, it was 4% of `rassl doa`'s run time (four searches, 6,000 entries
  // of up to 500 bins each). |u| <= lag_count + 1 < kInterpolation n (the
  // lags are clamped to half of it), so only u = 0 is singular; at the
  // smallest other |u| the closed form's relative error is ~1e-12.
  const int big = kInterpolation * n;
  const int last_bin = first_bin + bins - 1;
  const int centre = lag_count * kKernelOversample;  // the entry at offset 0
  const int entries = 2 * centre + 2;
  auto kernel = [&](int i) {
    const int offset = i - centre;
    if (offset == 0) return 1.0;
    const double theta = 2.0 * M_PI * offset / (static_cast<double>(kKernelOversample) * big);
    const double sum = (std::sin((last_bin + 0.5) * theta) - std::sin((first_bin - 0.5) * theta)) /
                       (2.0 * std::sin(0.5 * theta));
    return sum / bins;
  };
  phase_stride = 2 * lag_count + 1;
  kernel_phases.assign(static_cast<size_t>(kKernelOversample + 1) * phase_stride, 0.0);
  for (int phi = 0; phi <= kKernelOversample; ++phi) {
    for (int row = 0; row < phase_stride; ++row) {
      const int i = kKernelOversample * row - phi;
      if (i >= 0 && i < entries)
        kernel_phases[static_cast<size_t>(phi) * phase_stride + row] = kernel(i);
    }
  }
}

void SrpSearch::Impl::SetUpCoarseCaps() {
  // Per pair and coarse point, the lag indices the point's cap spans.
  coarse = Icosphere(kCoarseLevel);
  cap_radius = kCapScale * coarse.MaxNeighbourAngle();
  const int g_count = coarse.size();
  std::vector<int> cap_lo(pairs.size() * g_count), cap_hi(pairs.size() * g_count);
  for (size_t p = 0; p < pairs.size(); ++p) {
    const double length = pairs[p].delay.norm();
    for (int g = 0; g < g_count; ++g) {
      const double alpha = length > 0 ? AngleBetween(pairs[p].delay, coarse.points[g]) : 0.5 * M_PI;
      const double tau_lo = length * std::cos(std::min(alpha + cap_radius, M_PI));
      const double tau_hi = length * std::cos(std::max(alpha - cap_radius, 0.0));
      const int lo = static_cast<int>(std::floor(tau_lo * lag_rate)) + max_lag;
      const int hi = static_cast<int>(std::ceil(tau_hi * lag_rate)) + max_lag;
      cap_lo[p * g_count + g] = std::clamp(lo, 0, lag_count - 1);
      cap_hi[p * g_count + g] = std::clamp(hi, 0, lag_count - 1);
    }
  }
  // Each point's neighbours, kMaxNeighbours of them (an icosphere's points
  // have 5 or 6), padded with the point itself.
  coarse_neighbours.assign(static_cast<size_t>(g_count) * kMaxNeighbours, 0);
  for (int g = 0; g < g_count; ++g) {
    const std::vector<int>& around = coarse.neighbours[g];
    RASSL_CHECK(around.size() <= static_cast<size_t>(kMaxNeighbours));
    for (int k = 0; k < kMaxNeighbours; ++k) {
      coarse_neighbours[static_cast<size_t>(g) * kMaxNeighbours + k] =
          k < static_cast<int>(around.size()) ? around[k] : g;
    }
  }
  // The two overlapping power-of-two spans that cover each range.
  auto level_of = [](int width) {
    return static_cast<int>(std::bit_width(static_cast<unsigned>(width))) - 1;
  };
  table_levels = 1;
  for (size_t e = 0; e < cap_lo.size(); ++e) {
    table_levels = std::max(table_levels, level_of(cap_hi[e] - cap_lo[e] + 1) + 1);
  }
  cap_a.resize(cap_lo.size());
  cap_b.resize(cap_lo.size());
  for (size_t e = 0; e < cap_lo.size(); ++e) {
    const int j = level_of(cap_hi[e] - cap_lo[e] + 1);
    cap_a[e] = j * lag_count + cap_lo[e];
    cap_b[e] = j * lag_count + cap_hi[e] - (1 << j) + 1;
  }
}

void SrpSearch::Impl::Transform(const AudioBuffer& recording, int64_t start, int offset,
                                std::vector<double>* scratch,
                                std::vector<Complex>* channel_spectra) const {
  // Zeros outside the window and the recording.
  const int m = array.size();
  const int64_t length = recording.FrameCount();
  for (int c = 0; c < m; ++c) {
    const std::vector<float>& x = recording.channels[c];
    for (int t = 0; t < n; ++t) {
      const int64_t at = start + offset + t;
      const bool inside = offset + t < window_samples && at >= 0 && at < length;
      (*scratch)[t] = inside ? hann[t] * x[at] : 0.0;
    }
    forward.Forward(*scratch, std::span<Complex>(
                                  channel_spectra->data() + static_cast<size_t>(c) * forward.bins(),
                                  forward.bins()));
  }
}

void SrpSearch::Impl::MeanPower(const std::vector<Complex>& channel_spectra,
                                std::vector<double>* power) const {
  const int m = array.size();
  power->assign(bins, 0.0);
  for (int c = 0; c < m; ++c) {
    const Complex* x = channel_spectra.data() + static_cast<size_t>(c) * forward.bins();
    for (int k = 0; k < bins; ++k) (*power)[k] += std::norm(x[first_bin + k]) / m;
  }
}

void SrpSearch::Impl::Accumulate(const AudioBuffer& recording, int64_t start, Spectra* spectra,
                                 Spectra* onsets, std::vector<double>* scratch,
                                 std::vector<Complex>* channel_spectra) const {
  const int m = array.size();
  spectra->cross.assign(pairs.size() * bins, Complex(0.0, 0.0));
  spectra->autos.assign(static_cast<size_t>(m) * bins, 0.0);
  scratch->resize(n);
  channel_spectra->resize(static_cast<size_t>(m) * forward.bins());
  // With onsets, each STFT frame's bin weighted by the share of its power
  // that its predecessor (half a frame earlier) did not have; the first's
  // predecessor starts before the window.
  std::vector<double> previous, current, weight;  // left empty without onsets (every hop)
  if (onsets != nullptr) {
    weight.resize(bins);
    onsets->cross.assign(spectra->cross.size(), Complex(0.0, 0.0));
    onsets->autos.assign(spectra->autos.size(), 0.0);
    Transform(recording, start, -n / 2, scratch, channel_spectra);
    MeanPower(*channel_spectra, &previous);
  }
  for (int s = 0; s < stft_frames; ++s) {
    Transform(recording, start, s * (n / 2), scratch, channel_spectra);
    if (onsets != nullptr) {
      MeanPower(*channel_spectra, &current);
      for (int k = 0; k < bins; ++k) {
        weight[k] = current[k] > 0.0 ? std::max(0.0, 1.0 - previous[k] / current[k]) : 0.0;
      }
      std::swap(previous, current);
    }
    // Cross- and auto-spectra over the used bins.
    for (int c = 0; c < m; ++c) {
      const Complex* x = channel_spectra->data() + static_cast<size_t>(c) * forward.bins();
      double* a = spectra->autos.data() + static_cast<size_t>(c) * bins;
      double* o =
          onsets != nullptr ? onsets->autos.data() + static_cast<size_t>(c) * bins : nullptr;
      for (int k = 0; k < bins; ++k) {
        const double power = std::norm(x[first_bin + k]);
        a[k] += power;
        if (o != nullptr) o[k] += weight[k] * power;
      }
    }
    for (size_t p = 0; p < pairs.size(); ++p) {
      const Complex* xi =
          channel_spectra->data() + static_cast<size_t>(pairs[p].i) * forward.bins() + first_bin;
      const Complex* xj =
          channel_spectra->data() + static_cast<size_t>(pairs[p].j) * forward.bins() + first_bin;
      Complex* r = spectra->cross.data() + p * bins;
      Complex* o = onsets != nullptr ? onsets->cross.data() + p * bins : nullptr;
      for (int k = 0; k < bins; ++k) {
        const Complex product = ConjugateProduct(xi[k], xj[k]);
        r[k] += product;
        if (o != nullptr) o[k] += weight[k] * product;
      }
    }
  }
}

std::vector<double> SrpSearch::Impl::WhiteningWeights(const Spectra& spectra) const {
  // 1 / the mean auto-spectrum over the microphones, floored like PHAT.
  const int m = array.size();
  std::vector<double> mean(bins, 0.0);
  for (int c = 0; c < m; ++c) {
    const double* a = spectra.autos.data() + static_cast<size_t>(c) * bins;
    for (int k = 0; k < bins; ++k) mean[k] += a[k] / m;
  }
  const double largest = *std::max_element(mean.begin(), mean.end());
  const double floor = kPhatFloor * largest + std::numeric_limits<double>::min();
  for (double& w : mean) w = 1.0 / std::max(w, floor);
  return mean;
}

void SrpSearch::Impl::Correlations(const Spectra& spectra,
                                   std::vector<double>* correlations) const {
  const int big = inverse.size();
  std::vector<Complex> padded(inverse.bins());
  std::vector<double> r(big);
  correlations->resize(pairs.size() * lag_count);
  // c2r sums 2 Re over the bins and divides by its length; this makes a
  // coherent pair's peak 1.
  const double scale = big / (2.0 * bins);
  const std::vector<double> whitening = WhiteningWeights(spectra);
  std::vector<double> magnitude(bins);
  for (size_t p = 0; p < pairs.size(); ++p) {
    // The weighted cross-spectrum, zero-padded to the interpolated length.
    const Complex* cross = spectra.cross.data() + p * bins;
    std::fill(padded.begin(), padded.end(), Complex(0.0, 0.0));
    if (options.weighting == DoaWeighting::kPhat) {
      double largest = 0.0;
      for (int k = 0; k < bins; ++k) {
        magnitude[k] = std::sqrt(std::norm(cross[k]));
        largest = std::max(largest, magnitude[k]);
      }
      const double floor = kPhatFloor * largest + std::numeric_limits<double>::min();
      for (int k = 0; k < bins; ++k) {
        padded[first_bin + k] = cross[k] / std::max(magnitude[k], floor);
      }
    } else {
      for (int k = 0; k < bins; ++k) padded[first_bin + k] = cross[k] * whitening[k];
    }
    inverse.Inverse(padded, r);
    // The lags -max_lag .. max_lag (negative lags wrap to the end).
    double* out = correlations->data() + p * lag_count;
    for (int l = -max_lag; l <= max_lag; ++l) out[l + max_lag] = scale * r[(l + big) % big];
  }
}

double SrpSearch::Impl::Srp(const std::vector<double>& correlations,
                            const Eigen::Vector3d& d) const {
  double sum = 0.0;
  const double highest = lag_count - 3;  // keeps the cubic's four samples inside
  for (size_t p = 0; p < pairs.size(); ++p) {
    const double x = std::clamp(Lag(p, d), 1.0, highest);
    const int i = static_cast<int>(x);
    sum += CubicAt(correlations.data() + p * lag_count + i, x - i);
  }
  return sum;
}

SrpSearch::Impl::Local SrpSearch::Impl::SrpWithDerivatives(const std::vector<double>& correlations,
                                                           const Eigen::Vector3d& d) const {
  Local local;
  local.gradient.setZero();
  local.hessian.setZero();
  const double highest = lag_count - 3;
  for (size_t p = 0; p < pairs.size(); ++p) {
    const double raw = Lag(p, d);
    const double x = std::clamp(raw, 1.0, highest);
    const int i = static_cast<int>(x);
    const Cubic cubic = CubicWithDerivatives(correlations.data() + p * lag_count + i, x - i);
    local.srp += cubic.value;
    if (raw != x) continue;  // clamped: flat in d
    const Eigen::Vector3d dx = lag_rate * pairs[p].delay;
    local.gradient += cubic.slope * dx;
    local.hessian.noalias() += cubic.curvature * dx * dx.transpose();
  }
  return local;
}

Peak SrpSearch::Impl::NewtonFinish(const std::vector<double>& correlations, const Peak& start,
                                   double radius) const {
  // Trust-region Newton ascent in the tangent plane of the current direction.
  Peak best = start;
  Local local = SrpWithDerivatives(correlations, best.direction);
  for (int iteration = 0; iteration < kMaxNewtonIterations && radius >= kMinNewtonStep;
       ++iteration) {
    const auto [u, v] = TangentBasis(best.direction);
    Eigen::Matrix<double, 3, 2> tangent;
    tangent << u, v;
    const Eigen::Vector2d g = tangent.transpose() * local.gradient;
    // The sphere's curvature: moving by s in the plane moves d by -s^2/2 d.
    const Eigen::Matrix2d h = tangent.transpose() * local.hessian * tangent -
                              local.gradient.dot(best.direction) * Eigen::Matrix2d::Identity();
    Eigen::Vector2d step;
    if (h(0, 0) < 0.0 && h.determinant() > 0.0) {
      step = h.ldlt().solve(-g);
    } else {
      step = g.norm() > 0.0 ? Eigen::Vector2d(radius * g.normalized()) : Eigen::Vector2d::Zero();
    }
    if (!step.allFinite()) break;
    const double length = step.norm();
    if (length > radius) step *= radius / length;
    if (step.norm() < kMinNewtonStep) break;
    const Eigen::Vector3d d = (best.direction + step.x() * u + step.y() * v).normalized();
    const Local next = SrpWithDerivatives(correlations, d);
    if (next.srp > best.srp) {
      best = Peak{d, next.srp};
      local = next;
    } else {
      radius = 0.5 * step.norm();
    }
  }
  return best;
}

Peak SrpSearch::Impl::Refine(const std::vector<double>& correlations,
                             const Eigen::Vector3d& start) const {
  // First a climb on the cap's scale: eight directions in the tangent plane
  // at the cap radius, moving to the best while one improves (their cosines
  // and sines computed once, the tangent once a round). It looks across the
  // whole cap, where a Newton ascent from the cap's centre would take the
  // nearest maximum (a side lobe, sometimes; core/doa/doa.cpp has the
  // measurements).
  static const std::array<std::pair<double, double>, 8> kRing = [] {
    std::array<std::pair<double, double>, 8> ring;
    for (int k = 0; k < 8; ++k) ring[k] = {std::cos(k * M_PI / 4.0), std::sin(k * M_PI / 4.0)};
    return ring;
  }();
  Peak best{start, Srp(correlations, start)};
  const double reach = std::tan(cap_radius);
  for (int round = 0; round < kMaxRingRounds; ++round) {
    const auto [u, v] = TangentBasis(best.direction);
    Peak next = best;
    for (const auto& [cos_a, sin_a] : kRing) {
      const Eigen::Vector3d d = (best.direction + reach * (cos_a * u + sin_a * v)).normalized();
      const double srp = Srp(correlations, d);
      if (srp > next.srp) next = Peak{d, srp};
    }
    if (!(next.srp > best.srp)) break;
    best = next;
  }
  // Then Newton from the best, within the cap radius.
  return NewtonFinish(correlations, best, cap_radius);
}

std::optional<Peak> SrpSearch::Impl::FindPeak(const std::vector<double>& correlations,
                                              const std::vector<Peak>& accepted,
                                              double min_srp) const {
  // Coarse scores: per cap, the sum over pairs of the correlation's maximum
  // over the cap's lags.
  const int g_count = coarse.size();
  std::vector<double> score(g_count, 0.0);
  // Pairs go in groups of kScoreGroup: their sparse max tables, then two
  // look-ups per cap and pair, each cap's score kept in a register over the
  // group (one load and store of it per group, not per pair: the stores
  // were a fifth of the coarse search). The sums' order is the pairs'.
  const size_t table_size = static_cast<size_t>(table_levels) * lag_count;
  std::vector<double> tables(kScoreGroup * table_size);
  for (size_t first = 0; first < pairs.size(); first += kScoreGroup) {
    const int group = static_cast<int>(std::min<size_t>(kScoreGroup, pairs.size() - first));
    for (int q = 0; q < group; ++q) {
      const double* r = correlations.data() + (first + q) * lag_count;
      double* table = tables.data() + q * table_size;
      std::copy(r, r + lag_count, table);
      for (int j = 1; j < table_levels; ++j) {
        // Level j from level j - 1 (Eigen: the two do not alias, so it vectorises).
        const int half = 1 << (j - 1);
        const int width = lag_count - 2 * half + 1;
        Eigen::Map<Eigen::ArrayXd>(table + j * lag_count, width) =
            Eigen::Map<const Eigen::ArrayXd>(table + (j - 1) * lag_count, width)
                .max(Eigen::Map<const Eigen::ArrayXd>(table + (j - 1) * lag_count + half, width));
      }
    }
    const int* a = cap_a.data() + first * g_count;
    const int* b = cap_b.data() + first * g_count;
    for (int g = 0; g < g_count; ++g) {
      double sum = score[g];
      for (int q = 0; q < group; ++q) {
        const double* table = tables.data() + q * table_size;
        const size_t at = static_cast<size_t>(q) * g_count + g;
        sum += std::max(table[a[at]], table[b[at]]);
      }
      score[g] = sum;
    }
  }
  // The kCandidates best local maxima (ties go to the lower index), best
  // first. A cap below min_srp is never refined (below), so it is not
  // tested, and neither is one at or below the last of the best found so
  // far (points come in index order, so it could only rank after them):
  // the neighbour test on every cap was most of the coarse search's time.
  // The neighbours are a fixed kMaxNeighbours per point (padded with the
  // point itself, which never beats it), so the test has no inner branches.
  std::array<int, kCandidates> maxima{};
  int found = 0;
  for (int g = 0; g < g_count; ++g) {
    const double s = score[g];
    if (s < min_srp || (found == kCandidates && s <= score[maxima[found - 1]])) continue;
    const int* neighbours = coarse_neighbours.data() + static_cast<size_t>(g) * kMaxNeighbours;
    bool is_max = true;
    for (int k = 0; k < kMaxNeighbours; ++k) {
      const int h = neighbours[k];
      is_max &= !(score[h] > s || (score[h] == s && h < g));
    }
    if (!is_max) continue;
    // After every kept maximum at least as high (a stable sort's order).
    int at = found < kCandidates ? found : kCandidates - 1;
    while (at > 0 && score[maxima[at - 1]] < s) {
      maxima[at] = maxima[at - 1];
      --at;
    }
    maxima[at] = g;
    found = std::min(found + 1, kCandidates);
  }
  // Refine the best few, highest bound first; a cap whose bound is below
  // min_srp or below the best separate peak found so far cannot win.
  const double min_separation = options.min_separation_deg * M_PI / 180.0;
  auto separate = [&](const Peak& peak) {
    for (const Peak& a : accepted) {
      if (AngleBetween(peak.direction, a.direction) < min_separation) return false;
    }
    return true;
  };
  std::optional<Peak> best;
  for (int c = 0; c < found; ++c) {
    const double bound = score[maxima[c]];
    if (bound < min_srp || (best && bound <= best->srp)) break;
    const Peak peak = Refine(correlations, coarse.points[maxima[c]]);
    if (separate(peak) && (!best || peak.srp > best->srp)) best = peak;
  }
  return best;
}

void SrpSearch::Impl::RemovePeak(const Eigen::Vector3d& d,
                                 std::vector<double>* correlations) const {
  if (options.peak_removal == DoaPeakRemoval::kSubtract) {
    // Subtract from each pair a unit source's kernel at the peak's lag,
    // scaled by the pair's correlation there: the peak and all its side
    // lobes go, in every pair.
    const double highest = lag_count - 3;
    for (size_t p = 0; p < pairs.size(); ++p) {
      const double x = std::clamp(Lag(p, d), 1.0, highest);
      double* r = correlations->data() + p * lag_count;
      const int i = static_cast<int>(x);
      const double amplitude = CubicAt(r + i, x - i);
      // Lag l sits (l - x) kKernelOversample + lag_count kKernelOversample
      // into the kernel, between entries 16 (l - i + lag_count) - phi and the next,
      // phi = ceil(16 (x - i)) in 1 .. 16, at the same fraction t for every
      // l: two contiguous rows of the phase table.
      const double w = kKernelOversample * (x - i);
      const int phi = std::clamp(static_cast<int>(std::ceil(w)), 1, kKernelOversample);
      const double t = phi - w;
      const double* below =
          kernel_phases.data() + static_cast<size_t>(phi) * phase_stride + (lag_count - i);
      const double* above = below - phase_stride;  // phase phi - 1: one entry further on
      for (int l = 0; l < lag_count; ++l) {
        r[l] -= amplitude * ((1.0 - t) * below[l] + t * above[l]);
      }
    }
    return;
  }
  // Zero each pair's correlation around the peak's lag.
  for (size_t p = 0; p < pairs.size(); ++p) {
    const double x = Lag(p, d);
    const int lo = std::max(0, static_cast<int>(std::ceil(x - removal_lags)));
    const int hi = std::min(lag_count - 1, static_cast<int>(std::floor(x + removal_lags)));
    double* r = correlations->data() + p * lag_count;
    for (int l = lo; l <= hi; ++l) r[l] = 0.0;
  }
}

Signal SrpSearch::Impl::Describe(const Spectra& spectra, const Eigen::Vector3d& d,
                                 double* coherent_power) const {
  // Delay-and-sum output power per bin: (1/M^2) (sum_i A_i + 2 Re sum_{i<j}
  // R_ij exp(i w tau_ij)), the phasor advanced bin by bin. The pairs' terms
  // alone, summed over the band and scaled by 1 / (M (M - 1)) instead, are
  // the coherent power: one plane wave gives its band power, and sound from
  // elsewhere, misaligned in the pairs, averages out instead of adding its
  // 1/M share.
  const int m = array.size();
  std::vector<double> power(bins, 0.0);
  for (int c = 0; c < m; ++c) {
    const double* a = spectra.autos.data() + static_cast<size_t>(c) * bins;
    for (int k = 0; k < bins; ++k) power[k] += a[k];
  }
  const double dw = 2.0 * M_PI * fs / n;
  double cross_sum = 0.0;
  for (size_t p = 0; p < pairs.size(); ++p) {
    const double tau = pairs[p].delay.dot(d);
    const Complex step = std::polar(1.0, dw * tau);
    Complex phasor = std::polar(1.0, dw * tau * first_bin);
    const Complex* r = spectra.cross.data() + p * bins;
    for (int k = 0; k < bins; ++k) {
      const double term = 2.0 * Product(r[k], phasor).real();
      power[k] += term;
      cross_sum += term;
      phasor = Product(phasor, step);
    }
  }
  if (coherent_power) {
    *coherent_power = power_scale * cross_sum / (static_cast<double>(m) * (m - 1));
  }
  // Energy over the band; frequency of the strongest third-octave band.
  const double scale = power_scale / (static_cast<double>(m) * m);
  Signal signal;
  signal.direction_array = d;
  double best_band = -1.0;
  for (const Band& band : bands) {
    double sum = 0.0;
    for (int k = band.first; k <= band.last; ++k) sum += std::max(power[k], 0.0);
    signal.energy += scale * sum;
    if (sum > best_band) {
      best_band = sum;
      signal.frequency = band.centre;
    }
  }
  return signal;
}

SrpSearch::SrpSearch(const MicrophoneArray& array, const DoaOptions& options, SrpTaper taper,
                     SrpEmphasis emphasis) {
  RASSL_CHECK_MSG(options.IsValid(), "invalid DoaOptions");
  RASSL_CHECK_MSG(array.size() >= 2 && std::isfinite(array.sample_rate) && array.sample_rate > 0.0,
                  array.size() << " microphones at " << array.sample_rate << " Hz");
  impl_ = std::make_unique<Impl>(array, options, taper, emphasis);
}

SrpSearch::~SrpSearch() = default;
SrpSearch::SrpSearch(SrpSearch&&) noexcept = default;

int SrpSearch::pair_count() const { return static_cast<int>(impl_->pairs.size()); }

std::vector<Eigen::Vector3d> SrpSearch::PairBaselines() const {
  std::vector<Eigen::Vector3d> baselines;
  for (const Pair& pair : impl_->pairs) {
    baselines.push_back(impl_->array.positions_array[pair.i] -
                        impl_->array.positions_array[pair.j]);
  }
  return baselines;
}

SrpBlock SrpSearch::Analyse(const AudioBuffer& recording, int64_t start) const {
  // Cross-spectra, then the weighted correlations.
  SrpBlock block;
  std::vector<double> scratch;
  std::vector<Complex> channel_spectra;
  if (impl_->emphasis == SrpEmphasis::kOnsets) {
    SrpBlock onsets;
    impl_->Accumulate(recording, start, &block, &onsets, &scratch, &channel_spectra);
    impl_->Correlations(onsets, &block.correlations);
  } else {
    impl_->Accumulate(recording, start, &block, nullptr, &scratch, &channel_spectra);
    impl_->Correlations(block, &block.correlations);
  }
  return block;
}

std::vector<SrpPeak> SrpSearch::Peaks(SrpBlock* block, int max_peaks) const {
  // Iterative peak picking with removal.
  const DoaOptions& options = impl_->options;
  std::vector<Peak> accepted;
  while (static_cast<int>(accepted.size()) < max_peaks) {
    const double min_srp = accepted.empty() ? 0.0 : options.min_peak_ratio * accepted.front().srp;
    const std::optional<Peak> peak = impl_->FindPeak(block->correlations, accepted, min_srp);
    if (!peak || !(peak->srp > 0.0)) break;
    if (!accepted.empty() && peak->srp < options.min_peak_ratio * accepted.front().srp) break;
    accepted.push_back(*peak);
    // After the last peak nothing searches the correlations again.
    if (static_cast<int>(accepted.size()) < max_peaks) {
      impl_->RemovePeak(peak->direction, &block->correlations);
    }
  }
  std::vector<SrpPeak> peaks;
  for (const Peak& p : accepted) peaks.push_back({p.direction, p.srp});
  return peaks;
}

std::vector<double> SrpSearch::PairValues(const SrpBlock& block, const Eigen::Vector3d& d) const {
  const Impl& m = *impl_;
  std::vector<double> values;
  const double highest = m.lag_count - 3;  // keeps the cubic's four samples inside
  for (size_t p = 0; p < m.pairs.size(); ++p) {
    const double x = std::clamp(m.Lag(p, d), 1.0, highest);
    const int i = static_cast<int>(x);
    values.push_back(CubicAt(block.correlations.data() + p * m.lag_count + i, x - i));
  }
  return values;
}

double SrpSearch::Srp(const SrpBlock& block, const Eigen::Vector3d& d) const {
  return impl_->Srp(block.correlations, d);
}

Signal SrpSearch::Describe(const SrpBlock& block, const Eigen::Vector3d& d,
                           double* coherent_power) const {
  return impl_->Describe(block, d, coherent_power);
}

}  // namespace rassl
