// CLI11 validators shared by the commands, so that every bad option value is
// a usage error (status 2) with a readable message. CLI11's own ranges let
// NaN through (every comparison with NaN is false) and wrap "-1" into an
// unsigned 2^64 - 1; these do not.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace rassl::tools {

// A finite number in [lo, hi], or (lo, hi] if lo_open.
CLI::Validator FiniteIn(double lo, double hi, bool lo_open, const std::string& name,
                        const std::string& what);

extern const CLI::Validator kFiniteNumber;  // any finite number
extern const CLI::Validator kPositive;      // finite, > 0
extern const CLI::Validator kNonNegative;   // finite, >= 0
extern const CLI::Validator kProbability;   // in [0, 1]
extern const CLI::Validator kUnsigned;      // an integer in [0, 2^64 - 1]
extern const CLI::Validator kNonEmpty;      // a path that is not "" (std::filesystem fails on it)

}  // namespace rassl::tools
