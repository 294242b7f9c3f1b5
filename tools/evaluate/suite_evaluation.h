// Evaluating a generated suite (`rassl evaluate --suite`, issue 12): the
// suite's index (worlds.csv of `rassl generate`), shards of it (world indices
// I, I + N, ...), one world at a time through RunEvaluation, and the files a
// world leaves: its metrics (metrics.json / metrics.csv as `rassl evaluate`
// writes them, without the wall-time fields) and its per-frame errors, which
// the category summary (suite_report.h) is computed from. A world that fails
// is recorded with its error and the others go on.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tools/evaluate/evaluation.h"

namespace rassl::tools {

// One line of a suite's worlds.csv.
struct SuiteWorld {
  int64_t index = 0;
  std::string name;  // "world-0007"
  std::string placement;
  std::string motion;
  std::string shape;
  std::filesystem::path scenario;  // absolute or relative to the working folder
};

struct SuiteIndex {
  std::filesystem::path dir;
  std::vector<SuiteWorld> worlds;  // in index order
  int max_order = 4;               // the suite file's max_order (DIR/suite.toml)
  // FNV-1a of worlds.csv: shards of different suites are not merged.
  uint64_t fingerprint = 0;
};

// Reads DIR/worlds.csv and DIR/suite.toml; throws rassl::Error with file and
// line for a malformed line.
SuiteIndex ReadSuiteIndex(const std::filesystem::path& dir);

// A shard "I/N": worlds whose position in the index is I mod N.
struct Shard {
  int64_t index = 0;
  int64_t count = 1;
};
// "I/N" with 0 <= I < N <= kMaxShards; nullopt if malformed.
std::optional<Shard> ParseShard(std::string_view text);
inline constexpr int64_t kMaxShards = 100000;

// What one world left.
struct WorldResult {
  SuiteWorld world;
  bool ok = false;
  std::string message;       // why it failed
  std::string metrics_json;  // the files' texts, when ok
  std::string metrics_csv;
  std::string errors_csv;  // order,frame,time,active,estimate,error,inside_95
};

// The file names of a world's outputs.
std::string WorldMetricsJsonName(const SuiteWorld& world);  // "world-0007.metrics.json"
std::string WorldMetricsCsvName(const SuiteWorld& world);
std::string WorldErrorsName(const SuiteWorld& world);  // "world-0007.errors.csv"

// Evaluates the worlds of `shard` (all cores, several worlds at once);
// progress(done, total) after each world. Results in index order.
std::vector<WorldResult> EvaluateSuite(const SuiteIndex& suite, const Shard& shard,
                                       const EvaluationOptions& options,
                                       const std::function<void(int, int)>& progress);

// The status lines of worlds.csv in a result: world,name,placement,motion,
// shape,status,message (message last, to the end of the line).
std::string WorldStatusCsv(const std::vector<WorldResult>& results);

// Reads a shard folder written by `evaluate --suite --shard`: its shard.json
// and worlds.csv and every world's files. Throws rassl::Error naming the file.
struct ShardPart {
  Shard shard;
  uint64_t fingerprint = 0;
  std::vector<WorldResult> results;
};
ShardPart ReadShardPart(const std::filesystem::path& dir);

// The worlds of every shard 0..N-1 of one suite, back in index order (world
// k from shard k mod N). Throws rassl::Error naming the part (`names[i]` is
// where parts[i] was read) if a shard is of another suite or split, given
// twice, or missing.
std::vector<WorldResult> MergeShards(const std::vector<ShardPart>& parts,
                                     const std::vector<std::string>& names);
std::string ShardJson(const Shard& shard, uint64_t fingerprint, size_t worlds);

}  // namespace rassl::tools
