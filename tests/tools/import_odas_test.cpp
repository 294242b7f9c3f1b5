// `rassl import-odas` and `rassl odas-config` end to end through the real
// program, and the live pipeline of issue 14:
//   ODAS's SSL stream | rassl import-odas - | rassl localize --observations - --out -
// fed one hop at a time, each estimate read before the next frame is sent.
//
// tests/tools/fixtures/odas_ssl_classroom.json is real ODAS output: the first
// 2 s (250 hops) of what odaslive (introlab/odas at bcb8454, built from
// source) printed for the stationary classroom's recording (rassl simulate,
// seed 1) with the configuration `rassl odas-config` wrote for its array.
// The array is at (2, 2, 0.6) and the source at (4.5, 5, 1.2).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/formats/estimate_io.h"
#include "core/formats/microphone_array.h"
#include "core/formats/observation_io.h"
#include "core/formats/octomap_io.h"
#include "tests/core/localize/shoebox_paths.h"
#include "tests/tools/cli_test_support.h"
#include "tests/tools/live_process.h"

namespace rassl {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using ::testing::HasSubstr;
using ::testing::Not;

const fs::path kFixture =
    fs::path(RASSL_SOURCE_DIR) / "tests/tools/fixtures/odas_ssl_classroom.json";

std::vector<Observation> ReadObservations(const std::string& text) {
  std::istringstream in(text);
  ObservationReader reader(in, "out");
  std::vector<Observation> all;
  while (auto o = reader.Next()) all.push_back(*o);
  return all;
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

class ImportOdas : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("import-odas"); }
  void TearDown() override { fs::remove_all(dir_); }
  testing::RunResult Run(const std::string& arguments) {
    return testing::RunRassl(arguments, dir_);
  }
  fs::path dir_;
};

TEST_F(ImportOdas, RealOdasOutputBecomesFramesWithTheDirectSoundFirst) {
  const fs::path out = dir_ / "obs.jsonl";
  const auto r = Run("import-odas '" + kFixture.string() + "' --position 2 2 0.6 --out '" +
                     out.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  // Hop 250's centre is at 2.0 s: frames 0..7 are whole, frame 8 holds one hop.
  EXPECT_THAT(r.out, HasSubstr("250 hops, 9 frames"));
  const std::vector<Observation> frames = ReadObservations(testing::ReadAll(out));
  ASSERT_EQ(frames.size(), 9u);
  const Eigen::Vector3d direct = Eigen::Vector3d(2.5, 3.0, 0.6).normalized();
  for (size_t f = 0; f < 8; ++f) {
    EXPECT_EQ(frames[f].frame, static_cast<int64_t>(f));
    EXPECT_DOUBLE_EQ(frames[f].time, 0.25 * static_cast<double>(f));
    ASSERT_FALSE(frames[f].signals.empty()) << f;
    EXPECT_LE(frames[f].signals.size(), 4u);
    // ODAS's strongest direction is the direct sound, within its grid's resolution.
    EXPECT_LT(AngleDeg(frames[f].signals[0].direction_array, direct), 5.0) << f;
    for (const Signal& s : frames[f].signals) {
      EXPECT_GE(s.energy, 0.1);  // the default --min-energy
      EXPECT_DOUBLE_EQ(s.frequency, 3150.0);
    }
  }
}

TEST_F(ImportOdas, SstTracksWithActivityAreRead) {
  std::ofstream(dir_ / "sst.json")
      << "{\n    \"timeStamp\": 1,\n    \"src\": [\n"
         "        { \"id\": 1, \"tag\": \"dynamic\", \"x\": 0.633, \"y\": 0.759, \"z\": 0.152, "
         "\"activity\": 0.913 },\n"
         "        { \"id\": 0, \"tag\": \"\", \"x\": 0.000, \"y\": 0.000, \"z\": 0.000, "
         "\"activity\": 0.000 }\n    ]\n}\n";
  const auto r =
      Run("import-odas '" + (dir_ / "sst.json").string() + "' --tracks --position 2 2 0.6 --out -");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<Observation> frames = ReadObservations(r.out);
  ASSERT_EQ(frames.size(), 1u);
  ASSERT_EQ(frames[0].signals.size(), 1u);
  EXPECT_DOUBLE_EQ(frames[0].signals[0].energy, 0.913);
}

TEST_F(ImportOdas, PosesComeFromATrackAtEachFramesTime) {
  std::ofstream(dir_ / "poses.jsonl")
      << "{\"time\": 0.0, \"array\": {\"position\": [0, 0, 1], \"orientation\": [1, 0, 0, 0]}}\n"
         "{\"time\": 2.0, \"array\": {\"position\": [2, 0, 1], \"orientation\": [1, 0, 0, 0]}}\n";
  const auto r = Run("import-odas '" + kFixture.string() + "' --poses '" +
                     (dir_ / "poses.jsonl").string() + "' --out -");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<Observation> frames = ReadObservations(r.out);
  ASSERT_EQ(frames.size(), 9u);
  EXPECT_NEAR(frames[3].world_T_array.position.x(), 0.75, 1e-12);  // t = 0.75 s
  EXPECT_THAT(r.err, Not(HasSubstr("note")));
}

TEST_F(ImportOdas, SaysWhichFramesLieOutsideThePoses) {
  // A track that ends at 1 s: the 4 frames after it (1.25 .. 2 s) hold its
  // last pose, and import-odas says so.
  std::ofstream(dir_ / "short.jsonl")
      << "{\"time\": 0.0, \"array\": {\"position\": [0, 0, 1], \"orientation\": [1, 0, 0, 0]}}\n"
         "{\"time\": 1.0, \"array\": {\"position\": [1, 0, 1], \"orientation\": [1, 0, 0, 0]}}\n";
  const auto r = Run("import-odas '" + kFixture.string() + "' --poses '" +
                     (dir_ / "short.jsonl").string() + "' --out -");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("import-odas: note: " + (dir_ / "short.jsonl").string() +
                               " has poses from 0 to 1 s; 4 of the 9 frames lie outside that (0 "
                               "before, 4 after) and take the nearest pose"));
  const std::vector<Observation> frames = ReadObservations(r.out);
  ASSERT_EQ(frames.size(), 9u);
  for (size_t k = 5; k < frames.size(); ++k) {
    EXPECT_EQ(frames[k].world_T_array.position.x(), 1.0) << k;
  }
}

TEST_F(ImportOdas, BadInputAndUsageAreRefused) {
  std::ofstream(dir_ / "bad.json") << "{\n  \"timeStamp\": 1,\n  \"src\": [ { \"x\": 1 } ]\n}\n";
  auto r = Run("import-odas '" + (dir_ / "bad.json").string() + "' --position 0 0 0 --out -");
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.err, HasSubstr("bad.json:1: src[0].y is missing"));
  r = Run("import-odas '" + kFixture.string() + "' --out -");  // no pose
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--poses or --position"));
  r = Run("import-odas '" + kFixture.string() + "' --position 0 0 0 --min-energy 0 --out -");
  EXPECT_EQ(r.status, 2);
  r = Run("import-odas '" + kFixture.string() +
          "' --position 0 0 0 --hop 256 --frame-size 128 --out -");
  EXPECT_EQ(r.status, 2);
  r = Run("import-odas '" + kFixture.string() + "' --position 0 0 0 --rotation 0 0 0 0 --out -");
  EXPECT_EQ(r.status, 1);
  // The output may not be the input.
  fs::copy_file(kFixture, dir_ / "ssl.json");
  r = Run("import-odas '" + (dir_ / "ssl.json").string() + "' --position 0 0 0 --out '" +
          (dir_ / "ssl.json").string() + "'");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(testing::ReadAll(dir_ / "ssl.json"), testing::ReadAll(kFixture));
}

TEST_F(ImportOdas, OdasConfigIsWrittenForAnArrayFile) {
  {
    std::ofstream out(dir_ / "array.json");
    WriteMicrophoneArray(out, CubeArray());
  }
  auto r = Run("odas-config '" + (dir_ / "array.json").string() + "' --out '" +
               (dir_ / "odas.cfg").string() + "' --ssl-port 9001");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string cfg = testing::ReadAll(dir_ / "odas.cfg");
  EXPECT_THAT(cfg, HasSubstr("nChannels = 8;"));
  EXPECT_THAT(cfg, HasSubstr("type = \"socket\"; ip = \"127.0.0.1\"; port = 9001;"));
  r = Run("odas-config '" + (dir_ / "array.json").string() + "' --out x.cfg --bits 12");
  EXPECT_EQ(r.status, 2);
  r = Run("odas-config '" + (dir_ / "array.json").string() + "' --out '" +
          (dir_ / "array.json").string() + "'");
  EXPECT_EQ(r.status, 1);
  // Found by a hostile sweep: files ODAS would write over the array file, the
  // configuration or each other; a speed of 1e-300 m/s; a fractional rate
  // rounded into fS.
  const std::string array = "'" + (dir_ / "array.json").string() + "'";
  const std::string cfg_path = "'" + (dir_ / "odas.cfg").string() + "'";
  for (const auto& [extra, message] : std::vector<std::pair<std::string, std::string>>{
           {"--ssl-out " + array, "--ssl-out: names the array file"},
           {"--sst-out " + cfg_path, "--sst-out: names the configuration"},
           {"--ssl-out same.json --sst-out same.json", "names the same file as --ssl-out"}}) {
    r = Run("odas-config " + array + " --out " + cfg_path + " " + extra);
    EXPECT_EQ(r.status, 1) << extra;
    EXPECT_THAT(r.err, HasSubstr(message)) << extra;
  }
  r = Run("odas-config " + array + " --out " + cfg_path + " --speed-of-sound 1e-300");
  EXPECT_EQ(r.status, 2) << r.err;
  MicrophoneArray fractional = CubeArray();
  fractional.sample_rate = 16000.5;
  {
    std::ofstream out(dir_ / "fractional.json");
    WriteMicrophoneArray(out, fractional);
  }
  r = Run("odas-config '" + (dir_ / "fractional.json").string() + "' --out " + cfg_path);
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.err, HasSubstr("sample rate 16000.5 Hz is not a whole number"));
}

// One SSL hop as odaslive prints it: one source, the rest silent slots.
std::string Hop(uint64_t stamp, const Eigen::Vector3d& d, double energy) {
  char line[200];
  std::snprintf(line, sizeof line,
                "        { \"x\": %1.3f, \"y\": %1.3f, \"z\": %1.3f, \"E\": %1.3f },\n", d.x(),
                d.y(), d.z(), energy);
  return "{\n    \"timeStamp\": " + std::to_string(stamp) + ",\n    \"src\": [\n" + line +
         "        { \"x\": 0.000, \"y\": 0.000, \"z\": 1.000, \"E\": 0.000 }\n    ]\n}\n";
}

TEST_F(ImportOdas, TheLivePipelineAnswersEachFrameBeforeTheNextIsSent) {
  const Eigen::Vector3d room(7.0, 7.0, 3.0);
  const Eigen::Vector3d array(2.0, 3.0, 1.2);
  const Eigen::Vector3d source(5.0, 4.5, 1.5);
  WriteOccupancyMap(testing::ShoeboxWallMap(room, 0.1), dir_ / "map.bt");
  std::vector<Eigen::Vector3d> directions;
  for (const auto& image : testing::ShoeboxImages(room, source, 1)) {
    directions.push_back((image.position - array).normalized());
  }
  const std::string pipeline = std::string("'") + RASSL_BINARY +
                               "' import-odas - --position 2 3 1.2 --max-signals 8 --out - | '" +
                               RASSL_BINARY + "' localize --map '" + (dir_ / "map.bt").string() +
                               "' --observations - --out - --seed 2";
  testing::LiveProcess shell("/bin/sh", {"-c", pipeline}, (dir_ / "stderr.txt").string());
  ASSERT_TRUE(shell.started());
  // 31 hops per 0.25 s frame (8 ms hops); a frame is done when a hop of the
  // next one arrives, so the writer sends frame f's hops and the first hop of
  // frame f + 1, then waits for frame f's estimate.
  uint64_t stamp = 1;
  auto send_frame = [&](int frame) {
    while (true) {
      const double centre = ((stamp - 1) * 128.0 + 128.0) / 16000.0;
      if (static_cast<int>(std::floor(centre * 4.0)) > frame) break;
      const Eigen::Vector3d& d = directions[stamp % directions.size()];
      ASSERT_TRUE(shell.Write(Hop(stamp, d, 0.5)));
      ++stamp;
    }
  };
  send_frame(0);
  for (int frame = 0; frame < 4; ++frame) {
    send_frame(frame + 1);  // the rest of frame + 1 too: its first hop closes `frame`
    const auto line = shell.ReadLine(30s);
    ASSERT_TRUE(line.has_value()) << "no estimate for frame " << frame << " before the next";
    std::istringstream in(*line + "\n");
    EstimateReader reader(in, "stdout");
    const auto estimate = reader.Next();
    ASSERT_TRUE(estimate.has_value());
    EXPECT_EQ(estimate->frame, frame);
    if (estimate->position) {
      EXPECT_LT((*estimate->position - source).norm(), 1.0) << frame;
    }
  }
  EXPECT_EQ(shell.Wait(30s), 0) << testing::ReadAll(dir_ / "stderr.txt");
}

}  // namespace
}  // namespace rassl
