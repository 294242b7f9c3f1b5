// The array's pose over time (see core/pose_track.h): a list of timed poses,
// interpolated linearly in position and by slerp in orientation, and its
// JSON-lines reader. The reader takes only `time` and `array` from each line,
// so observations.jsonl and truth.jsonl are read as they are; the checks are
// those of the "observations" row of shared/spec/bad-input.md that concern a
// pose (quaternion zero or non-finite, time going backwards).
#include "core/pose_track.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "core/check.h"
#include "core/error.h"

namespace rassl {
namespace {

using Json = nlohmann::json;

// The place of a fault: file, line, and the key path inside the line.
struct Place {
  const std::string& name;
  long line;
  [[noreturn]] void Fail(const std::string& key, const std::string& what) const {
    throw Error(name, line, (key.empty() ? std::string() : key + " ") + what);
  }
};

// JSON has no NaN or infinity, and nlohmann refuses a literal beyond the
// double range (1e999). So the message can still name the key, such a
// literal is replaced by this marker string and the line parsed again (as in
// core/observation_io.cpp).
constexpr const char* kNonFinite = "rassl:number-out-of-double-range";

bool IsNonFiniteMarker(const Json& value) {
  return value.is_string() && value.get_ref<const std::string&>() == kNonFinite;
}

bool IsNumberChar(char c) {
  return (c >= '0' && c <= '9') || c == '.' || c == 'e' || c == 'E' || c == '+' || c == '-';
}

Json ParseJsonLine(const std::string& text, const Place& place) {
  std::string work = text;
  for (;;) {
    try {
      return Json::parse(work);
    } catch (const Json::out_of_range& e) {
      // 406: number overflow parsing 'TOKEN'. Mark the token and parse again.
      const std::string message = e.what();
      const size_t open = message.find('\'');
      const size_t close = message.rfind('\'');
      if (e.id != 406 || open == std::string::npos || close <= open + 1) {
        place.Fail("", std::string("not JSON: ") + e.what());
      }
      const std::string token = message.substr(open + 1, close - open - 1);
      size_t at = work.find(token);
      while (at != std::string::npos &&
             ((at > 0 && IsNumberChar(work[at - 1])) ||
              (at + token.size() < work.size() && IsNumberChar(work[at + token.size()])))) {
        at = work.find(token, at + 1);
      }
      if (at == std::string::npos) place.Fail("", std::string("not JSON: ") + e.what());
      work.replace(at, token.size(), std::string("\"") + kNonFinite + "\"");
    } catch (const Json::exception& e) {
      place.Fail("", std::string("not JSON: ") + e.what());
    }
  }
}

const Json& Require(const Json& object, const char* key, const std::string& path,
                    const Place& place) {
  const auto it = object.find(key);
  if (it == object.end()) place.Fail(path, "is missing (a required key)");
  return *it;
}

double RequireNumber(const Json& value, const std::string& path, const Place& place) {
  if (IsNonFiniteMarker(value)) place.Fail(path, "is not finite");
  if (!value.is_number()) {
    place.Fail(path, std::string("must be a number, got ") + value.type_name());
  }
  const double v = value.get<double>();
  if (!std::isfinite(v)) place.Fail(path, "is not finite");
  return v;
}

// A JSON array of N finite numbers.
template <int N>
Eigen::Matrix<double, N, 1> RequireVector(const Json& value, const std::string& path,
                                          const Place& place) {
  if (!value.is_array() || value.size() != N) {
    place.Fail(path, "must be an array of " + std::to_string(N) + " numbers");
  }
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = RequireNumber(value[static_cast<size_t>(i)], path, place);
  return v;
}

// shared/spec's pose object; the quaternion [qw, qx, qy, qz] is normalised.
Pose ParsePose(const Json& value, const std::string& path, const Place& place) {
  if (!value.is_object()) {
    place.Fail(path, std::string("must be an object, got ") + value.type_name());
  }
  Pose pose;
  pose.position = RequireVector<3>(Require(value, "position", path + ".position", place),
                                   path + ".position", place);
  const Eigen::Vector4d q = RequireVector<4>(
      Require(value, "orientation", path + ".orientation", place), path + ".orientation", place);
  const double norm = q.norm();
  if (!(norm > 0.0)) place.Fail(path + ".orientation", "is zero");
  if (!std::isfinite(norm)) place.Fail(path + ".orientation", "is too large to normalise");
  pose.orientation = Eigen::Quaterniond(q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm);
  return pose;
}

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
  std::ifstream in(path);
  if (!in) throw Error(name, 0, "cannot open the pose file");

  std::vector<TimedPose> poses;
  std::string text;
  long line = 0;
  while (std::getline(in, text)) {
    ++line;
    // Skip blank lines (a trailing newline, or "\r" from a Windows editor).
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    const Place place{name, line};
    const Json root = ParseJsonLine(text, place);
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
    pose.world_T_array = ParsePose(Require(root, "array", "array", place), "array", place);
    poses.push_back(std::move(pose));
  }
  if (in.bad()) throw Error(name, line, "read error");
  if (poses.empty()) throw Error(name, 0, "no pose in the file (it has no non-blank line)");
  return PoseTrack(std::move(poses));
}

}  // namespace rassl
