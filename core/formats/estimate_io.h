// estimates.jsonl (rassl.estimate/1, shared/spec/interfaces.md): the writer
// `rassl localize` uses, and a reader for tests and evaluation.
#pragma once

#include <istream>
#include <optional>
#include <ostream>
#include <string>

#include "core/estimate.h"

namespace rassl {

inline constexpr const char* kEstimateSchema = "rassl.estimate/1";

// One estimate as one JSON line (with the trailing newline); position and
// covariance are null where the estimate has none. Numbers read back to the
// same double. Checks (aborts) that every written number is finite.
void WriteEstimateLine(std::ostream& out, const Estimate& estimate);

// Reads estimates line by line; throws rassl::Error "NAME:LINE: key: what".
class EstimateReader {
 public:
  EstimateReader(std::istream& in, std::string name);
  std::optional<Estimate> Next();

 private:
  std::istream* in_;
  std::string name_;
  long line_ = 0;
};

}  // namespace rassl
