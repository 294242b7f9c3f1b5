// libFuzzer harness for the pose track reader (core/formats/pose_track.h):
// any bytes are read as a `--poses` file; bad input must end in
// rassl::Error, never in a crash, a hang or another exception. Whatever is
// accepted must be a valid track: times non-decreasing and finite, finite
// positions, unit quaternions, and poses between and beyond them too.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "core/error.h"
#include "core/formats/pose_track.h"

namespace {

void Require(bool condition) {
  if (!condition) std::abort();
}

void CheckPose(const rassl::Pose& pose) {
  Require(pose.position.allFinite());
  Require(std::abs(pose.orientation.norm() - 1.0) < 1e-9);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const rassl::PoseTrack track = rassl::ParsePoseTrack(in, "fuzz.jsonl");
    const auto& poses = track.poses();
    Require(!poses.empty());
    for (size_t i = 0; i < poses.size(); ++i) {
      Require(std::isfinite(poses[i].time));
      if (i > 0) Require(poses[i].time >= poses[i - 1].time);
      CheckPose(poses[i].world_T_array);
    }
    // Interpolated and held poses are valid too.
    const double first = poses.front().time, last = poses.back().time;
    for (double t : {first - 1.0, first, 0.5 * (first + last), last, last + 1.0}) {
      if (std::isfinite(t)) CheckPose(track.At(t));
    }
  } catch (const rassl::Error&) {
    // Refused with a message: fine.
  }
  return 0;
}
