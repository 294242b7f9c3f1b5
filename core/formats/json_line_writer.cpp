// JSON text without a DOM (see core/formats/json_line_writer.h).
#include "core/formats/json_line_writer.h"

#include <fmt/compile.h>
#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string_view>

namespace rassl::internal {
namespace {

// "00" .. "99", two digits at a time.
constexpr char kDigitPairs[] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
    "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";

// The decimal digits of n: from its bit width (log10(2) ~ 1233 / 4096),
// then one comparison (a loop dividing by ten was half a number's cost).
int DigitCount(uint64_t n) {
  static constexpr uint64_t kPowersOfTen[] = {1ULL,
                                              10ULL,
                                              100ULL,
                                              1000ULL,
                                              10000ULL,
                                              100000ULL,
                                              1000000ULL,
                                              10000000ULL,
                                              100000000ULL,
                                              1000000000ULL,
                                              10000000000ULL,
                                              100000000000ULL,
                                              1000000000000ULL,
                                              10000000000000ULL,
                                              100000000000000ULL,
                                              1000000000000000ULL,
                                              10000000000000000ULL,
                                              100000000000000000ULL,
                                              1000000000000000000ULL,
                                              10000000000000000000ULL};
  const uint64_t m = n | 1;  // 0 has one digit; the count is the same otherwise
  const int power = (64 - __builtin_clzll(m)) * 1233 >> 12;
  return power + 1 - (m < kPowersOfTen[power]);
}

// The digits of n, `count` of them, ending at `end` (an exponent's).
void WriteDigits(uint64_t n, int count, char* end) {
  while (count >= 2) {
    std::memcpy(end - 2, kDigitPairs + 2 * (n % 100), 2);
    n /= 100;
    end -= 2;
    count -= 2;
  }
  if (count == 1) *--end = static_cast<char>('0' + n);
}

// The 8 digits of v < 10^8, leading zeros included, at out: two halves of
// four digits, each two pairs, in 32-bit arithmetic with no chain longer than
// two divisions (the pair loop above divides a 17-digit significand by 100
// eight times in sequence, and was most of a number's cost).
void WriteEightDigits(uint32_t v, char* out) {
  const uint32_t high = v / 10000, low = v % 10000;
  std::memcpy(out + 0, kDigitPairs + 2 * (high / 100), 2);
  std::memcpy(out + 2, kDigitPairs + 2 * (high % 100), 2);
  std::memcpy(out + 4, kDigitPairs + 2 * (low / 100), 2);
  std::memcpy(out + 6, kDigitPairs + 2 * (low % 100), 2);
}

// A significand's 17 digits, leading zeros included, at out (Dragonbox's
// shortest significand of a double has at most 17 digits); its own digits
// are the last DigitCount(n).
void WriteSeventeenDigits(uint64_t n, char* out) {
  const uint64_t upper = n / 100000000;  // < 10^9
  const auto top = static_cast<uint32_t>(upper / 100000000);
  out[0] = static_cast<char>('0' + top);
  WriteEightDigits(static_cast<uint32_t>(upper - uint64_t{top} * 100000000), out + 1);
  WriteEightDigits(static_cast<uint32_t>(n - upper * 100000000), out + 9);
}

// A finite value's shortest round-trip text, as fmt writes "{}" (the digits
// are fmt's Dragonbox's; the layout is fmt 9's general format: scientific
// below 1e-4 and from 1e16, "1e+20" with at least two exponent digits),
// but with ".0" after a whole number so that it reads back as a float.
// fmt's own writer went through its general float formatting (padding,
// locale, grouping), which was half of a number's cost and a fifth of a
// truth line; tests/core/formats/json_line_writer_test.cpp checks the
// texts against fmt's on random values. to_decimal is fmt's detail, not
// its public API: that test is what fails first if a later fmt changes it.
// The digits are laid out by copies of a fixed 17 bytes (the compiler
// inlines them; a copy of the digits' own length is a library call), so
// `out` needs kNumberRoom bytes of room, past the text's own end.
constexpr std::size_t kNumberRoom = 48;
char* WriteShortest(double value, char* out) {
  if (std::signbit(value)) {
    *out++ = '-';
    value = -value;
  }
  const auto decimal = fmt::detail::dragonbox::to_decimal(value);
  const uint64_t significand = decimal.significand;
  const int digits = DigitCount(significand);
  const int exponent = decimal.exponent;      // value = significand * 10^exponent
  const int leading = exponent + digits - 1;  // the first digit's power of ten
  // The 17 digits and room after them for the fixed copies below to read
  // (at most 16 bytes past the last digit; what they copy there lands past
  // the text's end).
  char all[17 + 16];
  WriteSeventeenDigits(significand, all);
  const char* const own = all + (17 - digits);  // the significand's digits
  if (leading < -4 || leading >= 16) {
    // d[.ddd]e+XX
    out[0] = own[0];
    char* end = out + 1;
    if (digits > 1) {
      out[1] = '.';
      std::memcpy(out + 2, own + 1, 16);
      end = out + digits + 1;
    }
    *end++ = 'e';
    *end++ = leading < 0 ? '-' : '+';
    const int power = std::abs(leading);
    const int power_digits = power >= 100 ? 3 : 2;
    WriteDigits(static_cast<uint64_t>(power), power_digits, end + power_digits);
    return end + power_digits;
  }
  if (exponent >= 0) {
    // ddd000.0 (digits + exponent <= 16)
    std::memcpy(out, own, 17);
    out += digits;
    std::memset(out, '0', static_cast<size_t>(exponent));
    out += exponent;
    *out++ = '.';
    *out++ = '0';
    return out;
  }
  const int integral = digits + exponent;  // digits before the point
  if (integral > 0) {
    // dd.ddd (integral <= 16)
    std::memcpy(out, own, 16);
    out[integral] = '.';
    std::memcpy(out + integral + 1, own + integral, 17);
    return out + digits + 1;
  }
  // 0.000ddd (at most three zeros after the point)
  *out++ = '0';
  *out++ = '.';
  std::memset(out, '0', static_cast<size_t>(-integral));
  out += -integral;
  std::memcpy(out, own, 17);
  return out + digits;
}

}  // namespace

void JsonLineWriter::Grow(std::size_t n) {
  text_.resize(std::max(2 * text_.size(), size_ + n + 256));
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
  // Texts are copied whole: a fixed size the compiler inlines, where a copy
  // of the text's own length is a library call (lines 3% faster).
  RecentNumber& recent = recent_[(bits * 0x9E3779B97F4A7C15ULL) >> (64 - kRecentBits)];
  if (recent.length > 0 && recent.bits == bits) {
    std::memcpy(Room(sizeof recent.text), recent.text, sizeof recent.text);
    size_ += recent.length;
    return;
  }
  // The shortest round-trip text, at most 24 characters
  // ("-2.2250738585072014e-308"), written in place.
  char* const begin = Room(kNumberRoom);
  char* const end = WriteShortest(value, begin);
  const auto length = static_cast<std::size_t>(end - begin);
  size_ += length;
  recent.bits = bits;
  recent.length = static_cast<uint8_t>(length);
  std::memcpy(recent.text, begin, sizeof recent.text);  // Room above: 31 bytes are there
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

}  // namespace rassl::internal
