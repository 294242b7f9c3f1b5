// The time-resolved finder's mode for continuous sound (speech, music,
// machines; core/doa/continuous_directions.cpp explains): one whitened
// steered response over the frame's whole period instead of hops after an
// onset, and the delays from how the directions' beams copy one another.
#pragma once

#include <cstdint>
#include <vector>

#include "core/audio.h"
#include "core/doa/arrival_times.h"
#include "core/doa/doa.h"
#include "core/doa/phantom_rejection.h"
#include "core/doa/srp_search.h"
#include "core/formats/microphone_array.h"
#include "core/observation.h"

namespace rassl {

class ContinuousDirectionFinder {
 public:
  // Analyses a frame's period (1 / options.frame_rate; at least 64 ms, at
  // most kMaxDoaWindow) in STFT frames of options.fft_size. Options valid.
  ContinuousDirectionFinder(const MicrophoneArray& array, const DoaOptions& options);

  // Up to options.max_directions directions of the window from `start`
  // (zeros past the recording), strongest steered response first, each
  // with its delay after the earliest and its direction_std_deg.
  std::vector<Signal> Find(const AudioBuffer& recording, int64_t start) const;

 private:
  int max_directions_ = 0;
  int64_t window_samples_ = 1;
  SrpSearch search_;
  PlanarSupport planar_;
  ArrivalTimes arrivals_;
};

}  // namespace rassl
