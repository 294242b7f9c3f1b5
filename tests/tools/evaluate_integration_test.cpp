// `rassl evaluate` on the tiny scenario: every output is written and parses.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli_test_support.h"

namespace rassl {
namespace {

using testing::MakeTempDir;
using testing::ReadAll;
using testing::RunRassl;

TEST(Evaluate, TinyScenarioWritesEveryOutput) {
  const auto dir = MakeTempDir("evaluate");
  const std::string tiny = std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/tiny.toml";
  const auto result = RunRassl(
      "evaluate '" + tiny + "' --seeds 2 --orders 0,2 --out '" + (dir / "out").string() + "'", dir);
  ASSERT_EQ(result.status, 0) << result.err;

  // metrics.json: one row per window x order, with finite numbers.
  const auto metrics = nlohmann::json::parse(ReadAll(dir / "out" / "metrics.json"));
  EXPECT_EQ(metrics.at("schema"), "rassl.metrics/1");
  ASSERT_EQ(metrics.at("rows").size(), 2u);  // window "all" x orders {0, 2}
  for (const auto& row : metrics.at("rows")) {
    EXPECT_EQ(row.at("scenario"), "tiny");
    EXPECT_EQ(row.at("frames").get<int>(), 2 * 3);  // 2 seeds x 3 frames
    EXPECT_GE(row.at("error_mean").get<double>(), 0.0);
  }

  // metrics.csv and frames.csv: a header and rows with the header's width.
  for (const auto& [name, rows] : {std::pair{"metrics.csv", 2}, std::pair{"frames.csv", 12}}) {
    std::istringstream csv(ReadAll(dir / "out" / name));
    std::string header, line;
    ASSERT_TRUE(std::getline(csv, header)) << name;
    const auto columns = std::count(header.begin(), header.end(), ',');
    int count = 0;
    while (std::getline(csv, line)) {
      EXPECT_EQ(std::count(line.begin(), line.end(), ','), columns) << name << ": " << line;
      ++count;
    }
    EXPECT_EQ(count, rows) << name;
  }

  // Pictures: well-formed SVG documents.
  for (const char* name : {"error_time_tiny.svg", "top_view_tiny.svg", "error_vs_order_tiny.svg"}) {
    const std::string svg = ReadAll(dir / "out" / name);
    EXPECT_EQ(svg.rfind("<svg", 0), 0u) << name;
    EXPECT_NE(svg.find("</svg>"), std::string::npos) << name;
  }
  // The table is printed.
  EXPECT_NE(result.out.find("scenario"), std::string::npos) << result.out;
  std::filesystem::remove_all(dir);
}

TEST(Evaluate, BothFrontEndsScoreDirectionsAndPositions) {
  const auto dir = MakeTempDir("evaluate-audio");
  const std::string tiny = std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/tiny.toml";
  const auto result = RunRassl("evaluate '" + tiny + "' --seeds 1 --orders 0,2 --front-end both " +
                                   "--out '" + (dir / "out").string() + "'",
                               dir);
  ASSERT_EQ(result.status, 0) << result.err;
  const auto metrics = nlohmann::json::parse(ReadAll(dir / "out" / "metrics.json"));

  // Position rows for both chains, direction rows for both front ends.
  std::set<std::string> labels;
  for (const auto& row : metrics.at("rows")) labels.insert(row.at("scenario"));
  EXPECT_EQ(labels, (std::set<std::string>{"tiny", "tiny.audio"}));
  ASSERT_EQ(metrics.at("directions").size(), 2u);
  for (const auto& row : metrics.at("directions")) {
    EXPECT_EQ(row.at("frames").get<int>(), 3) << row;
    EXPECT_GT(row.at("directions").get<int>(), 0) << row;
    EXPECT_GE(row.at("error_mean_deg").get<double>(), 0.0) << row;
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "top_view_tiny.audio.svg"));
  EXPECT_NE(result.out.find("tiny.audio"), std::string::npos) << result.out;
  std::filesystem::remove_all(dir);
}

TEST(Evaluate, TheWindowModesWindowReachesTheFinder) {
  // --doa-window is `rassl doa --window`: the audio analysed from each
  // frame's start. The tiny scenario's claps start at random times in their
  // frames' first halves (random onsets), so 10 ms from a frame's start
  // hears less than its whole 0.25 s period.
  const auto dir = MakeTempDir("evaluate-doa-window");
  const std::string tiny = std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/tiny.toml";
  std::vector<int> directions;
  for (const std::string window : {"0.01", "0.25"}) {
    const auto out = dir / ("out" + window);
    const auto result =
        RunRassl("evaluate '" + tiny + "' --seeds 1 --orders 4 --front-end audio --doa-mode " +
                     "window --doa-window " + window + " --out '" + out.string() + "'",
                 dir);
    ASSERT_EQ(result.status, 0) << window << ": " << result.err;
    const auto metrics = nlohmann::json::parse(ReadAll(out / "metrics.json"));
    ASSERT_EQ(metrics.at("directions").size(), 1u) << window;
    directions.push_back(metrics.at("directions")[0].at("directions").get<int>());
  }
  EXPECT_LT(directions[0], directions[1]);
  EXPECT_GT(directions[1], 0);
  std::filesystem::remove_all(dir);
}

TEST(Evaluate, BadDirectionFinderOptionsAreUsageErrors) {
  // NaN passed CLI11's ranges: --doa-hop-ms nan aborted in the finder's
  // option check (status 134) before it was refused here.
  const auto dir = MakeTempDir("evaluate-bad-doa");
  const std::string tiny = std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/tiny.toml";
  for (const std::string option :
       {"--doa-hop-ms nan", "--doa-hop-ms inf", "--doa-hop-ms 1", "--doa-activity-rise-db nan",
        "--doa-activity-rise-db inf", "--doa-activity-rise-db -1", "--doa-activity-rise-db 201",
        "--doa-window nan", "--doa-window 0", "--doa-window -0.1", "--doa-window 11"}) {
    const auto result = RunRassl("evaluate '" + tiny + "' --front-end audio " + option +
                                     " --out '" + (dir / "out").string() + "'",
                                 dir);
    EXPECT_EQ(result.status, 2) << option << ": " << result.err;
    EXPECT_NE(result.err.find(option.substr(0, option.find(' '))), std::string::npos)
        << option << ": " << result.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out")) << option;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rassl
