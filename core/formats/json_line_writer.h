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
#include <cstdint>
#include <string>
#include <string_view>

namespace rassl::internal {

class JsonLineWriter {
 public:
  void BeginObject() { Open('{'); }
  void EndObject() { Close('}'); }
  void BeginArray() { Open('['); }
  void EndArray() { Close(']'); }

  // The next key of the open object; its value follows.
  void Key(std::string_view key);

  void Number(double value);
  void Integer(int64_t value);
  void Bool(bool value);
  void String(std::string_view value);
  void Vector(const Eigen::Vector3d& v);

  // A key and its value.
  void NumberField(std::string_view key, double value) {
    Key(key);
    Number(value);
  }
  void IntegerField(std::string_view key, int64_t value) {
    Key(key);
    Integer(value);
  }
  void BoolField(std::string_view key, bool value) {
    Key(key);
    Bool(value);
  }
  void StringField(std::string_view key, std::string_view value) {
    Key(key);
    String(value);
  }
  void VectorField(std::string_view key, const Eigen::Vector3d& v) {
    Key(key);
    Vector(v);
  }

  // The line so far; a finished line has every object and array closed.
  const std::string& text() const { return text_; }

 private:
  void Open(char bracket);
  void Close(char bracket);
  void BeforeValue();

  std::string text_;
  bool after_value_ = false;  // a comma goes before the next value or key
};

}  // namespace rassl::internal
