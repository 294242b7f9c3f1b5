// Strict reading of rassl's JSON inputs, shared by the readers of
// observations.jsonl (core/formats/observation_io.cpp), of pose tracks
// (core/formats/pose_track.cpp) and of rassl.array/1 (core/formats/microphone_array.cpp), which
// each had a copy of these helpers. Every fault is a rassl::Error that names
// the file, the line where there is one, and the key path inside it
// (shared/spec/bad-input.md), worded as the readers worded it before they
// shared this code.
//
// Internal to core: include it from core's .cpp files only, never from a
// public header (it includes nlohmann/json, which rassl_core links PRIVATE).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <initializer_list>
#include <istream>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "core/error.h"
#include "core/pose.h"

namespace rassl::internal {

using Json = nlohmann::json;

// The place of a fault: file, line (0 for a whole-file format, which the
// message then omits), and the key path inside it.
struct Place {
  const std::string& name;
  long line;
  [[noreturn]] void Fail(const std::string& key, const std::string& what) const {
    throw Error(name, line, (key.empty() ? std::string() : key + " ") + what);
  }
};

// JSON has no NaN or infinity, and nlohmann refuses a literal beyond the
// double range (1e999). So the message can still name the key, ParseJson
// replaces such a literal by a marker string and parses the text again; the
// readers below report a marker as "is not finite".
bool IsNonFiniteMarker(const Json& value);

// `text` as JSON, with the marker for each out-of-range number; anything else
// that is not JSON fails at `place` with "not JSON: " and nlohmann's reason.
// With `kept_keys`, a top-level object keeps only those keys (the rest are
// still read, and must be JSON, but not stored): a pose reader given a
// truth.jsonl line (28 KB of paths) builds only its time and array.
Json ParseJson(const std::string& text, const Place& place,
               std::initializer_list<std::string_view> kept_keys = {});

std::string TypeName(const Json& value);

// object[key], or "PATH is missing (a required key)".
const Json& Require(const Json& object, const char* key, const std::string& path,
                    const Place& place);

// A finite number.
double RequireNumber(const Json& value, const std::string& path, const Place& place);

// How RequireVector and ParsePose word two faults that the readers had worded
// differently; each reader keeps its own wording so that no message changes.
struct Wording {
  // An element that is not a number: "PATH must be an array of N numbers,
  // element I is TYPE" if true, else RequireNumber's "PATH must be a number,
  // got TYPE".
  bool name_element = true;
  // A quaternion whose norm overflows: "PATH is too large to normalise" if
  // true, else "PATH is zero", as for a zero quaternion.
  bool say_too_large = false;
};

// A JSON array of N finite numbers.
template <int N>
Eigen::Matrix<double, N, 1> RequireVector(const Json& value, const std::string& path,
                                          const Place& place, const Wording& wording) {
  if (!value.is_array() || value.size() != N) {
    place.Fail(path, "must be an array of " + std::to_string(N) + " numbers");
  }
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) {
    const Json& element = value[static_cast<size_t>(i)];
    if (wording.name_element && !element.is_number() && !IsNonFiniteMarker(element)) {
      place.Fail(path, "must be an array of " + std::to_string(N) + " numbers, element " +
                           std::to_string(i) + " is " + TypeName(element));
    }
    v[i] = RequireNumber(element, path, place);
  }
  return v;
}

// shared/spec's pose object {"position": [x, y, z], "orientation": [qw, qx,
// qy, qz]}; the quaternion is normalised.
Pose ParsePose(const Json& value, const std::string& path, const Place& place,
               const Wording& wording);

// The longest line a JSON-lines reader takes into memory: 4 MiB, room for a
// frame of kMaxSignalsPerFrame signals with every optional key and a front
// end's own keys. A longer line is refused before it is held whole.
inline constexpr size_t kMaxJsonLineBytes = size_t{4} << 20;

enum class LineRead { kLine, kEnd, kTooLong };

// std::getline with a bound: reads up to '\n' (not kept) into `text`, or
// stops with kTooLong once the line exceeds `max_bytes` (the rest of the
// input is not read). kEnd at the end of the input with nothing read.
LineRead GetBoundedLine(std::istream& in, std::string& text, size_t max_bytes);

}  // namespace rassl::internal
