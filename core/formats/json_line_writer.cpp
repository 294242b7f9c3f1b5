// JSON text without a DOM (see core/formats/json_line_writer.h).
#include "core/formats/json_line_writer.h"

#include <fmt/compile.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string_view>

namespace rassl::internal {

void JsonLineWriter::BeforeValue() {
  if (after_value_) Put(',');
}

void JsonLineWriter::Open(char bracket) {
  BeforeValue();
  Put(bracket);
  after_value_ = false;
}

void JsonLineWriter::Close(char bracket) {
  Put(bracket);
  after_value_ = true;
}

void JsonLineWriter::Key(std::string_view key) {
  String(key);
  Put(':');
  after_value_ = false;
}

void JsonLineWriter::Number(double value) {
  BeforeValue();
  after_value_ = true;
  if (!std::isfinite(value)) {
    Put("null");
    return;
  }
  // A number written lately: its text again.
  uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  RecentNumber& recent = recent_[(bits * 0x9E3779B97F4A7C15ULL) >> (64 - kRecentBits)];
  if (recent.length > 0 && recent.bits == bits) {
    std::memcpy(Room(recent.length), recent.text, recent.length);
    size_ += recent.length;
    return;
  }
  // The shortest round-trip text (at most 24 characters: "-2.2250738585072014e-308"),
  // formatted in place with the format string compiled away.
  char* const begin = Room(32);
  char* end = fmt::format_to(begin, FMT_COMPILE("{}"), value);
  // fmt writes a whole number as "1"; a float stays a float: "1.0". (A loop
  // over the few characters: a memchr call per number cost 3% of a line.)
  bool whole = true;
  for (const char* c = begin; c != end; ++c) whole &= *c != '.' && *c != 'e';
  if (whole) {
    *end++ = '.';
    *end++ = '0';
  }
  const auto length = static_cast<std::size_t>(end - begin);
  size_ += length;
  recent.bits = bits;
  recent.length = static_cast<uint8_t>(length);
  std::memcpy(recent.text, begin, length);
}

void JsonLineWriter::Integer(int64_t value) {
  BeforeValue();
  after_value_ = true;
  char* const begin = Room(24);
  size_ += static_cast<std::size_t>(fmt::format_to(begin, FMT_COMPILE("{}"), value) - begin);
}

void JsonLineWriter::Bool(bool value) {
  BeforeValue();
  after_value_ = true;
  Put(value ? "true" : "false");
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
    char* const out = Room(value.size() + 2);
    out[0] = '"';
    std::memcpy(out + 1, value.data(), value.size());
    out[value.size() + 1] = '"';
    size_ += value.size() + 2;
    return;
  }
  // Escapes and UTF-8 (names from a user's mesh) as nlohmann writes them,
  // which also refuses a string that is not UTF-8.
  Put(nlohmann::json(std::string(value)).dump());
}

void JsonLineWriter::Vector(const Eigen::Vector3d& v) {
  BeginArray();
  Number(v.x());
  Number(v.y());
  Number(v.z());
  EndArray();
}

}  // namespace rassl::internal
