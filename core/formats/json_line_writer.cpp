// JSON text without a DOM (see core/formats/json_line_writer.h).
#include "core/formats/json_line_writer.h"

#include <fmt/compile.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string_view>

namespace rassl::internal {

void JsonLineWriter::BeforeValue() {
  if (after_value_) text_.push_back(',');
}

void JsonLineWriter::Open(char bracket) {
  BeforeValue();
  text_.push_back(bracket);
  after_value_ = false;
}

void JsonLineWriter::Close(char bracket) {
  text_.push_back(bracket);
  after_value_ = true;
}

void JsonLineWriter::Key(std::string_view key) {
  String(key);
  text_.push_back(':');
  after_value_ = false;
}

void JsonLineWriter::Number(double value) {
  BeforeValue();
  after_value_ = true;
  if (!std::isfinite(value)) {
    text_.append("null");
    return;
  }
  // The shortest round-trip text (at most 24 characters: "-2.2250738585072014e-308"),
  // formatted into a local buffer with the format string compiled away.
  char buffer[32];
  char* const end = fmt::format_to(buffer, FMT_COMPILE("{}"), value);
  const std::string_view digits(buffer, static_cast<std::size_t>(end - buffer));
  text_.append(digits);
  // fmt writes a whole number as "1"; a float stays a float: "1.0".
  if (digits.find_first_of(".e") == std::string_view::npos) text_.append(".0");
}

void JsonLineWriter::Integer(int64_t value) {
  BeforeValue();
  after_value_ = true;
  char buffer[24];
  char* const end = fmt::format_to(buffer, FMT_COMPILE("{}"), value);
  text_.append(buffer, end);
}

void JsonLineWriter::Bool(bool value) {
  BeforeValue();
  after_value_ = true;
  text_.append(value ? "true" : "false");
}

void JsonLineWriter::String(std::string_view value) {
  BeforeValue();
  after_value_ = true;
  bool plain = true;
  for (const char c : value) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte >= 0x80 || c == '"' || c == '\\') {
      plain = false;
      break;
    }
  }
  if (plain) {
    text_.push_back('"');
    text_.append(value);
    text_.push_back('"');
    return;
  }
  // Escapes and UTF-8 (names from a user's mesh) as nlohmann writes them,
  // which also refuses a string that is not UTF-8.
  text_.append(nlohmann::json(std::string(value)).dump());
}

void JsonLineWriter::Vector(const Eigen::Vector3d& v) {
  BeginArray();
  Number(v.x());
  Number(v.y());
  Number(v.z());
  EndArray();
}

}  // namespace rassl::internal
