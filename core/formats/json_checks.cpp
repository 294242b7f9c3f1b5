// The strict-JSON helpers of core's readers (see core/formats/json_checks.h).
#include "core/formats/json_checks.h"

#include <algorithm>
#include <cmath>

namespace rassl::internal {
namespace {

constexpr const char* kNonFinite = "rassl:number-out-of-double-range";

bool IsNumberChar(char c) {
  return (c >= '0' && c <= '9') || c == '.' || c == 'e' || c == 'E' || c == '+' || c == '-';
}

}  // namespace

bool IsNonFiniteMarker(const Json& value) {
  return value.is_string() && value.get_ref<const std::string&>() == kNonFinite;
}

Json ParseJson(const std::string& text, const Place& place,
               std::initializer_list<std::string_view> kept_keys) {
  // nlohmann calls the filter for every value; it drops a key's value where
  // the filter returns false for the key. Made only where keys are kept, so
  // the other readers parse as before.
  Json::parser_callback_t keep;
  if (kept_keys.size() > 0) {
    keep = [&](int depth, Json::parse_event_t event, Json& parsed) {
      if (depth != 1 || event != Json::parse_event_t::key) return true;
      const std::string& key = parsed.get_ref<const std::string&>();
      return std::find(kept_keys.begin(), kept_keys.end(), key) != kept_keys.end();
    };
  }
  std::string work = text;
  for (;;) {
    try {
      return keep ? Json::parse(work, keep) : Json::parse(work);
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

std::string TypeName(const Json& value) { return value.type_name(); }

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

Pose ParsePose(const Json& value, const std::string& path, const Place& place,
               const Wording& wording) {
  if (!value.is_object()) place.Fail(path, "must be an object, got " + TypeName(value));
  Pose pose;
  pose.position = RequireVector<3>(Require(value, "position", path + ".position", place),
                                   path + ".position", place, wording);
  const Eigen::Vector4d q =
      RequireVector<4>(Require(value, "orientation", path + ".orientation", place),
                       path + ".orientation", place, wording);
  const double norm = q.stableNorm();  // norm() overflows on huge finite components
  if (!(norm > 0.0)) place.Fail(path + ".orientation", "is zero");
  if (!std::isfinite(norm)) {
    place.Fail(path + ".orientation",
               wording.say_too_large ? "is too large to normalise" : "is zero");
  }
  pose.orientation = Eigen::Quaterniond(q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm);
  return pose;
}

LineRead GetBoundedLine(std::istream& in, std::string& text, size_t max_bytes) {
  text.clear();
  std::streambuf* buffer = in.rdbuf();
  bool any = false;
  for (;;) {
    const int c = buffer->sbumpc();
    if (c == std::char_traits<char>::eof()) {
      in.setstate(any ? std::ios::eofbit : std::ios::eofbit | std::ios::failbit);
      return any ? LineRead::kLine : LineRead::kEnd;
    }
    any = true;
    if (c == '\n') return LineRead::kLine;
    if (text.size() >= max_bytes) return LineRead::kTooLong;
    text.push_back(static_cast<char>(c));
  }
}

}  // namespace rassl::internal
