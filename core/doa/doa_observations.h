// The glue between direction finding (core/doa/doa.h) and observations: the
// check that a recording fits its array file, and DoaFrames turned into
// rassl.observation/1 frames with the array's pose. Shared by `rassl doa`
// and `rassl evaluate`'s audio chain.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/audio.h"
#include "core/doa/doa.h"
#include "core/formats/microphone_array.h"
#include "core/observation.h"
#include "core/pose.h"

namespace rassl::tools {

// Throws rassl::Error naming the recording when its channel count is not the
// array's microphone count or its sample rate is not the array's.
void CheckRecordingFitsArray(const AudioBuffer& recording, const std::string& recording_name,
                             const MicrophoneArray& array, const std::string& array_name);

// One observation per DOA frame, with the pose world_T_array(time).
std::vector<Observation> ToObservations(const std::vector<DoaFrame>& frames,
                                        const std::function<Pose(double)>& world_T_array);

}  // namespace rassl::tools
