// Whether a frame holds sound (core/doa/doa.cpp explains the rule): the
// recording's noise floor and a window's loudest block.
#pragma once

#include <cstdint>

#include "core/audio.h"

namespace rassl {

// The 10th percentile of the mean power (over channels) of the recording's
// consecutive `block`-sample blocks (a short recording: its one partial
// block); 0 for an empty recording.
double NoiseFloor(const AudioBuffer& recording, int block);

// The loudest `block`-sample block (hop block / 2) of samples start ..
// start + window_samples, each block's power the mean square over the
// channels and its samples inside the recording; 0 if none is inside.
double LoudestBlockPower(const AudioBuffer& recording, int64_t start, int window_samples,
                         int block);

// The largest rise in the same blocks: the greatest ratio of a block's power
// to the least power of the blocks at or before it in the window (1 where the
// power only falls, as in a reverberant tail); 0 if no block is inside.
double LargestRise(const AudioBuffer& recording, int64_t start, int window_samples, int block);

}  // namespace rassl
