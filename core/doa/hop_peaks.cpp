// The peaks of each hop. A hop of H samples analyses 2H (one periodic sine
// window: consecutive hops overlap by half and the squared windows sum to
// one, so the hops' powers of a sound sum to its energy wherever it falls), searched as the whole window is
// (core/doa/srp_search.h) for up to kPeaksPerHop peaks: the first is the
// hop's dominant arrival, and three leave room for a phantom and the two
// arrivals that make it, which core/doa/phantom_rejection.h then drops.
// Hops more than kHopRangeDb below the span's loudest are not searched, nor
// those more than kEarlySpan after the first loud one: a clap's reverberant
// tail there holds no specular arrival the 4-direction cap would keep, and
// it is most of the cost. For a continuous sound this means that only the
// span's first 50 loud milliseconds are searched.
#include "core/doa/hop_peaks.h"

#include <algorithm>
#include <cmath>

#include "core/check.h"
#include "core/doa/activity.h"
#include "core/doa/phantom_rejection.h"
#include "core/fft.h"

namespace rassl {
namespace {

constexpr int kPeaksPerHop = 4;
// Inside one hop a reflection is coherent with the sound it copies: PHAT
// leaves a half-amplitude copy ~0.05 of the direct SRP, the whitened
// weighting 0.12 .. 0.22 (core/doa/doa.cpp), so hops use the whitened
// weighting and accept a peak down to this share of the hop's first.
constexpr double kHopPeakRatio = 0.1;
constexpr double kHopRangeDb = 15.0;
// Hops are searched from the first loud one for this long: the direct sound
// and the reflections up to order 4 of a classroom (41 ms after the direct
// on the stationary benchmark); later hops hold the reverberant tail, whose
// peaks are spurious directions, and were three quarters of the run time.
constexpr double kEarlySpan = 0.05;  // s

// The options of one hop's search: one FFT over its 2H samples.
DoaOptions HopOptions(const DoaOptions& options, double sample_rate) {
  const int hop = std::max(1, static_cast<int>(std::lround(options.hop * sample_rate)));
  DoaOptions o = options;
  o.fft_size = std::max(kMinDoaFftSize, NextPowerOfTwo(2 * hop));
  o.window = 2.0 * hop / sample_rate;
  o.weighting = DoaWeighting::kWhitened;
  o.min_peak_ratio = kHopPeakRatio;
  return o;
}

}  // namespace

HopPeakFinder::HopPeakFinder(const MicrophoneArray& array, const DoaOptions& options)
    : hop_samples_(std::max(1, static_cast<int>(std::lround(options.hop * array.sample_rate)))),
      min_separation_deg_(options.min_separation_deg),
      fs_(array.sample_rate),
      search_(array, HopOptions(options, array.sample_rate), SrpTaper::kSine) {}

std::vector<HopPeak> HopPeakFinder::Find(const AudioBuffer& recording, int64_t start,
                                         int64_t span, double threshold) const {
  // Each hop's power; the loudest sets the range searched.
  const int h = hop_samples_;
  const int hops = static_cast<int>((span + h - 1) / h);
  std::vector<double> power(hops);
  for (int k = 0; k < hops; ++k) {
    power[k] = LoudestBlockPower(recording, start + static_cast<int64_t>(k) * h, 2 * h, 2 * h);
  }
  const double loudest = hops > 0 ? *std::max_element(power.begin(), power.end()) : 0.0;
  const double floor = std::max(threshold, loudest * std::pow(10.0, -kHopRangeDb / 10.0));

  std::vector<HopPeak> peaks;
  int first = 0;
  while (first < hops && (!(power[first] > 0.0) || power[first] < floor)) ++first;
  const int last = std::min(hops, first + static_cast<int>(std::ceil(kEarlySpan * fs_ / h)));
  for (int k = first; k < last; ++k) {
    if (!(power[k] > 0.0) || power[k] < floor) continue;
    // The hop's peaks with their beams, then its phantoms dropped.
    SrpBlock block = search_.Analyse(recording, start + static_cast<int64_t>(k) * h);
    const std::vector<SrpPeak> found = search_.Peaks(&block, kPeaksPerHop);
    std::vector<HopPeak> hop_peaks;
    std::vector<PhantomCandidate> candidates;
    for (const SrpPeak& p : found) {
      const Signal beam = search_.Describe(block, p.direction);
      const double coherent = search_.CoherentPower(block, p.direction);
      if (!std::isfinite(coherent) || !(coherent > 0.0)) continue;
      hop_peaks.push_back({p.direction, p.srp, coherent, beam.frequency, k});
      candidates.push_back({p.direction, coherent});
    }
    const std::vector<bool> phantom = FindPhantoms(candidates, 2.0 * min_separation_deg_);
    for (size_t i = 0; i < hop_peaks.size(); ++i) {
      if (!phantom[i]) peaks.push_back(hop_peaks[i]);
    }
  }
  return peaks;
}

}  // namespace rassl
