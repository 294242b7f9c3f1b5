// ODAS's JSON hop stream (see core/odas/odas_reader.h). The objects are cut
// out of the stream by brace depth (outside strings) before nlohmann::json
// parses each one, so that a hop is available as soon as its closing brace
// arrives (a live socket never ends) and so that every message can name the
// line it is about.
#include "core/odas/odas_reader.h"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <nlohmann/json.hpp>
#include <utility>

#include "core/error.h"

namespace rassl::odas {
namespace {

using Json = nlohmann::json;

// The line of byte `offset` of `text`, which starts on `first_line`.
long LineAt(const std::string& text, size_t offset, long first_line) {
  long line = first_line;
  for (size_t i = 0; i < offset && i < text.size(); ++i) line += text[i] == '\n';
  return line;
}

class HopParser {
 public:
  HopParser(const std::string& name, long line, OdasStream kind)
      : name_(name), line_(line), kind_(kind) {}

  OdasHop Parse(const Json& root) const {
    if (!root.is_object()) Fail("a hop must be a JSON object");
    OdasHop hop;
    hop.line = line_;
    const Json& stamp = Required(root, "timeStamp");
    if (!stamp.is_number_unsigned() || stamp.get<uint64_t>() < 1) {
      Fail("timeStamp must be an integer >= 1 (ODAS counts hops from 1), got " + stamp.dump());
    }
    hop.time_stamp = stamp.get<uint64_t>();
    const Json& sources = Required(root, "src");
    if (!sources.is_array()) Fail("src must be an array");
    if (sources.size() > kMaxOdasSources) {
      Fail(fmt::format("src has {} sources, more than the {} a hop may have", sources.size(),
                       kMaxOdasSources));
    }
    for (size_t i = 0; i < sources.size(); ++i) hop.sources.push_back(Source(sources[i], i));
    return hop;
  }

 private:
  OdasSource Source(const Json& s, size_t i) const {
    const std::string where = fmt::format("src[{}]", i);
    if (!s.is_object()) Fail(where + " must be an object");
    OdasSource source;
    for (int axis = 0; axis < 3; ++axis) {
      const char* key = axis == 0 ? "x" : axis == 1 ? "y" : "z";
      source.direction[axis] = Number(s, key, where);
    }
    if (kind_ == OdasStream::kPotentials) {
      source.value = Number(s, "E", where);
      if (source.value < 0.0) Fail(fmt::format("{}.E must be >= 0, got {}", where, source.value));
    } else {
      source.value = Number(s, "activity", where);
      if (source.value < 0.0 || source.value > 1.0) {
        Fail(fmt::format("{}.activity must be in [0, 1], got {}", where, source.value));
      }
      const Json& id = Required(s, "id", where);
      if (!id.is_number_integer()) Fail(where + ".id must be an integer");
      source.id = id.get<int64_t>();
      if (const auto tag = s.find("tag"); tag != s.end() && !tag->is_string()) {
        Fail(where + ".tag must be a string");
      }
    }
    return source;
  }

  double Number(const Json& object, const char* key, const std::string& where) const {
    const Json& value = Required(object, key, where);
    if (!value.is_number()) Fail(fmt::format("{}.{} must be a number", where, key));
    const double number = value.get<double>();
    if (!std::isfinite(number)) Fail(fmt::format("{}.{} is not finite", where, key));
    return number;
  }

  const Json& Required(const Json& object, const char* key, const std::string& where = "") const {
    const auto it = object.find(key);
    if (it == object.end()) {
      Fail(fmt::format("{}{}{} is missing", where, where.empty() ? "" : ".", key));
    }
    return *it;
  }

  [[noreturn]] void Fail(const std::string& what) const { throw Error(name_, line_, what); }

  const std::string& name_;
  long line_;
  OdasStream kind_;
};

}  // namespace

OdasReader::OdasReader(std::istream& in, std::string name, OdasStream kind)
    : in_(&in), name_(std::move(name)), kind_(kind) {}

std::optional<std::string> OdasReader::NextObjectText(long& start_line) {
  std::string text;
  int depth = 0;
  bool in_string = false;
  bool escaped = false;
  for (int c = in_->get(); c != std::char_traits<char>::eof(); c = in_->get()) {
    const char ch = static_cast<char>(c);
    if (depth == 0) {
      if (ch == '\n') ++line_;
      if (ch == ' ' || ch == '\t' || ch == '\r' || ch == '\n') continue;
      if (ch != '{') {
        throw Error(name_, line_,
                    fmt::format("expected an ODAS hop object '{{', found '{}'",
                                std::isprint(static_cast<unsigned char>(ch))
                                    ? std::string(1, ch)
                                    : fmt::format("\\x{:02x}", c)));
      }
      start_line = line_;
    }
    text.push_back(ch);
    if (text.size() > kMaxOdasObjectBytes) {
      throw Error(name_, start_line,
                  fmt::format("a hop object longer than {} bytes (4 MiB) is not ODAS output",
                              kMaxOdasObjectBytes));
    }
    if (ch == '\n') ++line_;
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (ch == '\\') {
        escaped = true;
      } else if (ch == '"') {
        in_string = false;
      }
      continue;
    }
    if (ch == '"') {
      in_string = true;
    } else if (ch == '{' || ch == '[') {
      ++depth;
    } else if (ch == '}' || ch == ']') {
      if (--depth == 0) return text;
    }
  }
  if (in_->bad()) throw Error(name_, line_, "read error");
  if (!text.empty()) throw Error(name_, start_line, "the hop object starting here never ends");
  return std::nullopt;
}

std::optional<OdasHop> OdasReader::Next() {
  long start_line = line_;
  const std::optional<std::string> text = NextObjectText(start_line);
  if (!text) return std::nullopt;
  Json root;
  try {
    root = Json::parse(*text);
  } catch (const Json::parse_error& e) {
    throw Error(name_, LineAt(*text, e.byte == 0 ? 0 : e.byte - 1, start_line),
                std::string("not JSON: ") + e.what());
  } catch (const Json::exception& e) {  // e.g. a number too large for a double
    throw Error(name_, start_line, std::string("not JSON: ") + e.what());
  }
  OdasHop hop = HopParser(name_, start_line, kind_).Parse(root);
  if (last_time_stamp_ && hop.time_stamp <= *last_time_stamp_) {
    throw Error(
        name_, start_line,
        fmt::format("timeStamp must increase: {} follows {}", hop.time_stamp, *last_time_stamp_));
  }
  last_time_stamp_ = hop.time_stamp;
  return hop;
}

}  // namespace rassl::odas
