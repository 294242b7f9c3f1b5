// The array's pose over time (see core/formats/pose_track.h): a list of timed poses,
// interpolated linearly in position and by slerp in orientation, and its
// JSON-lines reader. The reader takes only `time` and `array` from each line,
// so observations.jsonl and truth.jsonl are read as they are; the checks are
// those of the "observations" row of shared/spec/bad-input.md that concern a
// pose (quaternion zero or non-finite, time going backwards).
#include "core/formats/pose_track.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "core/check.h"
#include "core/error.h"
#include "core/formats/input_file.h"
#include "core/formats/json_checks.h"

namespace rassl {
namespace {

using internal::Json;
using internal::ParseJson;
using internal::ParsePose;
using internal::Place;
using internal::Require;
using internal::RequireNumber;

// This reader's wording of a non-number element and of an overflowing
// quaternion (see internal::Wording).
constexpr internal::Wording kWording{.name_element = false, .say_too_large = true};

// Tolerance on |q| for a pose given in code: normalised to double precision
// after a few products, far tighter than any unnormalised input would pass.
constexpr double kUnitTolerance = 1e-9;

}  // namespace

PoseTrack::PoseTrack(std::vector<TimedPose> poses) : poses_(std::move(poses)) {
  RASSL_CHECK_MSG(!poses_.empty(), "a pose track needs at least one pose");
  for (size_t i = 0; i < poses_.size(); ++i) {
    const TimedPose& p = poses_[i];
    RASSL_CHECK_MSG(std::isfinite(p.time) && p.world_T_array.position.allFinite() &&
                        p.world_T_array.orientation.coeffs().allFinite(),
                    "pose " << i << " at " << p.time << " s, position "
                            << p.world_T_array.position.transpose() << ", orientation "
                            << p.world_T_array.orientation.coeffs().transpose());
    RASSL_CHECK_MSG(std::abs(p.world_T_array.orientation.norm() - 1.0) < kUnitTolerance,
                    "pose " << i << " has |q| = " << p.world_T_array.orientation.norm());
    if (i > 0) {
      RASSL_CHECK_MSG(poses_[i - 1].time <= p.time, "pose " << i << " at " << p.time
                                                            << " s follows one at "
                                                            << poses_[i - 1].time << " s");
    }
  }
}

Pose PoseTrack::At(double time) const {
  RASSL_CHECK_MSG(std::isfinite(time), "time " << time);
  // Held before the first pose and after the last.
  if (time <= poses_.front().time) return poses_.front().world_T_array;
  if (time >= poses_.back().time) return poses_.back().world_T_array;

  // The poses around `time`: previous.time <= time < next.time, so the span
  // is positive even where several poses share a time (at such a time the
  // last of them is used; at the track's first time, the first pose).
  const auto after =
      std::upper_bound(poses_.begin(), poses_.end(), time,
                       [](double t, const TimedPose& pose) { return t < pose.time; });
  const TimedPose& next = *after;
  const TimedPose& previous = *(after - 1);
  const double s = (time - previous.time) / (next.time - previous.time);

  // Linear in position, slerp (the shorter arc) in orientation.
  Pose pose;
  pose.position = (1.0 - s) * previous.world_T_array.position + s * next.world_T_array.position;
  pose.orientation =
      previous.world_T_array.orientation.slerp(s, next.world_T_array.orientation).normalized();
  return pose;
}

PoseTrack ReadPoseTrack(const std::filesystem::path& path) {
  const std::string name = path.string();
  CheckInputFile(path, "a pose file");
  std::ifstream in(path);
  if (!in) throw Error(name, 0, "cannot open the pose file");
  return ParsePoseTrack(in, name);
}

PoseTrack ParsePoseTrack(std::istream& in, const std::string& name) {
  std::vector<TimedPose> poses;
  std::string text;
  long line = 0;
  for (;;) {
    internal::LineRead read = internal::LineRead::kEnd;
    try {
      read = internal::GetBoundedLine(in, text, internal::kMaxJsonLineBytes);
    } catch (const std::exception& e) {
      throw Error(name, line + 1, std::string("read error: ") + e.what());
    }
    if (read == internal::LineRead::kEnd) break;
    ++line;
    if (read == internal::LineRead::kTooLong) {
      throw Error(name, line,
                  fmt::format("the line is longer than {} bytes (4 MiB), the most a pose line "
                              "may be",
                              internal::kMaxJsonLineBytes));
    }
    if (poses.size() >= kMaxPoses) {
      throw Error(name, line,
                  fmt::format("more than {} poses, the most one file may have", kMaxPoses));
    }
    // Skip blank lines (a trailing newline, or "\r" from a Windows editor).
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    const Place place{name, line};
    const Json root = ParseJson(text, place, {"time", "array"});
    if (!root.is_object()) {
      place.Fail("", std::string("the line must be a JSON object, got ") + root.type_name());
    }

    // Time, in order, and the pose.
    TimedPose pose;
    pose.time = RequireNumber(Require(root, "time", "time", place), "time", place);
    if (!poses.empty() && pose.time < poses.back().time) {
      place.Fail("time", fmt::format("goes backwards: {:g} s follows {:g} s", pose.time,
                                     poses.back().time));
    }
    pose.world_T_array =
        ParsePose(Require(root, "array", "array", place), "array", place, kWording);
    poses.push_back(std::move(pose));
  }
  if (in.bad()) throw Error(name, line, "read error");
  if (poses.empty()) throw Error(name, 0, "no pose in the file (it has no non-blank line)");
  return PoseTrack(std::move(poses));
}

}  // namespace rassl
