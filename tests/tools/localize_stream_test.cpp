// `rassl localize --observations - --out -` as a live stream (shared/spec/
// interfaces.md, "Streams"): a writer sends one frame at a time and must read
// that frame's estimate before it sends the next; a malformed line ends the
// run with status 1 naming stdin and the line, every estimate before it whole.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/formats/estimate_io.h"
#include "core/formats/observation_io.h"
#include "core/formats/octomap_io.h"
#include "tests/core/localize/shoebox_paths.h"
#include "tests/tools/cli_test_support.h"
#include "tests/tools/live_process.h"

namespace rassl {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const Eigen::Vector3d kRoom(7.0, 7.0, 3.0);
const Eigen::Vector3d kArray(2.0, 3.0, 1.2);
const Eigen::Vector3d kSource(5.0, 4.5, 1.5);

// One frame's line: the directions of the closed-form image sources of
// order <= 1, or no signal.
// An estimate line as the reader reads it (throws on a malformed one).
Estimate ParseEstimate(const std::string& line) {
  std::istringstream in(line + "\n");
  EstimateReader reader(in, "stdout");
  const auto estimate = reader.Next();
  if (!estimate) throw std::runtime_error("no estimate in: " + line);
  return *estimate;
}

std::string FrameLine(int64_t frame, bool silent) {
  Observation o;
  o.frame = frame;
  o.time = 0.25 * static_cast<double>(frame);
  o.world_T_array.position = kArray;
  if (!silent) {
    for (const auto& image : testing::ShoeboxImages(kRoom, kSource, 1)) {
      // Energies of spherical spreading, as a front end would measure them
      // (the energies' consistency term reads them).
      const double r2 = (image.position - kArray).squaredNorm();
      o.signals.push_back({(image.position - kArray).normalized(), 1.0 / r2, 1000.0});
    }
  }
  std::ostringstream line;
  WriteObservationLine(line, o);
  return line.str();
}

class LocalizeStream : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("localize-stream");
    WriteOccupancyMap(testing::ShoeboxWallMap(kRoom, 0.1), dir_ / "map.bt");
  }
  void TearDown() override { fs::remove_all(dir_); }

  testing::LiveProcess Start() {
    return testing::LiveProcess(RASSL_BINARY,
                                {"localize", "--map", (dir_ / "map.bt").string(), "--observations",
                                 "-", "--out", "-", "--seed", "3"},
                                (dir_ / "stderr.txt").string());
  }

  fs::path dir_;
};

TEST_F(LocalizeStream, EachEstimateComesOutBeforeTheNextFrameGoesIn) {
  testing::LiveProcess rassl = Start();
  ASSERT_TRUE(rassl.started());
  const std::vector<bool> silent = {false, false, true, false, true, false};
  for (size_t k = 0; k < silent.size(); ++k) {
    ASSERT_TRUE(rassl.Write(FrameLine(static_cast<int64_t>(k), silent[k])));
    // The program still has its input open: the estimate must come now.
    const auto line = rassl.ReadLine(30s);
    ASSERT_TRUE(line.has_value()) << "no estimate for frame " << k << " before the next frame";
    const Estimate estimate = ParseEstimate(*line);
    EXPECT_EQ(estimate.frame, static_cast<int64_t>(k));
    if (k == 0) {
      ASSERT_EQ(estimate.status, EstimateStatus::kConverged);
      // The default convergence (GV < 0.01 m^6, a cloud of about 0.46 m
      // per axis) stops 0.50-0.59 m from it on seeds 1-5 (0.13-0.17 m at
      // --sigma-c 1e-4): a fix near the source, not the filter's precision.
      EXPECT_LT((*estimate.position - kSource).norm(), 0.8);
    }
  }
  EXPECT_EQ(rassl.Wait(30s), 0);
  // The summary goes to standard error, so standard output holds estimates only.
  EXPECT_NE(testing::ReadAll(dir_ / "stderr.txt").find("6 frames"), std::string::npos);
  EXPECT_FALSE(rassl.ReadLine(1s).has_value());
}

TEST_F(LocalizeStream, AMalformedLineEndsTheRunNamingStdinAndTheLine) {
  testing::LiveProcess rassl = Start();
  ASSERT_TRUE(rassl.started());
  ASSERT_TRUE(rassl.Write(FrameLine(0, false)));
  const auto first = rassl.ReadLine(30s);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(ParseEstimate(*first).frame, 0);
  ASSERT_TRUE(rassl.Write("{\"schema\": \"rassl.observation/1\", \"frame\": 1}\n"));
  EXPECT_EQ(rassl.Wait(30s), 1);
  EXPECT_FALSE(rassl.ReadLine(1s).has_value());
  const std::string err = testing::ReadAll(dir_ / "stderr.txt");
  EXPECT_NE(err.find("stdin:2:"), std::string::npos) << err;
}

TEST_F(LocalizeStream, AFileOutputFromAStreamIsWrittenWholeAtTheEnd) {
  const fs::path out = dir_ / "estimates.jsonl";
  testing::LiveProcess rassl(RASSL_BINARY,
                             {"localize", "--map", (dir_ / "map.bt").string(), "--observations",
                              "-", "--out", out.string()},
                             (dir_ / "stderr.txt").string());
  ASSERT_TRUE(rassl.started());
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(rassl.Write(FrameLine(k, false)));
  EXPECT_EQ(rassl.Wait(60s), 0);
  std::istringstream lines(testing::ReadAll(out));
  EstimateReader reader(lines, out.string());
  int count = 0;
  while (const auto estimate = reader.Next()) EXPECT_EQ(estimate->frame, count++);
  EXPECT_EQ(count, 3);
  // With a file as the output, the summary goes to standard output.
  const auto summary = rassl.ReadLine(1s);
  ASSERT_TRUE(summary.has_value());
  EXPECT_NE(summary->find("3 frames"), std::string::npos) << *summary;
}

}  // namespace
}  // namespace rassl
