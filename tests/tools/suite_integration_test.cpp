// `rassl generate` and `rassl evaluate --suite / --shard / --merge` as a user
// runs them: generation is the same bytes twice; merged shards are the same
// bytes as the unsharded run; a failing world is named and the others
// finish; bad suite files and bad usage get their exit statuses.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "tests/tools/cli_test_support.h"

namespace rassl::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A suite small enough for a test: five worlds (an odd count, so shards
// differ in size), 0.5 s runs (2 frames) at order 2.
const char* const kTinySuite =
    "seed = 11\n"
    "worlds = 5\n"
    "duration = 0.5\n"
    "frame_rate = 4.0\n"
    "max_order = 2\n"
    "[rooms]\n"
    "size = [5.0, 8.0]\n"
    "height = [2.6, 3.0]\n";

void ExpectSameFiles(const fs::path& a, const fs::path& b) {
  const auto fa = FilesUnder(a);
  const auto fb = FilesUnder(b);
  ASSERT_FALSE(fa.empty());
  std::vector<std::string> na, nb;
  for (const auto& [name, bytes] : fa) na.push_back(name);
  for (const auto& [name, bytes] : fb) nb.push_back(name);
  ASSERT_EQ(na, nb);
  for (const auto& [name, bytes] : fa) EXPECT_EQ(bytes, fb.at(name)) << name << " differs";
}

class Suite : public ::testing::Test {
 protected:
  // One generated tiny suite for every test of the fixture.
  static void SetUpTestSuite() {
    scratch_ = new fs::path(MakeTempDir("suite"));
    std::ofstream(*scratch_ / "tiny.toml") << kTinySuite;
    const RunResult r = RunRassl("generate '" + (*scratch_ / "tiny.toml").string() + "' --out '" +
                                     (*scratch_ / "tiny").string() + "'",
                                 *scratch_);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*scratch_);
    delete scratch_;
  }
  static fs::path Dir(const std::string& name) { return *scratch_ / name; }
  static RunResult Rassl(const std::string& arguments) { return RunRassl(arguments, *scratch_); }

  static fs::path* scratch_;
};
fs::path* Suite::scratch_ = nullptr;

TEST_F(Suite, GeneratingTheSmokeSuiteTwiceGivesTheSameBytes) {
  const std::string smoke = std::string(RASSL_SOURCE_DIR) + "/scenes/suites/smoke.toml";
  ASSERT_EQ(Rassl("generate '" + smoke + "' --out '" + Dir("smoke_a").string() + "'").status, 0);
  ASSERT_EQ(Rassl("generate '" + smoke + "' --out '" + Dir("smoke_b").string() + "'").status, 0);
  ExpectSameFiles(Dir("smoke_a"), Dir("smoke_b"));
  // Nine worlds, each a scenario, a mesh and its materials.
  EXPECT_EQ(FilesUnder(Dir("smoke_a")).count("world-0008/world-0008.toml"), 1u);
  EXPECT_EQ(FilesUnder(Dir("smoke_a")).count("world-0008/room.obj"), 1u);
  EXPECT_EQ(FilesUnder(Dir("smoke_a")).count("world-0008/room.mtl"), 1u);
}

TEST_F(Suite, MergedShardsAreTheUnshardedResultByteForByte) {
  const std::string suite = "'" + Dir("tiny").string() + "'";
  const RunResult full =
      Rassl("evaluate --suite " + suite + " --out '" + Dir("full").string() + "'");
  ASSERT_EQ(full.status, 0) << full.err;
  EXPECT_THAT(full.out, HasSubstr("line_of_sight"));
  for (int i = 0; i < 3; ++i) {
    const RunResult part = Rassl("evaluate --suite " + suite + " --shard " + std::to_string(i) +
                                 "/3 --out '" + Dir("part" + std::to_string(i)).string() + "'");
    ASSERT_EQ(part.status, 0) << part.err;
  }
  // The parts in any order.
  const RunResult merged =
      Rassl("evaluate --merge '" + Dir("part2").string() + "' '" + Dir("part0").string() + "' '" +
            Dir("part1").string() + "' --out '" + Dir("merged").string() + "'");
  ASSERT_EQ(merged.status, 0) << merged.err;
  ExpectSameFiles(Dir("full"), Dir("merged"));
  EXPECT_EQ(FilesUnder(Dir("full")).count("categories.csv"), 1u);
  EXPECT_EQ(FilesUnder(Dir("full")).count("cdf_all_all.svg"), 1u);
  EXPECT_EQ(FilesUnder(Dir("full")).count("world-0004.metrics.json"), 1u);

  // A missing shard or one given twice is refused, naming it.
  const RunResult missing = Rassl("evaluate --merge '" + Dir("part0").string() + "' '" +
                                  Dir("part1").string() + "' --out '" + Dir("m2").string() + "'");
  EXPECT_EQ(missing.status, 1);
  EXPECT_THAT(missing.err, HasSubstr("shard 2/3 is missing"));
  const RunResult twice =
      Rassl("evaluate --merge '" + Dir("part0").string() + "' '" + Dir("part0").string() + "' '" +
            Dir("part1").string() + "' --out '" + Dir("m3").string() + "'");
  EXPECT_EQ(twice.status, 1);
  EXPECT_THAT(twice.err, HasSubstr("given twice"));
}

TEST_F(Suite, AFailingWorldIsNamedAndTheOthersFinish) {
  // A copy of the suite with world 1's scenario broken.
  fs::copy(Dir("tiny"), Dir("broken"), fs::copy_options::recursive);
  std::ofstream(Dir("broken") / "world-0001" / "world-0001.toml", std::ios::app) << "bogus = 1\n";
  const RunResult r = Rassl("evaluate --suite '" + Dir("broken").string() + "' --out '" +
                            Dir("broken_out").string() + "'");
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.err, HasSubstr("world-0001"));
  EXPECT_THAT(r.err, HasSubstr("bogus: unknown key"));
  const auto files = FilesUnder(Dir("broken_out"));
  EXPECT_THAT(files.at("worlds.csv"), HasSubstr("1,world-0001,"));
  EXPECT_THAT(files.at("worlds.csv"), HasSubstr(",failed,"));
  EXPECT_EQ(files.count("world-0001.metrics.json"), 0u);
  for (const char* other : {"world-0000", "world-0002", "world-0003", "world-0004"}) {
    EXPECT_EQ(files.count(std::string(other) + ".metrics.json"), 1u) << other;
  }
}

TEST_F(Suite, RenderedWorldsAreTheSameBytesTwiceAndAsSimulate) {
  std::ofstream(Dir("audio.toml")) << "seed = 3\nworlds = 1\nduration = 0.5\nframe_rate = 4.0\n"
                                      "max_order = 1\naudio = true\nplacements = [\"occluded\"]\n";
  for (const char* out : {"render_a", "render_b"}) {
    const RunResult r = Rassl("generate '" + Dir("audio.toml").string() + "' --render --out '" +
                              Dir(out).string() + "'");
    ASSERT_EQ(r.status, 0) << r.err;
  }
  ExpectSameFiles(Dir("render_a"), Dir("render_b"));
  // What `rassl simulate` writes for the world's scenario at its seed.
  const fs::path world = Dir("render_a") / "world-0000";
  const RunResult sim = Rassl("simulate '" + (world / "world-0000.toml").string() + "' --out '" +
                              Dir("simulated").string() + "'");
  ASSERT_EQ(sim.status, 0) << sim.err;
  for (const char* name :
       {"observations.jsonl", "truth.jsonl", "map.bt", "recording.wav", "array.json"}) {
    ASSERT_TRUE(fs::exists(world / name)) << name;
    EXPECT_EQ(ReadAll(world / name), ReadAll(Dir("simulated") / name)) << name;
  }
}

TEST_F(Suite, BadSuiteFilesAndUsageAreRefused) {
  std::ofstream(Dir("bad.toml")) << "seed = 1\nworlds = 3\n[rooms]\nshapes = [\"dome\"]\n";
  const RunResult bad =
      Rassl("generate '" + Dir("bad.toml").string() + "' --out '" + Dir("bad").string() + "'");
  EXPECT_EQ(bad.status, 1);
  EXPECT_THAT(bad.err, HasSubstr("bad.toml:4:"));
  EXPECT_THAT(bad.err, HasSubstr("rooms.shapes[0]"));
  EXPECT_FALSE(fs::exists(Dir("bad") / "worlds.csv"));

  // A suite whose ranges leave no room: refused naming the world, no index.
  std::ofstream(Dir("cramped.toml"))
      << "seed = 1\nworlds = 1\nplacements = [\"around_corner\"]\nmotions = [\"moving\"]\n"
         "[rooms]\nshapes = [\"l\"]\nsize = [3.0, 3.0]\n"
         "[obstacles]\nfurniture = [12, 12]\npillars = [12, 12]\npartitions = [12, 12]\n";
  const RunResult cramped = Rassl("generate '" + Dir("cramped.toml").string() + "' --out '" +
                                  Dir("cramped").string() + "'");
  EXPECT_EQ(cramped.status, 1);
  EXPECT_THAT(cramped.err, HasSubstr("cramped.toml: world 0: no around_corner / moving world"));
  EXPECT_FALSE(fs::exists(Dir("cramped") / "worlds.csv"));

  const std::string suite = "'" + Dir("tiny").string() + "'";
  EXPECT_EQ(Rassl("evaluate --suite " + suite + " --shard 3/3 --out x").status, 2);
  EXPECT_EQ(Rassl("evaluate --suite " + suite + " --shard one --out x").status, 2);
  EXPECT_EQ(Rassl("evaluate --shard 0/2 --out x").status, 2);
  EXPECT_EQ(Rassl("evaluate --suite " + suite + " --front-end both --out x").status, 2);
  EXPECT_EQ(Rassl("evaluate --suite " + suite + " --merge " + suite + " --out x").status, 2);
  // An --out that is one of the inputs is refused before any work.
  const RunResult into_suite = Rassl("evaluate --suite " + suite + " --out " + suite);
  EXPECT_EQ(into_suite.status, 1);
  EXPECT_THAT(into_suite.err, HasSubstr("worlds.csv"));
  const RunResult no_suite = Rassl("evaluate --suite '" + Dir("nowhere").string() + "' --out x");
  EXPECT_EQ(no_suite.status, 1);
  EXPECT_THAT(no_suite.err, HasSubstr("worlds.csv"));
}

}  // namespace
}  // namespace rassl::testing
