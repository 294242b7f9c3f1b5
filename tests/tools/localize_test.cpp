// `rassl localize` end to end through its command (tools/localize_command.cpp):
// a box map and observations written to a temporary directory, the command
// parsed and run, the estimates read back.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "core/error.h"
#include "core/formats/estimate_io.h"
#include "core/formats/observation_io.h"
#include "core/formats/octomap_io.h"
#include "tests/core/localize/shoebox_paths.h"
#include "tools/command.h"

namespace rassl {
namespace {

namespace fs = std::filesystem;

const Eigen::Vector3d kRoom(7.0, 7.0, 3.0);
constexpr double kResolution = 0.1;  // m

VoxelMap BoxMap() { return testing::ShoeboxWallMap(kRoom, kResolution); }

// Signals from the closed-form image sources of order 0..2 (or none: silent).
Observation Frame(int64_t frame, double time, const Eigen::Vector3d& array,
                  const Eigen::Vector3d& source, bool silent) {
  Observation o;
  o.frame = frame;
  o.time = time;
  o.world_T_array.position = array;
  if (silent) return o;
  for (const auto& image : testing::ShoeboxImages(kRoom, source, 2)) {
    o.signals.push_back({(image.position - array).normalized(), 1.0, 1000.0});
  }
  return o;
}

class LocalizeCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rassl_localize_test_" + std::to_string(std::random_device{}()));
    fs::create_directories(dir_);
    WriteOccupancyMap(BoxMap(), dir_ / "map.bt");
  }
  void TearDown() override { fs::remove_all(dir_); }

  void WriteObservations(const std::vector<Observation>& frames, const std::string& name) {
    std::ofstream out(dir_ / name);
    for (const auto& o : frames) WriteObservationLine(out, o);
  }

  // Parses and runs `localize ARGS`; CLI11 usage errors propagate as CLI::ParseError.
  int Run(const std::string& args) {
    CLI::App app{"test"};
    app.require_subcommand(1, 1);
    tools::Command command = tools::AddLocalizeCommand(app);
    app.parse("localize --map " + (dir_ / "map.bt").string() + " " + args, false);
    return command.run();
  }

  fs::path dir_;
};

TEST_F(LocalizeCommand, WritesOneEstimatePerFrame) {
  const Eigen::Vector3d array(1.5, 2.0, 0.6), source(4.2, 5.1, 1.2);
  WriteObservations({Frame(0, 0.0, array, source, false), Frame(1, 0.1, array, source, true),
                     Frame(2, 0.2, array, source, false)},
                    "obs.jsonl");
  const fs::path out = dir_ / "est.jsonl";
  ASSERT_EQ(Run("--observations " + (dir_ / "obs.jsonl").string() + " --out " + out.string() +
                " --seed 3"),
            0);
  std::ifstream in(out);
  EstimateReader reader(in, out.string());
  const EstimateStatus expected[] = {EstimateStatus::kConverged, EstimateStatus::kTracking,
                                     EstimateStatus::kConverged};
  // The paper's sigma_c = 0.01 m^6 stops with a cloud of geometric std up to
  // 0.46 m; its mean was within 0.23 m of noise-free box sources in 20 trials.
  constexpr double kPaperCriterionTolerance = 0.4;  // m
  for (int f = 0; f < 3; ++f) {
    const auto e = reader.Next();
    ASSERT_TRUE(e) << "frame " << f;
    EXPECT_EQ(e->frame, f);
    EXPECT_EQ(e->status, expected[f]) << "frame " << f;
    ASSERT_TRUE(e->position);
    EXPECT_LT((*e->position - source).norm(), kPaperCriterionTolerance) << "frame " << f;
    EXPECT_GE(e->latency_ms, 0.0);
  }
  EXPECT_FALSE(reader.Next());
}

TEST_F(LocalizeCommand, BadObservationNamesFileAndLineAndWritesNothing) {
  const Eigen::Vector3d array(1.5, 2.0, 0.6), source(4.2, 5.1, 1.2);
  WriteObservations({Frame(0, 1.0, array, source, false), Frame(1, 0.5, array, source, false)},
                    "obs.jsonl");
  const fs::path out = dir_ / "est.jsonl";
  try {
    Run("--observations " + (dir_ / "obs.jsonl").string() + " --out " + out.string());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("obs.jsonl:2: time goes backwards"));
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(LocalizeCommand, CapSignalsPerFrameEndsTheRunAtOnceNamingTheLine) {
  // One frame of 1.4 million signals ran for more than 300 s (issue 11); a
  // frame over the cap now ends the run at its line, in well under a second
  // in a release build. The bound is loose so that it holds under the
  // sanitizers on a loaded machine (7.3 s seen there) and still tells a
  // bounded run from the old one.
  const Eigen::Vector3d array(1.5, 2.0, 0.6), source(4.2, 5.1, 1.2);
  Observation crowded = Frame(1, 0.1, array, source, false);
  while (crowded.signals.size() <= kMaxSignalsPerFrame) {
    crowded.signals.push_back(crowded.signals.front());
  }
  WriteObservations({Frame(0, 0.0, array, source, false), crowded}, "obs.jsonl");
  const fs::path out = dir_ / "est.jsonl";
  const auto start = std::chrono::steady_clock::now();
  try {
    Run("--observations " + (dir_ / "obs.jsonl").string() + " --out " + out.string());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("obs.jsonl:2: signals has 1025 entries, more than "
                                               "the 1024 a frame may have"));
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 60.0);
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(LocalizeCommand, ArrayOutsideTheMapNamesFileLineAndFrame) {
  WriteObservations({Frame(0, 0.0, {1.5, 2.0, 0.6}, {4.2, 5.1, 1.2}, false),
                     Frame(7, 0.1, {1.5, 9.0, 0.6}, {4.2, 5.1, 1.2}, false)},
                    "obs.jsonl");
  const fs::path out = dir_ / "est.jsonl";
  try {
    Run("--observations " + (dir_ / "obs.jsonl").string() + " --out " + out.string());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("obs.jsonl:2: frame 7: array position"));
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(LocalizeCommand, BadOptionValuesAreUsageErrors) {
  WriteObservations({Frame(0, 0.0, {1.5, 2.0, 0.6}, {4.2, 5.1, 1.2}, false)}, "obs.jsonl");
  const std::string io =
      "--observations " + (dir_ / "obs.jsonl").string() + " --out " + (dir_ / "e.jsonl").string();
  for (const std::string bad :
       {"--particles 0", "--sigma-c nan", "--absorption 1.5", "--max-order -1",
        "--near-field-radius -1", "--sigma-w-min 2", "--pool-frames 0", "--humidity 120",
        "--edge-branches -1", "--edge-branches 17", "--edge-branches 1.5",
        // A hostile sweep: these were taken as 2^64 - 1 or 0, or a map of
        // one voxel 1e308 m wide.
        "--seed -1", "--seed ''", "--seed 18446744073709551616", "--seed 1e23", "--resolution 100",
        "--resolution 1e308", "--resolution 0.0001", "--challenge-evidence -1",
        "--challenge-evidence 1001", "--challenge-evidence nan", "--challenge-drift -1",
        "--challenge-drift nan", "--challenge-drift 1e4"}) {
    EXPECT_THROW(Run(io + " " + bad), CLI::ParseError) << bad;
  }
  // A tiny positive value is positive (CLI11's own check called 1e-308 out of
  // a range of 300 digits).
  EXPECT_NO_THROW(Run(io + " --sigma-c 1e-300 --particles 50"));
  EXPECT_NO_THROW(Run(io + " --challenge-evidence 0 --challenge-drift 0 --particles 50"));
}

}  // namespace
}  // namespace rassl
