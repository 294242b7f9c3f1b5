// `rassl simulate` end to end: the files of interfaces.md, same seed same
// bytes, and bad input refused with status 1 and nothing written.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_test_support.h"
#include "core/formats/octomap_io.h"
#include "core/formats/truth_io.h"

namespace rassl {
namespace {

using testing::MakeTempDir;
using testing::ReadAll;
using testing::RunRassl;

const std::string kTiny = std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/tiny.toml";

TEST(Simulate, WritesEveryOutputInTheSpecifiedFormats) {
  const auto dir = MakeTempDir("simulate");
  const auto result =
      RunRassl("simulate '" + kTiny + "' --out '" + (dir / "out").string() + "'", dir);
  ASSERT_EQ(result.status, 0) << result.err;
  for (const char* name : {"observations.jsonl", "truth.jsonl", "map.bt", "tiny.toml"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "out" / name)) << name;
  }
  // Every observation line is a rassl.observation/1 object with unit directions.
  std::istringstream lines(ReadAll(dir / "out" / "observations.jsonl"));
  std::string line;
  int count = 0;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j.at("schema"), "rassl.observation/1");
    EXPECT_EQ(j.at("frame").get<int>(), count);
    for (const auto& signal : j.at("signals")) {
      const auto d = signal.at("direction");
      const double norm = std::hypot(d[0].get<double>(), d[1].get<double>(), d[2].get<double>());
      EXPECT_NEAR(norm, 1.0, 1e-9);
      EXPECT_GT(signal.at("energy").get<double>(), 0.0);
    }
    ++count;
  }
  EXPECT_GT(count, 0);
  // Truth parses with the strict reader and has paths; the map has voxels.
  const auto truth = ReadTruthFile(dir / "out" / "truth.jsonl");
  ASSERT_EQ(static_cast<int>(truth.size()), count);
  EXPECT_FALSE(truth.front().paths.empty());
  EXPECT_GT(ReadOccupancyMap(dir / "out" / "map.bt").size(), 1000u);
  std::filesystem::remove_all(dir);
}

TEST(Simulate, SameSeedGivesSameBytes) {
  const auto dir = MakeTempDir("simulate-determinism");
  for (const char* run : {"a", "b"}) {
    const auto result =
        RunRassl("simulate '" + kTiny + "' --seed 42 --out '" + (dir / run).string() + "'", dir);
    ASSERT_EQ(result.status, 0) << result.err;
  }
  for (const char* name : {"observations.jsonl", "truth.jsonl", "map.bt"}) {
    EXPECT_EQ(ReadAll(dir / "a" / name), ReadAll(dir / "b" / name)) << name;
  }
  const auto other =
      RunRassl("simulate '" + kTiny + "' --seed 43 --out '" + (dir / "c").string() + "'", dir);
  ASSERT_EQ(other.status, 0) << other.err;
  EXPECT_NE(ReadAll(dir / "a" / "observations.jsonl"), ReadAll(dir / "c" / "observations.jsonl"));
  std::filesystem::remove_all(dir);
}

TEST(Simulate, BadScenarioIsRefusedWithStatusOneAndNoOutput) {
  const auto dir = MakeTempDir("simulate-bad");
  {
    std::ofstream bad(dir / "bad.toml");
    bad << "mesh = \"nowhere.obj\"\nunknown_key = 3\n";
  }
  const auto result = RunRassl(
      "simulate '" + (dir / "bad.toml").string() + "' --out '" + (dir / "out").string() + "'", dir);
  EXPECT_EQ(result.status, 1);
  EXPECT_NE(result.err.find("rassl: error: "), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("bad.toml"), std::string::npos) << result.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "observations.jsonl"));
  std::filesystem::remove_all(dir);
}

TEST(Simulate, AScenarioNamedLikeAnOutputIsRefused) {
  // Found by a hostile sweep: a valid scenario named map.bt had its copy
  // written over the map, status 0.
  const auto dir = MakeTempDir("simulate-name");
  std::string text = ReadAll(kTiny);
  const std::string mesh = "mesh = \"classroom.obj\"";
  ASSERT_NE(text.find(mesh), std::string::npos);
  text.replace(text.find(mesh), mesh.size(),
               "mesh = \"" + std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/classroom.obj\"");
  for (const std::string name : {"map.bt", "observations.jsonl", "truth.jsonl"}) {
    std::ofstream(dir / name) << text;
    const auto result = RunRassl(
        "simulate '" + (dir / name).string() + "' --out '" + (dir / "out").string() + "'", dir);
    EXPECT_EQ(result.status, 1) << name << ": " << result.err;
    EXPECT_NE(result.err.find("is named like one of simulate's outputs (" + name + ")"),
              std::string::npos)
        << result.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out"));
  }
  std::filesystem::remove_all(dir);
}

TEST(Simulate, MissingArgumentsAreUsageErrors) {
  const auto dir = MakeTempDir("simulate-usage");
  EXPECT_EQ(RunRassl("simulate", dir).status, 2);
  EXPECT_EQ(RunRassl("simulate '" + kTiny + "'", dir).status, 2);  // no --out
  // An empty --out was a run-time error, "cannot make absolute path" (a
  // hostile sweep); every command's outputs are checked the same way (the
  // inputs exist, for the commands that check that first).
  for (const char* name : {"m.bt", "o.jsonl", "m.obj", "r.wav", "a.json", "s.json", "s.toml"}) {
    std::ofstream(dir / name) << "";
  }
  const auto at = [&](const char* name) { return "'" + (dir / name).string() + "'"; };
  for (const std::string& command : std::vector<std::string>{
           "simulate '" + kTiny + "' --out ''",
           "localize --map " + at("m.bt") + " --observations " + at("o.jsonl") + " --out ''",
           "voxelize " + at("m.obj") + " --resolution 0.1 --out ''",
           "doa " + at("r.wav") + " --array " + at("a.json") + " --out ''",
           "odas-config " + at("a.json") + " --out ''",
           "odas-config " + at("a.json") + " --out " + at("x.cfg") + " --ssl-out ''",
           "import-odas " + at("s.json") + " --position 0 0 0 --out ''",
           "generate " + at("s.toml") + " --out ''", "evaluate '" + kTiny + "' --out ''"}) {
    const auto result = RunRassl(command, dir);
    EXPECT_EQ(result.status, 2) << command << ": " << result.err;
    EXPECT_NE(result.err.find("an empty path names no file"), std::string::npos)
        << command << ": " << result.err;
  }
  EXPECT_EQ(RunRassl("no-such-command", dir).status, 2);
  EXPECT_EQ(RunRassl("--help", dir).status, 0);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rassl
