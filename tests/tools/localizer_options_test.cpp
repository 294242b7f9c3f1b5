// The localizer's command-line options (tools/localizer_options.h): what the
// spellings turn into once parsed, where one option sets two parameters.
#include "tools/localizer_options.h"

#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace rassl::tools {
namespace {

LocalizerCliOptions Parse(std::vector<std::string> args) {
  CLI::App app("test");
  LocalizerCliOptions cli;
  AddLocalizerOptions(&app, cli);
  args.insert(args.begin(), "test");
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  app.parse(static_cast<int>(argv.size()), argv.data());
  FinishLocalizerOptions("test", cli);
  return cli;
}

TEST(LocalizerOptions, DirectionStdSetsTheConeAndTheEdgesARayMayHavePassed) {
  const LocalizerCliOptions defaults = Parse({});
  EXPECT_EQ(defaults.options.tracer.max_edge_branches, 3);
  EXPECT_EQ(defaults.options.tracer.edge_angle_deg, defaults.options.filter.direction_std_deg);

  const LocalizerCliOptions wide = Parse({"--direction-std", "5", "--edge-branches", "0"});
  EXPECT_EQ(wide.options.filter.direction_std_deg, 5.0);
  EXPECT_EQ(wide.options.tracer.edge_angle_deg, 5.0);
  EXPECT_EQ(wide.options.tracer.max_edge_branches, 0);

  // The cone may be wider than any tilt the edge test tries.
  const LocalizerCliOptions widest = Parse({"--direction-std", "45"});
  EXPECT_EQ(widest.options.filter.direction_std_deg, 45.0);
  EXPECT_EQ(widest.options.tracer.edge_angle_deg, InverseTracerOptions::kMaxEdgeAngleDeg);
  EXPECT_EQ(Parse({"--direction-std", "0"}).options.tracer.edge_angle_deg, 0.0);
}

TEST(LocalizerOptions, ElevationStdSetsTheConeInTheVerticalAndRefusesBadValues) {
  EXPECT_EQ(Parse({}).options.filter.elevation_std_deg, ParticleFilterOptions{}.elevation_std_deg);
  EXPECT_EQ(Parse({"--elevation-std", "0"}).options.filter.elevation_std_deg, 0.0);
  EXPECT_EQ(Parse({"--elevation-std", "7.5"}).options.filter.elevation_std_deg, 7.5);
  // It leaves the edge test's tilt to --direction-std.
  EXPECT_EQ(Parse({"--elevation-std", "7.5"}).options.tracer.edge_angle_deg,
            ParticleFilterOptions{}.direction_std_deg);
  for (const char* bad : {"-1", "90.5", "nan", "inf", "five"}) {
    EXPECT_THROW(Parse({"--elevation-std", bad}), CLI::ParseError) << bad;
  }
}

}  // namespace
}  // namespace rassl::tools
