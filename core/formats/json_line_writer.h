// A JSON line written straight into a string, for the per-frame lines of
// truth.jsonl and observations.jsonl. Building an nlohmann DOM per line and
// dumping it was most of a `rassl simulate` frame (a truth line holds ~130
// paths and ~2700 numbers: 400 us a frame against 190 us of image sources);
// this writes the same JSON with no tree and no allocation per value.
//
// Numbers are written as nlohmann writes them where it matters to a reader:
// the shortest text that reads back as the same double (fmt's Dragonbox;
// nlohmann's Grisu2 is round-trip too, and the two can differ in the last
// digit of a rare value), "1.0" for a whole number (so the value stays a
// float to a typed reader), integers as integers, and null for NaN or
// infinity. Internal to core/formats.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

namespace rassl::internal {

// An object key written as it is: a string literal, checked when compiled to
// need no escaping (printable ASCII, no quote or backslash), so that writing
// it is one copy of a length the compiler knows. The keys are the formats'
// own names; a key from data would need String's escaping.
class PlainKey {
 public:
  template <std::size_t N>
  consteval PlainKey(const char (&key)[N]) : text_(key, N - 1) {  // NOLINT: implicit on purpose
    for (const char c : text_) {
      if (c < 0x20 || c > 0x7E || c == '"' || c == '\\') throw "a key that needs escaping";
    }
  }
  constexpr std::string_view text() const { return text_; }

 private:
  std::string_view text_;
};

class JsonLineWriter {
 public:
  void BeginObject() { Open('{'); }
  void EndObject() { Close('}'); }
  void BeginArray() { Open('['); }
  void EndArray() { Close(']'); }

  // The next key of the open object; its value follows.
  void Key(PlainKey key) {
    BeforeValue();
    const std::string_view k = key.text();
    char* const out = Room(k.size() + 3);
    out[0] = '"';
    std::memcpy(out + 1, k.data(), k.size());
    out[k.size() + 1] = '"';
    out[k.size() + 2] = ':';
    size_ += k.size() + 3;
    after_value_ = false;
  }

  void Number(double value);
  void Integer(int64_t value);
  void Bool(bool value);
  void String(std::string_view value);
  void Vector(const Eigen::Vector3d& v) {
    BeginArray();
    Number(v.x());
    Number(v.y());
    Number(v.z());
    EndArray();
  }

  // A key and its value.
  void NumberField(PlainKey key, double value) {
    Key(key);
    Number(value);
  }
  void IntegerField(PlainKey key, int64_t value) {
    Key(key);
    Integer(value);
  }
  void BoolField(PlainKey key, bool value) {
    Key(key);
    Bool(value);
  }
  void StringField(PlainKey key, std::string_view value) {
    Key(key);
    String(value);
  }
  void VectorField(PlainKey key, const Eigen::Vector3d& v) {
    Key(key);
    Vector(v);
  }

  // Room for a line of about `bytes` (a truth line of ~130 paths is 52 kB:
  // growing to it by doubling copied it twice over).
  void Reserve(std::size_t bytes) {
    if (bytes > text_.size()) text_.resize(bytes);
  }

  // The line so far; a finished line has every object and array closed.
  std::string_view text() const { return {text_.data(), size_}; }

  // Starts a new line, keeping the buffer (and the recent numbers): a
  // writer kept per thread allocates and clears its ~50 kB once, not per line.
  void Clear() {
    size_ = 0;
    after_value_ = false;
  }

 private:
  // Inline: each is a few instructions, called for every value of a line
  // (as calls they were a tenth of a truth line's time).
  void BeforeValue() {
    if (after_value_) Put(',');
  }
  void Open(char bracket) {
    BeforeValue();
    Put(bracket);
    after_value_ = false;
  }
  void Close(char bracket) {
    Put(bracket);
    after_value_ = true;
  }
  void Grow(std::size_t n);  // out of line: rare

  // Room for n more characters at the end of the line: the buffer grows in
  // steps, and characters are written into it in place (a std::string
  // append per token, each a memmove call, cost a tenth of a truth line).
  char* Room(std::size_t n) {
    if (size_ + n > text_.size()) Grow(n);
    return text_.data() + size_;
  }
  void Put(char c) {
    *Room(1) = c;
    ++size_;
  }
  void Put(std::string_view s) {
    std::memcpy(Room(s.size()), s.data(), s.size());
    size_ += s.size();
  }

  std::string text_;  // the line in its first size_ characters
  std::size_t size_ = 0;
  bool after_value_ = false;  // a comma goes before the next value or key

  // The texts of recently written numbers by their bits, a direct-mapped
  // table: a truth line repeats the array's and the sources' positions at
  // both ends of every path, a quarter of its numbers that are not whole
  // (the moving benchmark), and copying a text is cheaper than formatting.
  struct RecentNumber {
    uint64_t bits = 0;
    uint8_t length = 0;  // 0: empty
    char text[31] = {};
  };
  static constexpr int kRecentBits = 8;
  RecentNumber recent_[1 << kRecentBits];
};

}  // namespace rassl::internal
