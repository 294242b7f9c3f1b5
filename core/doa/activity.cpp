// The activity rule's measurements (core/doa/activity.h; the rule and its
// reasons: the opening comment of core/doa/doa.cpp). n is the block length.
#include "core/doa/activity.h"

#include <algorithm>
#include <vector>

namespace rassl {
namespace {

constexpr double kNoisePercentile = 0.1;  // of the block powers

// visit(power) for each N-sample block of samples start .. start +
// window_samples (hop N/2, as the STFT frames), in order, each block's
// power the mean square over the channels and its samples inside the
// recording; no call if none is inside.
template <typename Visit>
void ForEachBlockPower(const AudioBuffer& recording, int64_t start, int window_samples, int n,
                       const Visit& visit) {
  const int64_t window_end = std::min(recording.FrameCount(), start + window_samples);
  for (int64_t block = start; block < window_end; block += n / 2) {
    const int64_t end = std::min(window_end, block + n);
    double sum = 0.0;
    for (const auto& x : recording.channels) {
      for (int64_t t = block; t < end; ++t) sum += static_cast<double>(x[t]) * x[t];
    }
    visit(sum / (static_cast<double>(end - block) * recording.ChannelCount()));
    if (end == window_end) break;
  }
}

}  // namespace

double NoiseFloor(const AudioBuffer& recording, int n) {
  // Mean power of each N-sample block (a short recording: its one partial block).
  const int64_t length = recording.FrameCount();
  if (length == 0) return 0.0;
  const int64_t blocks = std::max<int64_t>(1, length / n);
  std::vector<double> block_power(blocks, 0.0);
  for (int64_t b = 0; b < blocks; ++b) {
    const int64_t begin = b * n, end = std::min(length, begin + n);
    double sum = 0.0;
    for (const auto& x : recording.channels) {
      for (int64_t t = begin; t < end; ++t) sum += static_cast<double>(x[t]) * x[t];
    }
    block_power[b] = sum / (static_cast<double>(end - begin) * recording.ChannelCount());
  }
  // The low percentile, by selection.
  const auto at = static_cast<size_t>(kNoisePercentile * static_cast<double>(blocks - 1));
  std::nth_element(block_power.begin(), block_power.begin() + at, block_power.end());
  return block_power[at];
}

double LoudestBlockPower(const AudioBuffer& recording, int64_t start, int window_samples, int n) {
  // The loudest N-sample block of the window (hop N/2, as the STFT frames).
  double loudest = 0.0;
  ForEachBlockPower(recording, start, window_samples, n,
                    [&](double power) { loudest = std::max(loudest, power); });
  return loudest;
}

double LargestRise(const AudioBuffer& recording, int64_t start, int window_samples, int n) {
  // The same blocks, each against the quietest at or before it.
  double quietest = 0.0, rise = 0.0;
  bool first = true;
  ForEachBlockPower(recording, start, window_samples, n, [&](double power) {
    quietest = first ? power : std::min(quietest, power);
    first = false;
    if (quietest > 0.0) rise = std::max(rise, power / quietest);
  });
  return rise;
}

}  // namespace rassl
