// A strict reader of TOML files (toml++): typed conversions that refuse a wrong
// type or a non-finite number, range checks, and a reader of one table's keys
// that refuses any key it was not told of, every error carrying the file, line
// and column toml++ recorded (rassl::Error). The scenario file (sim/scenario/scenario.h)
// is read with it, and so is every other TOML file rassl reads. toml++ is slow
// to compile, so only the files that read TOML include this header.
#pragma once

#include <toml++/toml.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/check.h"

namespace rassl::sim::strict_toml {

// The file name used in every error of one parse.
struct Context {
  std::string file;
};

// toml++'s name of a node's type with its article ("a string", "an integer").
std::string TypeName(const toml::node& node);
// A short rendering of a value for error messages.
std::string ValueText(const toml::node& node);

// Throws rassl::Error at the region's line and column.
[[noreturn]] void FailAt(const Context& ctx, const toml::source_region& where,
                         const std::string& message);
// "path: what (value)", at the node's line and column.
[[noreturn]] void Fail(const Context& ctx, const toml::node& node, const std::string& path,
                       const std::string& what);

// ---- Typed conversions: each refuses a wrong type or a non-finite number.
// The whole document; throws rassl::Error "FILE:LINE:COLUMN: TOML syntax:
// ..." for a syntax error or a duplicate key (toml++ gives their place).
toml::table ParseDocument(const Context& ctx, std::string_view text);

double ToDouble(const Context& ctx, const toml::node& node, const std::string& path);
int64_t ToInteger(const Context& ctx, const toml::node& node, const std::string& path);
bool ToBool(const Context& ctx, const toml::node& node, const std::string& path);
std::string ToText(const Context& ctx, const toml::node& node, const std::string& path);
const toml::table& ToTable(const Context& ctx, const toml::node& node, const std::string& path);
// An array, of exactly `size` elements when given.
const toml::array& ToArray(const Context& ctx, const toml::node& node, const std::string& path,
                           std::optional<size_t> size = std::nullopt);
// "path[i]".
std::string Index(const std::string& path, size_t i);
Eigen::Vector3d ToVector3(const Context& ctx, const toml::node& node, const std::string& path);
// [qw, qx, qy, qz], non-zero, normalised.
Eigen::Quaterniond ToQuaternion(const Context& ctx, const toml::node& node,
                                const std::string& path);

// ---- Range checks on a value already read from `node`.
void CheckPositive(const Context& ctx, const toml::node& node, const std::string& path,
                   double value);
void CheckNonNegative(const Context& ctx, const toml::node& node, const std::string& path,
                      double value);
void CheckClosedRange(const Context& ctx, const toml::node& node, const std::string& path,
                      double value, double lo, double hi);
void CheckPositiveAtMost(const Context& ctx, const toml::node& node, const std::string& path,
                         double value, double hi);

// The keys of one table. The allowed keys are given up front and anything
// else is refused at once, so a misspelt key is reported as unknown rather
// than as the required key it was meant to be.
class KeyReader {
 public:
  KeyReader(const Context& ctx, const toml::table& table, std::string path,
            std::initializer_list<std::string_view> allowed);

  const Context& ctx() const { return ctx_; }

  // "path.key" (or "key" at the top level).
  std::string Path(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  }

  // The value of `key`, or nullptr when absent.
  const toml::node* Get(std::string_view key) const {
    RASSL_CHECK_MSG(std::find(allowed_.begin(), allowed_.end(), key) != allowed_.end(),
                    "key " << key << " not in the allowed list of " << path_);
    return table_.get(key);
  }

  // The value of `key`; absent is an error at the table's own line.
  const toml::node& Require(std::string_view key, const std::string& hint = {}) const;

 private:
  const Context& ctx_;
  const toml::table& table_;
  std::string path_;
  std::vector<std::string_view> allowed_;
};

// A number read from an optional key with a range check, written to `out`.
template <typename Check>
bool ReadDouble(const KeyReader& reader, std::string_view key, double& out, Check check) {
  const toml::node* node = reader.Get(key);
  if (node == nullptr) return false;
  const double value = ToDouble(reader.ctx(), *node, reader.Path(key));
  check(reader.ctx(), *node, reader.Path(key), value);
  out = value;
  return true;
}

inline auto Positive() { return CheckPositive; }
inline auto NonNegative() { return CheckNonNegative; }
inline auto InRange(double lo, double hi) {
  return [lo, hi](const Context& ctx, const toml::node& node, const std::string& path,
                  double value) { CheckClosedRange(ctx, node, path, value, lo, hi); };
}
// (0, hi]: a positive value with a cap (a value whose use would overflow).
inline auto PositiveAtMost(double hi) {
  return [hi](const Context& ctx, const toml::node& node, const std::string& path, double value) {
    CheckPositiveAtMost(ctx, node, path, value, hi);
  };
}
// An integer in [lo, hi] given as a number (8000, 16000.0; not 16000.5).
inline auto WholeInRange(double lo, double hi) {
  return
      [lo, hi](const Context& ctx, const toml::node& node, const std::string& path, double value) {
        CheckClosedRange(ctx, node, path, value, lo, hi);
        if (value != std::round(value)) Fail(ctx, node, path, "must be a whole number");
      };
}
inline auto AnyFinite() {
  return [](const Context&, const toml::node&, const std::string&, double) {};
}

}  // namespace rassl::sim::strict_toml
