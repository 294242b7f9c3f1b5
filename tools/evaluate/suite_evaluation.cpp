// Suite evaluation (tools/evaluate/suite_evaluation.h).
#include "tools/evaluate/suite_evaluation.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <charconv>
#include <fstream>
#include <iterator>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/check.h"
#include "core/error.h"
#include "sim/worlds/suite_file.h"
#include "tools/evaluate/evaluation_report.h"

namespace rassl::tools {
namespace {

std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string(), 0, "cannot open");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error(path.string(), 0, "cannot read");
  return text;
}

uint64_t Fnv1a(std::string_view text) {
  uint64_t hash = 14695981039346656037ull;
  for (const char c : text) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 1099511628211ull;
  }
  return hash;
}

// The first `n` comma-separated fields of a line, and the rest after them.
std::optional<std::vector<std::string>> Fields(const std::string& line, size_t n, bool rest) {
  std::vector<std::string> fields;
  size_t begin = 0;
  for (size_t k = 0; k < n; ++k) {
    const size_t comma = line.find(',', begin);
    const bool last = k + 1 == n && !rest;
    if (last) {
      if (comma != std::string::npos) return std::nullopt;
      fields.push_back(line.substr(begin));
      return fields;
    }
    if (comma == std::string::npos) return std::nullopt;
    fields.push_back(line.substr(begin, comma - begin));
    begin = comma + 1;
  }
  fields.push_back(line.substr(begin));
  return fields;
}

std::optional<int64_t> ToInt(const std::string& text) {
  int64_t value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
  return value;
}

// Lines of a text, without their newline; a last line without one is kept.
std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The scenario's per-frame errors, one line per frame and order.
std::string ErrorsCsv(const EvaluationResult& result) {
  std::string csv = "order,frame,time,active,estimate,error,inside_95,truth_lead\n";
  for (const FrameRecord& r : result.frames) {
    const bool estimate = r.estimate.position.has_value();
    csv += fmt::format("{},{},{},{},{},{},{},{}\n", r.order, r.frame, r.time, r.active ? 1 : 0,
                       estimate ? 1 : 0, estimate ? fmt::format("{}", r.error) : "",
                       r.inside_95 ? 1 : 0, r.truth_lead ? fmt::format("{}", *r.truth_lead) : "");
  }
  return csv;
}

// One world through the evaluation; its failure is its result.
WorldResult EvaluateWorld(const SuiteWorld& world, const EvaluationOptions& base) {
  WorldResult out;
  out.world = world;
  try {
    EvaluationOptions options = base;
    options.scenarios = {world.scenario};
    const EvaluationResult result = RunEvaluation(options, nullptr);
    out.metrics_json = MetricsJsonText(result, /*timings=*/false);
    out.metrics_csv = MetricsCsvText(result, /*timings=*/false);
    out.errors_csv = ErrorsCsv(result);
    out.ok = true;
  } catch (const std::exception& e) {
    out.message = e.what();
    for (char& c : out.message) {
      if (c == '\n' || c == '\r') c = ' ';
    }
  }
  return out;
}

}  // namespace

SuiteIndex ReadSuiteIndex(const std::filesystem::path& dir) {
  SuiteIndex index;
  index.dir = dir;
  const std::filesystem::path path = dir / "worlds.csv";
  const std::string text = ReadText(path);
  index.fingerprint = Fnv1a(text);
  index.max_order = sim::LoadSuite(dir / "suite.toml").max_order;
  const std::vector<std::string> lines = Lines(text);
  if (lines.empty() || lines[0] != "world,name,placement,motion,shape,scenario") {
    throw Error(path.string(), 1, "not a suite index (expected the header of `rassl generate`)");
  }
  for (size_t k = 1; k < lines.size(); ++k) {
    const long line = static_cast<long>(k + 1);
    const auto fields = Fields(lines[k], 6, false);
    if (!fields) throw Error(path.string(), line, "expected 6 comma-separated fields");
    const auto number = ToInt((*fields)[0]);
    if (!number || *number != static_cast<int64_t>(k - 1)) {
      throw Error(path.string(), line,
                  fmt::format("world index {} out of order (expected {})", (*fields)[0], k - 1));
    }
    SuiteWorld world{*number,      (*fields)[1], (*fields)[2],
                     (*fields)[3], (*fields)[4], dir / (*fields)[5]};
    index.worlds.push_back(std::move(world));
  }
  if (index.worlds.empty()) throw Error(path.string(), 0, "the suite has no worlds");
  return index;
}

std::optional<Shard> ParseShard(std::string_view text) {
  const size_t slash = text.find('/');
  if (slash == std::string_view::npos) return std::nullopt;
  const auto i = ToInt(std::string(text.substr(0, slash)));
  const auto n = ToInt(std::string(text.substr(slash + 1)));
  if (!i || !n || *n < 1 || *n > kMaxShards || *i < 0 || *i >= *n) return std::nullopt;
  return Shard{*i, *n};
}

std::string WorldMetricsJsonName(const SuiteWorld& world) { return world.name + ".metrics.json"; }
std::string WorldMetricsCsvName(const SuiteWorld& world) { return world.name + ".metrics.csv"; }
std::string WorldErrorsName(const SuiteWorld& world) { return world.name + ".errors.csv"; }

std::vector<WorldResult> EvaluateSuite(const SuiteIndex& suite, const Shard& shard,
                                       const EvaluationOptions& options,
                                       const std::function<void(int, int)>& progress) {
  std::vector<const SuiteWorld*> mine;
  for (size_t k = static_cast<size_t>(shard.index); k < suite.worlds.size();
       k += static_cast<size_t>(shard.count)) {
    mine.push_back(&suite.worlds[k]);
  }
  // Worlds run side by side (each also parallel inside); results keep the
  // index order, so the output does not depend on which finished first.
  std::vector<WorldResult> results(mine.size());
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  tbb::parallel_for(size_t{0}, mine.size(), [&](size_t k) {
    results[k] = EvaluateWorld(*mine[k], options);
    const int finished = ++done;
    std::lock_guard<std::mutex> lock(progress_mutex);
    if (progress) progress(finished, static_cast<int>(mine.size()));
  });
  return results;
}

std::string WorldStatusCsv(const std::vector<WorldResult>& results) {
  std::string csv = "world,name,placement,motion,shape,status,message\n";
  for (const WorldResult& r : results) {
    csv += fmt::format("{},{},{},{},{},{},{}\n", r.world.index, r.world.name, r.world.placement,
                       r.world.motion, r.world.shape, r.ok ? "ok" : "failed", r.message);
  }
  return csv;
}

std::string ShardJson(const Shard& shard, uint64_t fingerprint, size_t worlds) {
  nlohmann::ordered_json j;
  j["schema"] = "rassl.suite-shard/1";
  j["shard"] = shard.index;
  j["of"] = shard.count;
  j["suite_fingerprint"] = fmt::format("{:016x}", fingerprint);
  j["worlds"] = worlds;
  return j.dump(2) + "\n";
}

ShardPart ReadShardPart(const std::filesystem::path& dir) {
  ShardPart part;
  // shard.json: which shard of which suite.
  const std::filesystem::path shard_path = dir / "shard.json";
  const std::string shard_text = ReadText(shard_path);
  try {
    const nlohmann::json j = nlohmann::json::parse(shard_text);
    if (j.at("schema").get<std::string>() != "rassl.suite-shard/1") {
      throw Error(shard_path.string(), 0, "not a suite shard (schema)");
    }
    part.shard = {j.at("shard").get<int64_t>(), j.at("of").get<int64_t>()};
    const std::string fingerprint = j.at("suite_fingerprint").get<std::string>();
    part.fingerprint = std::stoull(fingerprint, nullptr, 16);
  } catch (const nlohmann::json::exception& e) {
    throw Error(shard_path.string(), 0, std::string("malformed shard file: ") + e.what());
  } catch (const std::logic_error& e) {
    throw Error(shard_path.string(), 0, "malformed suite_fingerprint");
  }
  if (!(part.shard.count >= 1 && part.shard.index >= 0 && part.shard.index < part.shard.count)) {
    throw Error(shard_path.string(), 0, "shard index outside [0, of)");
  }

  // worlds.csv: every world of the shard, and each one's files.
  const std::filesystem::path worlds_path = dir / "worlds.csv";
  const std::vector<std::string> lines = Lines(ReadText(worlds_path));
  if (lines.empty() || lines[0] != "world,name,placement,motion,shape,status,message") {
    throw Error(worlds_path.string(), 1, "not a shard's worlds.csv");
  }
  for (size_t k = 1; k < lines.size(); ++k) {
    const long line = static_cast<long>(k + 1);
    const auto fields = Fields(lines[k], 6, true);
    const auto number = fields ? ToInt((*fields)[0]) : std::nullopt;
    if (!fields || !number) throw Error(worlds_path.string(), line, "malformed line");
    WorldResult r;
    r.world = {*number, (*fields)[1], (*fields)[2], (*fields)[3], (*fields)[4], {}};
    const std::string& status = (*fields)[5];
    if (status != "ok" && status != "failed") {
      throw Error(worlds_path.string(), line, "status must be ok or failed (" + status + ")");
    }
    r.ok = status == "ok";
    r.message = (*fields)[6];
    if (r.ok) {
      r.metrics_json = ReadText(dir / WorldMetricsJsonName(r.world));
      r.metrics_csv = ReadText(dir / WorldMetricsCsvName(r.world));
      r.errors_csv = ReadText(dir / WorldErrorsName(r.world));
    }
    part.results.push_back(std::move(r));
  }
  return part;
}

std::vector<WorldResult> MergeShards(const std::vector<ShardPart>& parts,
                                     const std::vector<std::string>& names) {
  RASSL_CHECK(!parts.empty() && parts.size() == names.size());
  // Each shard 0..N-1 of one suite, once.
  const int64_t count = parts.front().shard.count;
  std::vector<const ShardPart*> by_index(static_cast<size_t>(count), nullptr);
  for (size_t k = 0; k < parts.size(); ++k) {
    const ShardPart& part = parts[k];
    if (part.shard.count != count || part.fingerprint != parts.front().fingerprint) {
      throw Error(names[k] + "/shard.json", 0,
                  fmt::format("shard {}/{} of another suite or split than {} (shard {}/{})",
                              part.shard.index, part.shard.count, names.front(),
                              parts.front().shard.index, count));
    }
    if (by_index[static_cast<size_t>(part.shard.index)] != nullptr) {
      throw Error(names[k] + "/shard.json", 0,
                  fmt::format("shard {}/{} given twice", part.shard.index, count));
    }
    by_index[static_cast<size_t>(part.shard.index)] = &part;
  }
  for (int64_t i = 0; i < count; ++i) {
    if (by_index[static_cast<size_t>(i)] == nullptr) {
      throw Error(fmt::format("merge: shard {}/{} is missing", i, count));
    }
  }
  // Interleave back into index order: world k is in shard k mod N.
  std::vector<WorldResult> results;
  for (size_t position = 0;; ++position) {
    const ShardPart& part = *by_index[position % static_cast<size_t>(count)];
    const size_t within = position / static_cast<size_t>(count);
    if (within >= part.results.size()) break;
    if (part.results[within].world.index != static_cast<int64_t>(position)) {
      throw Error(names[position % static_cast<size_t>(count)] + "/worlds.csv", 0,
                  fmt::format("world {} where world {} belongs", part.results[within].world.index,
                              position));
    }
    results.push_back(part.results[within]);
  }
  size_t total = 0;
  for (const ShardPart& part : parts) total += part.results.size();
  if (results.size() != total) {
    throw Error(fmt::format("merge: the shards' world counts do not interleave ({} of {} worlds)",
                            results.size(), total));
  }
  return results;
}

}  // namespace rassl::tools
