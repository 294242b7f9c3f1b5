// Reading and writing observations.jsonl (rassl.observation/1). The checks
// follow the "observations" row of shared/spec/bad-input.md.
#include "core/observation_io.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <string_view>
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
// double range (1e999). So the message can still name the key, such a literal
// is replaced by this marker string and the line parsed again.
constexpr const char* kNonFinite = "rassl:number-out-of-double-range";

bool IsNonFiniteMarker(const Json& value) {
  return value.is_string() && value.get_ref<const std::string&>() == kNonFinite;
}

std::string TypeName(const Json& value) { return value.type_name(); }

bool IsNumberChar(char c) {
  return (c >= '0' && c <= '9') || c == '.' || c == 'e' || c == 'E' || c == '+' || c == '-';
}

Json ParseJsonLine(const std::string& text, const std::string& name, long line) {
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
        throw Error(name, line, std::string("not JSON: ") + e.what());
      }
      const std::string token = message.substr(open + 1, close - open - 1);
      size_t at = work.find(token);
      while (at != std::string::npos &&
             ((at > 0 && IsNumberChar(work[at - 1])) ||
              (at + token.size() < work.size() && IsNumberChar(work[at + token.size()])))) {
        at = work.find(token, at + 1);
      }
      if (at == std::string::npos) throw Error(name, line, std::string("not JSON: ") + e.what());
      work.replace(at, token.size(), std::string("\"") + kNonFinite + "\"");
    } catch (const Json::exception& e) {
      throw Error(name, line, std::string("not JSON: ") + e.what());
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
  if (!value.is_number()) place.Fail(path, "must be a number, got " + TypeName(value));
  const double v = value.get<double>();
  if (!std::isfinite(v)) place.Fail(path, "is not finite");
  return v;
}

// A JSON array of `n` numbers; a non-finite element is reported as such.
template <int N>
Eigen::Matrix<double, N, 1> RequireVector(const Json& value, const std::string& path,
                                          const Place& place) {
  if (!value.is_array() || value.size() != N) {
    place.Fail(path, "must be an array of " + std::to_string(N) + " numbers");
  }
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) {
    if (IsNonFiniteMarker(value[i])) place.Fail(path, "is not finite");
    if (!value[i].is_number())
      place.Fail(path, "must be an array of " + std::to_string(N) + " numbers, element " +
                           std::to_string(i) + " is " + TypeName(value[i]));
    v[i] = value[i].get<double>();
  }
  if (!v.allFinite()) place.Fail(path, "is not finite");
  return v;
}

Pose ParsePose(const Json& value, const std::string& path, const Place& place) {
  if (!value.is_object()) place.Fail(path, "must be an object, got " + TypeName(value));
  Pose pose;
  pose.position = RequireVector<3>(Require(value, "position", path + ".position", place),
                                   path + ".position", place);
  const Eigen::Vector4d q = RequireVector<4>(
      Require(value, "orientation", path + ".orientation", place), path + ".orientation", place);
  const double norm = q.norm();
  if (!(norm > 0.0) || !std::isfinite(norm)) place.Fail(path + ".orientation", "is zero");
  pose.orientation = Eigen::Quaterniond(q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm);
  return pose;
}

Signal ParseSignal(const Json& value, const std::string& path, const Place& place) {
  if (!value.is_object()) place.Fail(path, "must be an object, got " + TypeName(value));
  Signal signal;
  const Eigen::Vector3d d = RequireVector<3>(
      Require(value, "direction", path + ".direction", place), path + ".direction", place);
  const double norm = d.norm();
  if (!(norm > 0.0) || !std::isfinite(norm)) place.Fail(path + ".direction", "is zero");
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
  return signal;
}

// %.17g-equivalent: nlohmann writes the shortest text that reads back exactly.
nlohmann::ordered_json Vector(const Eigen::VectorXd& v) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (int i = 0; i < v.size(); ++i) out.push_back(v[i]);
  return out;
}

}  // namespace

Observation ParseObservationLine(const std::string& text, const std::string& name, long line) {
  const Place place{name, line};
  const Json root = ParseJsonLine(text, name, line);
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
  if (!frame.is_number_integer()) {
    place.Fail("frame", "must be an integer, got " +
                            std::string(frame.is_number() ? "a fraction" : TypeName(frame)));
  }
  if (frame.is_number_unsigned() && frame.get<uint64_t>() > uint64_t{INT64_MAX}) {
    place.Fail("frame", "is too large");
  }
  observation.frame = frame.get<int64_t>();
  observation.time = RequireNumber(Require(root, "time", "time", place), "time", place);

  // The array's pose and the signals.
  observation.world_T_array = ParsePose(Require(root, "array", "array", place), "array", place);
  const Json& signals = Require(root, "signals", "signals", place);
  if (!signals.is_array()) place.Fail("signals", "must be an array, got " + TypeName(signals));
  for (size_t i = 0; i < signals.size(); ++i) {
    observation.signals.push_back(
        ParseSignal(signals[i], "signals[" + std::to_string(i) + "]", place));
  }
  return observation;
}

ObservationReader::ObservationReader(const std::filesystem::path& path)
    : file_(std::make_unique<std::ifstream>(path)), in_(file_.get()), name_(path.string()) {
  if (!*file_) throw Error(name_, 0, "cannot open the observations file");
}

ObservationReader::ObservationReader(std::istream& in, std::string name)
    : in_(&in), name_(std::move(name)) {}

std::optional<Observation> ObservationReader::Next() {
  std::string text;
  while (std::getline(*in_, text)) {
    ++line_;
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
  // Keys in the order of interfaces.md: an ordered object keeps them.
  nlohmann::ordered_json root;
  root["schema"] = kObservationSchema;
  root["frame"] = observation.frame;
  root["time"] = observation.time;
  const Eigen::Quaterniond& q = pose.orientation;
  root["array"]["position"] = Vector(pose.position);
  root["array"]["orientation"] = Vector(Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()));
  nlohmann::ordered_json signals = nlohmann::ordered_json::array();
  for (const Signal& s : observation.signals) {
    RASSL_CHECK_MSG(s.direction_array.allFinite() && s.direction_array.norm() > 0.0 &&
                        std::isfinite(s.energy) && s.energy > 0.0 && std::isfinite(s.frequency) &&
                        s.frequency > 0.0,
                    "frame " << observation.frame << " direction " << s.direction_array.transpose()
                             << " energy " << s.energy << " frequency " << s.frequency);
    nlohmann::ordered_json signal;
    signal["direction"] = Vector(s.direction_array);
    signal["energy"] = s.energy;
    signal["frequency"] = s.frequency;
    signals.push_back(std::move(signal));
  }
  root["signals"] = std::move(signals);
  out << root.dump() << '\n';
}

}  // namespace rassl
