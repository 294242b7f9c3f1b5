// truth.jsonl (rassl.truth/1): one line per frame of the simulator's ground
// truth, as shared/spec/interfaces.md specifies.
#pragma once

#include <filesystem>
#include <istream>
#include <ostream>
#include <vector>

#include "core/truth.h"

namespace rassl {

inline constexpr const char* kTruthSchema = "rassl.truth/1";

// Writes one frame as one JSON line (numbers round-trip exactly).
void WriteTruthLine(std::ostream& out, const TruthFrame& frame);

// Reads a whole truth.jsonl; throws rassl::Error naming `name`, the line and
// the key for anything that is not a rassl.truth/1 frame.
std::vector<TruthFrame> ReadTruth(std::istream& in, const std::string& name);
std::vector<TruthFrame> ReadTruthFile(const std::filesystem::path& path);

}  // namespace rassl
