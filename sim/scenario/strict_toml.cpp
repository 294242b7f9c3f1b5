// The strict TOML reader (sim/scenario/strict_toml.h).
#include "sim/scenario/strict_toml.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/check.h"
#include "core/error.h"

namespace rassl::sim::strict_toml {
namespace {

// A quaternion shorter than this cannot be normalised meaningfully.
constexpr double kMinQuaternionNorm = 1e-6;

}  // namespace

// toml++'s name of a node's type with its article ("a string", "an integer").
std::string TypeName(const toml::node& node) {
  std::ostringstream out;
  out << node.type();
  const std::string name = out.str();
  return (name.find_first_of("aeiou") == 0 ? "an " : "a ") + name;
}

// A short rendering of a value for error messages.
std::string ValueText(const toml::node& node) {
  std::ostringstream out;
  if (const auto* v = node.as_floating_point()) {
    out << v->get();
  } else if (const auto* i = node.as_integer()) {
    out << i->get();
  } else if (const auto* b = node.as_boolean()) {
    out << (b->get() ? "true" : "false");
  } else if (const auto* s = node.as_string()) {
    out << '"' << s->get() << '"';
  } else {
    out << TypeName(node);
  }
  return out.str();
}

[[noreturn]] void FailAt(const Context& ctx, const toml::source_region& where,
                         const std::string& message) {
  throw Error(ctx.file, static_cast<long>(where.begin.line), message,
              static_cast<long>(where.begin.column));
}

// "path: what (value)".
[[noreturn]] void Fail(const Context& ctx, const toml::node& node, const std::string& path,
                       const std::string& what) {
  FailAt(ctx, node.source(), path + ": " + what + " (" + ValueText(node) + ")");
}

// ---- Typed conversions: each refuses a wrong type or a non-finite number.

toml::table ParseDocument(const Context& ctx, std::string_view text) {
  try {
    return toml::parse(text, ctx.file);
  } catch (const toml::parse_error& e) {
    throw Error(ctx.file, static_cast<long>(e.source().begin.line),
                "TOML syntax: " + std::string(e.description()),
                static_cast<long>(e.source().begin.column));
  }
}

double ToDouble(const Context& ctx, const toml::node& node, const std::string& path) {
  double value = 0.0;
  if (const auto* f = node.as_floating_point()) {
    value = f->get();
  } else if (const auto* i = node.as_integer()) {
    value = static_cast<double>(i->get());
  } else {
    Fail(ctx, node, path, "expected a number, got " + TypeName(node));
  }
  if (!std::isfinite(value)) Fail(ctx, node, path, "must be finite");
  return value;
}

int64_t ToInteger(const Context& ctx, const toml::node& node, const std::string& path) {
  const auto* i = node.as_integer();
  if (i == nullptr) {
    Fail(ctx, node, path, "expected an integer, got " + TypeName(node));
  }
  return i->get();
}

bool ToBool(const Context& ctx, const toml::node& node, const std::string& path) {
  const auto* b = node.as_boolean();
  if (b == nullptr) {
    Fail(ctx, node, path, "expected true or false, got " + TypeName(node));
  }
  return b->get();
}

std::string ToText(const Context& ctx, const toml::node& node, const std::string& path) {
  const auto* s = node.as_string();
  if (s == nullptr) {
    Fail(ctx, node, path, "expected a string, got " + TypeName(node));
  }
  return s->get();
}

const toml::table& ToTable(const Context& ctx, const toml::node& node, const std::string& path) {
  const auto* t = node.as_table();
  if (t == nullptr) {
    Fail(ctx, node, path, "expected a table, got " + TypeName(node));
  }
  return *t;
}

const toml::array& ToArray(const Context& ctx, const toml::node& node, const std::string& path,
                           std::optional<size_t> size) {
  const auto* a = node.as_array();
  if (a == nullptr) {
    Fail(ctx, node, path, "expected an array, got " + TypeName(node));
  }
  if (size && a->size() != *size) {
    Fail(ctx, node, path,
         "expected " + std::to_string(*size) + " elements, got " + std::to_string(a->size()));
  }
  return *a;
}

std::string Index(const std::string& path, size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

Eigen::Vector3d ToVector3(const Context& ctx, const toml::node& node, const std::string& path) {
  const toml::array& a = ToArray(ctx, node, path, 3);
  Eigen::Vector3d v;
  for (size_t i = 0; i < 3; ++i) v[static_cast<int>(i)] = ToDouble(ctx, a[i], Index(path, i));
  return v;
}

// [qw, qx, qy, qz], non-zero, normalised.
Eigen::Quaterniond ToQuaternion(const Context& ctx, const toml::node& node,
                                const std::string& path) {
  const toml::array& a = ToArray(ctx, node, path, 4);
  double q[4];
  for (size_t i = 0; i < 4; ++i) q[i] = ToDouble(ctx, a[i], Index(path, i));
  Eigen::Quaterniond quaternion(q[0], q[1], q[2], q[3]);
  // stableNorm: [1e308, 1e308, 0, 0] overflowed norm() to infinity, and
  // normalized() then wrote [0, 0, 0, 0] into every output (a hostile sweep).
  const double norm = quaternion.coeffs().stableNorm();
  if (!(norm >= kMinQuaternionNorm)) {
    Fail(ctx, node, path, "quaternion [qw, qx, qy, qz] must not be zero");
  }
  if (!std::isfinite(norm)) Fail(ctx, node, path, "quaternion is too large to normalise");
  quaternion.coeffs() /= norm;
  return quaternion;
}

// ---- Range checks on a value already read from `node`.

void CheckPositive(const Context& ctx, const toml::node& node, const std::string& path,
                   double value) {
  if (!(value > 0.0)) Fail(ctx, node, path, "must be > 0");
}

void CheckNonNegative(const Context& ctx, const toml::node& node, const std::string& path,
                      double value) {
  if (!(value >= 0.0)) Fail(ctx, node, path, "must be >= 0");
}

void CheckClosedRange(const Context& ctx, const toml::node& node, const std::string& path,
                      double value, double lo, double hi) {
  if (!(value >= lo && value <= hi)) {
    std::ostringstream what;
    what << "must be in [" << lo << ", " << hi << "]";
    Fail(ctx, node, path, what.str());
  }
}

void CheckPositiveAtMost(const Context& ctx, const toml::node& node, const std::string& path,
                         double value, double hi) {
  if (!(value > 0.0 && value <= hi)) {
    std::ostringstream what;
    what << "must be in (0, " << hi << "]";
    Fail(ctx, node, path, what.str());
  }
}

KeyReader::KeyReader(const Context& ctx, const toml::table& table, std::string path,
                     std::initializer_list<std::string_view> allowed)
    : ctx_(ctx), table_(table), path_(std::move(path)), allowed_(allowed) {
  for (const auto& [key, node] : table_) {
    if (std::find(allowed_.begin(), allowed_.end(), key.str()) == allowed_.end()) {
      const toml::source_region& where = key.source().begin.line > 0 ? key.source() : node.source();
      FailAt(ctx_, where, Path(key.str()) + ": unknown key");
    }
  }
}

const toml::node& KeyReader::Require(std::string_view key, const std::string& hint) const {
  const toml::node* node = Get(key);
  if (node == nullptr) {
    // At the line of the table that lacks it; the top level has no line.
    const std::string what =
        Path(key) + ": missing required key" + (hint.empty() ? "" : " (" + hint + ")");
    if (path_.empty()) throw Error(ctx_.file, 0, what);
    FailAt(ctx_, table_.source(), what);
  }
  return *node;
}

}  // namespace rassl::sim::strict_toml
