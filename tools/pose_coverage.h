// Frames that lie outside a pose track's times (`--poses` of doa and
// import-odas): PoseTrack::At holds the nearest pose there, which is right
// for a track sampled a little short of the recording and wrong for a file
// cut short, so the commands count such frames and say so on standard
// error instead of reading them silently as an array standing still.
#pragma once

#include <cstdint>
#include <string>

#include "core/formats/pose_track.h"

namespace rassl::tools {

class PoseCoverage {
 public:
  // A frame within half a frame period (1 / frame_rate, > 0) of the track's
  // first or last time is inside it.
  PoseCoverage(const PoseTrack& track, double frame_rate);

  // One frame at `time` (s).
  void Count(double time);

  // "COMMAND: note: NAME has poses from A to B s; N of the M frames lie
  // outside that (P before, Q after) and take the nearest pose" on standard
  // error, if any frame did; nothing otherwise.
  void Note(const std::string& command, const std::string& name) const;

 private:
  double first_ = 0.0, last_ = 0.0, slack_ = 0.0;
  int64_t frames_ = 0, before_ = 0, after_ = 0;
};

}  // namespace rassl::tools
