// Reading and writing observations.jsonl (rassl.observation/1). The checks
// follow the "observations" row of shared/spec/bad-input.md.
#include "core/formats/observation_io.h"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string_view>
#include <utility>

#include "core/check.h"
#include "core/error.h"
#include "core/formats/input_file.h"
#include "core/formats/json_checks.h"
#include "core/formats/json_line_writer.h"

namespace rassl {
namespace {

using Json = nlohmann::json;

using internal::IsNonFiniteMarker;
using internal::ParseJson;
using internal::ParsePose;
using internal::Place;
using internal::Require;
using internal::RequireNumber;
using internal::RequireVector;
using internal::TypeName;

// This reader's wording of a non-number element and of an overflowing
// quaternion (see internal::Wording).
constexpr internal::Wording kWording{.name_element = true, .say_too_large = false};

Signal ParseSignal(const Json& value, const std::string& path, const Place& place) {
  if (!value.is_object()) place.Fail(path, "must be an object, got " + TypeName(value));
  Signal signal;
  const Eigen::Vector3d d =
      RequireVector<3>(Require(value, "direction", path + ".direction", place), path + ".direction",
                       place, kWording);
  // stableNorm: a huge or tiny finite direction ([1e200, 0, 0], [1e-200,
  // 0, 0]) is still a direction; norm() overflowed or underflowed it.
  const double norm = d.stableNorm();
  if (!(norm > 0.0)) place.Fail(path + ".direction", "is zero");
  if (!std::isfinite(norm)) place.Fail(path + ".direction", "is too large to normalise");
  signal.direction_array = d / norm;
  signal.energy =
      RequireNumber(Require(value, "energy", path + ".energy", place), path + ".energy", place);
  if (!(signal.energy > 0.0)) {
    place.Fail(path + ".energy", "must be > 0, got " + std::to_string(signal.energy));
  }
  signal.frequency = RequireNumber(Require(value, "frequency", path + ".frequency", place),
                                   path + ".frequency", place);
  if (!(signal.frequency > 0.0)) {
    place.Fail(path + ".frequency", "must be > 0, got " + std::to_string(signal.frequency));
  }
  // The optional keys, checked like the required ones where present.
  if (value.contains("delay")) {
    const double delay = RequireNumber(value.at("delay"), path + ".delay", place);
    if (!(delay >= 0.0)) place.Fail(path + ".delay", "must be >= 0, got " + std::to_string(delay));
    signal.delay = delay;
  }
  if (value.contains("direction_std_deg")) {
    const double std_deg =
        RequireNumber(value.at("direction_std_deg"), path + ".direction_std_deg", place);
    if (!(std_deg > 0.0 && std_deg <= 180.0)) {
      place.Fail(path + ".direction_std_deg",
                 "must be in (0, 180], got " + std::to_string(std_deg));
    }
    signal.direction_std_deg = std_deg;
  }
  return signal;
}

}  // namespace

Observation ParseObservationLine(const std::string& text, const std::string& name, long line) {
  const Place place{name, line};
  const Json root = ParseJson(text, place);
  if (!root.is_object()) place.Fail("", "the line must be a JSON object, got " + TypeName(root));

  // Schema, frame, time.
  const Json& schema = Require(root, "schema", "schema", place);
  if (!schema.is_string()) place.Fail("schema", "must be a string, got " + TypeName(schema));
  if (schema.get<std::string>() != kObservationSchema) {
    place.Fail("schema", "must be \"" + std::string(kObservationSchema) + "\", got \"" +
                             schema.get<std::string>() + "\"");
  }
  Observation observation;
  const Json& frame = Require(root, "frame", "frame", place);
  if (IsNonFiniteMarker(frame)) place.Fail("frame", "is not finite");
  if (frame.is_number_float()) {
    // 1e30 is a number JSON holds as a double: out of range, not a fraction.
    const double value = frame.get<double>();
    if (std::abs(value) >= 0x1p63) {
      place.Fail("frame", fmt::format("is out of range: {:g} (a frame number is an integer of "
                                      "magnitude below 2^63)",
                                      value));
    }
    place.Fail("frame", fmt::format("must be an integer, got {} ({:g})",
                                    value == std::floor(value) ? "a number with an exponent or a "
                                                                 "decimal point"
                                                               : "a fraction",
                                    value));
  }
  if (!frame.is_number_integer()) place.Fail("frame", "must be an integer, got " + TypeName(frame));
  if (frame.is_number_unsigned() && frame.get<uint64_t>() > uint64_t{INT64_MAX}) {
    place.Fail("frame", "is out of range (a frame number is an integer below 2^63)");
  }
  observation.frame = frame.get<int64_t>();
  observation.time = RequireNumber(Require(root, "time", "time", place), "time", place);
  if (std::abs(observation.time) > kMaxObservationTime) {
    place.Fail("time", fmt::format("is out of range: {:g} s (at most 1e12 s in magnitude)",
                                   observation.time));
  }

  // The array's pose and the signals.
  observation.world_T_array =
      ParsePose(Require(root, "array", "array", place), "array", place, kWording);
  const Json& signals = Require(root, "signals", "signals", place);
  if (!signals.is_array()) place.Fail("signals", "must be an array, got " + TypeName(signals));
  if (signals.size() > kMaxSignalsPerFrame) {
    place.Fail("signals", fmt::format("has {} entries, more than the {} a frame may have",
                                      signals.size(), kMaxSignalsPerFrame));
  }
  for (size_t i = 0; i < signals.size(); ++i) {
    observation.signals.push_back(
        ParseSignal(signals[i], "signals[" + std::to_string(i) + "]", place));
  }
  return observation;
}

ObservationReader::ObservationReader(const std::filesystem::path& path)
    : file_((CheckInputFile(path, "an observations file"), std::make_unique<std::ifstream>(path))),
      in_(file_.get()),
      name_(path.string()) {
  if (!*file_) throw Error(name_, 0, "cannot open the observations file");
}

ObservationReader::ObservationReader(std::istream& in, std::string name)
    : in_(&in), name_(std::move(name)) {}

std::optional<Observation> ObservationReader::Next() {
  std::string text;
  for (;;) {
    internal::LineRead read = internal::LineRead::kEnd;
    try {
      read = internal::GetBoundedLine(*in_, text, internal::kMaxJsonLineBytes);
    } catch (const std::exception& e) {
      throw Error(name_, line_ + 1, std::string("read error: ") + e.what());
    }
    if (read == internal::LineRead::kEnd) break;
    ++line_;
    if (read == internal::LineRead::kTooLong) {
      throw Error(name_, line_,
                  fmt::format("the line is longer than {} bytes (4 MiB), the most a frame's line "
                              "may be (at most {} signals)",
                              internal::kMaxJsonLineBytes, kMaxSignalsPerFrame));
    }
    // Skip blank lines (a trailing newline, or "\r" from a Windows editor).
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    Observation observation = ParseObservationLine(text, name_, line_);
    const Place place{name_, line_};
    if (last_frame_ && observation.frame <= *last_frame_) {
      place.Fail("frame", "must increase: " + std::to_string(observation.frame) + " follows " +
                              std::to_string(*last_frame_));
    }
    if (last_time_ && observation.time < *last_time_) {
      place.Fail("time", "goes backwards: " + std::to_string(observation.time) + " s follows " +
                             std::to_string(*last_time_) + " s");
    }
    if (++frames_ > kMaxObservationFrames && frame_cap_) {
      throw Error(
          name_, line_,
          fmt::format("more than {} frames, the most one file may have", kMaxObservationFrames));
    }
    last_frame_ = observation.frame;
    last_time_ = observation.time;
    observation_line_ = line_;
    return observation;
  }
  if (in_->bad()) throw Error(name_, line_, "read error");
  return std::nullopt;
}

void WriteObservationLine(std::ostream& out, const Observation& observation) {
  const Pose& pose = observation.world_T_array;
  RASSL_CHECK_MSG(std::isfinite(observation.time) && pose.position.allFinite() &&
                      pose.orientation.coeffs().allFinite(),
                  "frame " << observation.frame << " time " << observation.time);
  // Keys in the order of interfaces.md, written straight as text
  // (core/formats/json_line_writer.h).
  // One writer per thread, its buffer kept from line to line.
  thread_local internal::JsonLineWriter w;
  w.Clear();
  w.BeginObject();
  w.StringField("schema", kObservationSchema);
  w.IntegerField("frame", observation.frame);
  w.NumberField("time", observation.time);
  const Eigen::Quaterniond& q = pose.orientation;
  w.Key("array");
  w.BeginObject();
  w.VectorField("position", pose.position);
  w.Key("orientation");
  w.BeginArray();
  for (const double c : {q.w(), q.x(), q.y(), q.z()}) w.Number(c);
  w.EndArray();
  w.EndObject();
  w.Key("signals");
  w.BeginArray();
  for (const Signal& s : observation.signals) {
    RASSL_CHECK_MSG(s.direction_array.allFinite() && s.direction_array.norm() > 0.0 &&
                        std::isfinite(s.energy) && s.energy > 0.0 && std::isfinite(s.frequency) &&
                        s.frequency > 0.0,
                    "frame " << observation.frame << " direction " << s.direction_array.transpose()
                             << " energy " << s.energy << " frequency " << s.frequency);
    w.BeginObject();
    w.VectorField("direction", s.direction_array);
    w.NumberField("energy", s.energy);
    w.NumberField("frequency", s.frequency);
    if (s.delay) w.NumberField("delay", *s.delay);
    if (s.direction_std_deg) w.NumberField("direction_std_deg", *s.direction_std_deg);
    w.EndObject();
  }
  w.EndArray();
  w.EndObject();
  out << w.text() << '\n';
}

}  // namespace rassl
