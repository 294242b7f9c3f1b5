#include "core/doa/doa_observations.h"

#include <fmt/format.h>

#include "core/error.h"

namespace rassl::tools {

void CheckRecordingFitsArray(const AudioBuffer& recording, const std::string& recording_name,
                             const MicrophoneArray& array, const std::string& array_name) {
  if (recording.ChannelCount() != array.size()) {
    throw Error(recording_name, 0,
                fmt::format("{} channels, but the array file {} has {} microphones",
                            recording.ChannelCount(), array_name, array.size()));
  }
  if (recording.sample_rate != array.sample_rate) {
    throw Error(recording_name, 0,
                fmt::format("sample rate {:g} Hz, but the array file {} says {:g} Hz",
                            recording.sample_rate, array_name, array.sample_rate));
  }
}

std::vector<Observation> ToObservations(const std::vector<DoaFrame>& frames,
                                        const std::function<Pose(double)>& world_T_array) {
  std::vector<Observation> observations;
  observations.reserve(frames.size());
  for (const DoaFrame& frame : frames) {
    Observation observation;
    observation.frame = frame.frame;
    observation.time = frame.time;
    observation.world_T_array = world_T_array(frame.time);
    observation.signals = frame.signals;
    observations.push_back(std::move(observation));
  }
  return observations;
}

}  // namespace rassl::tools
