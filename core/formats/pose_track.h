// The array's pose over time, for `rassl doa --poses`: a JSON-lines file in
// which every line has a `time` (s) and an `array` pose (shared/spec's pose
// object); other keys are ignored, so truth.jsonl and observations.jsonl are
// pose tracks as they are.
#pragma once

#include <cstddef>
#include <filesystem>
#include <istream>
#include <string>
#include <vector>

#include "core/pose.h"

namespace rassl {

struct TimedPose {
  double time = 0.0;  // s
  Pose world_T_array;
};

class PoseTrack {
 public:
  // poses: at least one, times non-decreasing (checked; aborts otherwise).
  explicit PoseTrack(std::vector<TimedPose> poses);

  // The pose at `time`: linear in position and slerp in orientation between
  // the two poses around it, held before the first and after the last.
  Pose At(double time) const;

  const std::vector<TimedPose>& poses() const { return poses_; }

 private:
  std::vector<TimedPose> poses_;
};

// The most poses one file may hold (shared/spec/bad-input.md "sizes"): 10^6,
// as many as the frames of an observations file.
inline constexpr size_t kMaxPoses = 1000000;

// Reads a pose track; throws rassl::Error "FILE:LINE: what" for a line that
// is not JSON, lacks `time` or `array` or has them ill-typed, a non-finite
// time or position, a zero or non-finite quaternion, a time before the
// previous line's, a file with no pose, a line longer than 4 MiB or more
// than kMaxPoses poses. Blank lines are skipped.
PoseTrack ReadPoseTrack(const std::filesystem::path& path);

// The same from a stream (what the fuzzer drives); `name` is used in messages.
PoseTrack ParsePoseTrack(std::istream& in, const std::string& name);

}  // namespace rassl
