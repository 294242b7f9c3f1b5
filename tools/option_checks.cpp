#include "tools/option_checks.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <system_error>

namespace rassl::tools {

CLI::Validator FiniteIn(double lo, double hi, bool lo_open, const std::string& name,
                        const std::string& what) {
  return CLI::Validator(
      [=](std::string& input) -> std::string {
        double value = 0.0;
        const bool ok = CLI::detail::lexical_cast(input, value) && std::isfinite(value) &&
                        (lo_open ? value > lo : value >= lo) && value <= hi;
        return ok ? std::string() : "Value " + input + " is not " + what;
      },
      name, name);
}

const CLI::Validator kFiniteNumber =
    FiniteIn(std::numeric_limits<double>::lowest(), std::numeric_limits<double>::max(), false,
             "FINITE", "a finite number");
const CLI::Validator kPositive =
    FiniteIn(0.0, std::numeric_limits<double>::max(), true, "POSITIVE", "a finite number > 0");
const CLI::Validator kNonNegative =
    FiniteIn(0.0, std::numeric_limits<double>::max(), false, "NONNEGATIVE", "a finite number >= 0");
const CLI::Validator kProbability =
    FiniteIn(0.0, 1.0, false, "PROBABILITY", "a probability in [0, 1]");

const CLI::Validator kUnsigned(
    [](std::string& input) -> std::string {
      uint64_t value = 0;
      const char* end = input.data() + input.size();
      const auto [ptr, ec] = std::from_chars(input.data(), end, value);
      const bool ok = !input.empty() && ec == std::errc() && ptr == end;
      return ok ? std::string() : "Value " + input + " is not an integer in [0, 2^64 - 1]";
    },
    "UNSIGNED", "UNSIGNED");

// `--out ''` failed later as a run-time error, "cannot make absolute path"
// (a hostile sweep): it is a usage error.
const CLI::Validator kNonEmpty(
    [](std::string& input) -> std::string {
      return input.empty() ? "an empty path names no file" : std::string();
    },
    "PATH", "PATH");

}  // namespace rassl::tools
