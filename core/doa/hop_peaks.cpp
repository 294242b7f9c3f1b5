// The peaks of each hop. A hop of H samples analyses 2H (one periodic sine
// window: consecutive hops overlap by half and the squared windows sum to
// one, so the hops' powers of a sound sum to its energy wherever it falls), searched as the whole window is
// (core/doa/srp_search.h) for up to kPeaksPerHop peaks: the first is the
// hop's dominant arrival, and three leave room for a phantom and the two
// arrivals that make it, which core/doa/phantom_rejection.h then drops.
// Hops more than kHopRangeDb below the span's loudest are not searched: a
// clap's reverberant tail there holds no specular arrival the 4-direction
// cap would keep, and it is most of the cost.
#include "core/doa/hop_peaks.h"

#include <algorithm>
#include <cmath>

#include "core/check.h"
#include "core/doa/activity.h"
#include "core/doa/phantom_rejection.h"
#include "core/fft.h"

namespace rassl {
namespace {

constexpr int kPeaksPerHop = 3;
constexpr double kHopRangeDb = 15.0;

// The options of one hop's search: one FFT over its 2H samples.
DoaOptions HopOptions(const DoaOptions& options, double sample_rate) {
  const int hop = std::max(1, static_cast<int>(std::lround(options.hop * sample_rate)));
  DoaOptions o = options;
  o.fft_size = std::max(kMinDoaFftSize, NextPowerOfTwo(2 * hop));
  o.window = 2.0 * hop / sample_rate;
  return o;
}

}  // namespace

HopPeakFinder::HopPeakFinder(const MicrophoneArray& array, const DoaOptions& options)
    : hop_samples_(std::max(1, static_cast<int>(std::lround(options.hop * array.sample_rate)))),
      min_separation_deg_(options.min_separation_deg),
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
  for (int k = 0; k < hops; ++k) {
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
