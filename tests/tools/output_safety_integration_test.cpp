// Outputs that destroy things, through the real program (issue 11): an --out
// that names an input (by another name too), a device or a FIFO is refused
// with status 1 and the input left whole; simulate's folder is written as a
// set, and a second writer of it is refused. Inputs that would block a
// reader forever (a FIFO nothing writes to) are refused too.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <string>

#include "cli_test_support.h"
#include "core/formats/atomic_file.h"

namespace rassl {
namespace {

namespace fs = std::filesystem;
using testing::MakeTempDir;
using testing::ReadAll;
using testing::RunRassl;

const std::string kTiny = std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/tiny.toml";

std::string Quote(const fs::path& path) { return fmt::format("'{}'", path.string()); }

// One simulated run of the tiny scenario (its map, observations and
// recording are the inputs below), made once for the suite.
class OutputSafety : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sim_dir_ = new fs::path(MakeTempDir("output-safety-sim"));
    const auto result =
        RunRassl("simulate '" + kTiny + "' --out " + Quote(*sim_dir_ / "sim"), *sim_dir_);
    ASSERT_EQ(result.status, 0) << result.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*sim_dir_);
    delete sim_dir_;
  }
  void SetUp() override {
    dir_ = MakeTempDir("output-safety");
    for (const char* name : {"map.bt", "observations.jsonl", "recording.wav", "array.json"}) {
      fs::copy_file(*sim_dir_ / "sim" / name, dir_ / name);
    }
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs `arguments`; expects status 1, `message` on stderr, and `kept`
  // holding the bytes it held before.
  void ExpectRefused(const std::string& arguments, const std::string& message,
                     const fs::path& kept) {
    const std::string before = ReadAll(kept);
    const auto result = RunRassl(arguments, dir_);
    EXPECT_EQ(result.status, 1) << arguments << "\n" << result.err;
    EXPECT_NE(result.err.find("rassl: error: "), std::string::npos) << result.err;
    EXPECT_NE(result.err.find(message), std::string::npos) << arguments << "\n" << result.err;
    EXPECT_EQ(ReadAll(kept), before) << kept;
  }

  std::string Localize(const fs::path& out) const {
    return fmt::format("localize --map {} --observations {} --out {} --particles 200",
                       Quote(dir_ / "map.bt"), Quote(dir_ / "observations.jsonl"), Quote(out));
  }
  std::string Doa(const fs::path& out) const {
    return fmt::format("doa {} --array {} --out {}", Quote(dir_ / "recording.wav"),
                       Quote(dir_ / "array.json"), Quote(out));
  }

  static fs::path* sim_dir_;
  fs::path dir_;
};

fs::path* OutputSafety::sim_dir_ = nullptr;

TEST_F(OutputSafety, OutputThatIsAnInputIsRefusedAndTheInputKept) {
  const std::string same = "the output is the same file as the input";
  ExpectRefused(Localize(dir_ / "observations.jsonl"), same, dir_ / "observations.jsonl");
  ExpectRefused(Localize(dir_ / "map.bt"), same, dir_ / "map.bt");
  // Under another name: a symlink, a hard link, a path through "..".
  fs::create_symlink(dir_ / "observations.jsonl", dir_ / "alias.jsonl");
  ExpectRefused(Localize(dir_ / "alias.jsonl"), same, dir_ / "observations.jsonl");
  fs::create_directories(dir_ / "sub");
  ExpectRefused(Localize(dir_ / "sub" / ".." / "map.bt"), same, dir_ / "map.bt");
  fs::create_hard_link(dir_ / "recording.wav", dir_ / "take.wav");
  ExpectRefused(Doa(dir_ / "take.wav"), same, dir_ / "recording.wav");
  ExpectRefused(Doa(dir_ / "array.json"), same, dir_ / "array.json");
  ExpectRefused(Doa(dir_ / "observations.jsonl") + " --poses " + Quote(dir_ / "observations.jsonl"),
                same, dir_ / "observations.jsonl");
  // voxelize over its mesh.
  fs::copy_file(fs::path(RASSL_SOURCE_DIR) / "scenes/classroom/classroom.obj", dir_ / "room.obj");
  ExpectRefused(fmt::format("voxelize {} --resolution 0.2 --out {}", Quote(dir_ / "room.obj"),
                            Quote(dir_ / "room.obj")),
                same, dir_ / "room.obj");
  // ...or over the material library it names (classroom.mtl), which it reads
  // too (found by a hostile sweep: it was replaced by a map).
  fs::copy_file(fs::path(RASSL_SOURCE_DIR) / "scenes/classroom/classroom.mtl",
                dir_ / "classroom.mtl");
  ExpectRefused(fmt::format("voxelize {} --resolution 0.2 --out {}", Quote(dir_ / "room.obj"),
                            Quote(dir_ / "classroom.mtl")),
                same, dir_ / "classroom.mtl");
  ExpectRefused(
      fmt::format("localize --map {} --observations {} --out {}", Quote(dir_ / "room.obj"),
                  Quote(dir_ / "observations.jsonl"), Quote(dir_ / "classroom.mtl")),
      same, dir_ / "classroom.mtl");
}

TEST_F(OutputSafety, OutputThatIsADeviceOrAFifoIsRefused) {
  ExpectRefused(Localize("/dev/null"), "/dev/null: is a character device", dir_ / "map.bt");
  ASSERT_EQ(::mkfifo((dir_ / "pipe").c_str(), 0600), 0);
  ExpectRefused(Doa(dir_ / "pipe"), "pipe: is a FIFO", dir_ / "recording.wav");
  EXPECT_TRUE(fs::is_fifo(dir_ / "pipe"));
  fs::create_directories(dir_ / "est");
  ExpectRefused(Localize(dir_ / "est"), "est: is a folder", dir_ / "map.bt");
}

TEST_F(OutputSafety, InputThatIsAFifoIsRefusedNotWaitedFor) {
  // A hostile sweep found nine readers blocked forever on a FIFO nothing
  // wrote to; each is refused now, and "- < fifo" is the way to stream one.
  ASSERT_EQ(::mkfifo((dir_ / "pipe").c_str(), 0600), 0);
  const std::string fifo = "pipe: is not a regular file (a FIFO or a device?)";
  ExpectRefused(fmt::format("localize --map {} --observations {} --out {}", Quote(dir_ / "map.bt"),
                            Quote(dir_ / "pipe"), Quote(dir_ / "e.jsonl")),
                fifo + ", not an observations file", dir_ / "map.bt");
  ExpectRefused(fmt::format("doa {} --array {} --out {}", Quote(dir_ / "recording.wav"),
                            Quote(dir_ / "pipe"), Quote(dir_ / "d.jsonl")),
                fifo + ", not an array file", dir_ / "array.json");
  ExpectRefused(
      fmt::format("doa {} --array {} --poses {} --out {}", Quote(dir_ / "recording.wav"),
                  Quote(dir_ / "array.json"), Quote(dir_ / "pipe"), Quote(dir_ / "d.jsonl")),
      fifo + ", not a pose file", dir_ / "array.json");
  ExpectRefused(fmt::format("simulate {} --out {}", Quote(dir_ / "pipe"), Quote(dir_ / "sim")),
                fifo + ", not a scenario file", dir_ / "map.bt");
  ExpectRefused(fmt::format("import-odas {} --position 1 1 1 --out {}", Quote(dir_ / "pipe"),
                            Quote(dir_ / "i.jsonl")),
                fifo + ", not an ODAS output file", dir_ / "map.bt");
  fs::create_directories(dir_ / "folder");
  ExpectRefused(fmt::format("generate {} --out {}", Quote(dir_ / "folder"), Quote(dir_ / "gen")),
                "folder: is a folder, not a suite file", dir_ / "map.bt");
}

TEST_F(OutputSafety, OutputThroughASymlinkReplacesItsTarget) {
  fs::create_directories(dir_ / "results");
  std::ofstream(dir_ / "results" / "est.jsonl") << "old\n";
  fs::create_symlink(dir_ / "results" / "est.jsonl", dir_ / "est.jsonl");
  const auto result = RunRassl(Localize(dir_ / "est.jsonl"), dir_);
  ASSERT_EQ(result.status, 0) << result.err;
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir_ / "est.jsonl")));
  EXPECT_NE(ReadAll(dir_ / "results" / "est.jsonl").find("rassl.estimate/1"), std::string::npos);
}

TEST_F(OutputSafety, OutputSetScenarioInsideTheFolderIsRefused) {
  // Re-running the copy that simulate left in DIR, into DIR: the copy would
  // replace the scenario being read.
  fs::copy(*sim_dir_ / "sim", dir_ / "sim", fs::copy_options::recursive);
  fs::copy_file(fs::path(RASSL_SOURCE_DIR) / "scenes/classroom/classroom.obj",
                dir_ / "sim" / "classroom.obj");
  ExpectRefused(
      fmt::format("simulate {} --out {}", Quote(dir_ / "sim" / "tiny.toml"), Quote(dir_ / "sim")),
      "the output is the same file as the input", dir_ / "sim" / "tiny.toml");
}

TEST_F(OutputSafety, OutputSetSecondWriterOfAFolderIsRefused) {
  // This test holds the folder's lock, as a running simulate would.
  const fs::path folder = dir_ / "out";
  OutputFolder holder(folder, {});
  const auto result = RunRassl("simulate '" + kTiny + "' --out " + Quote(folder), dir_);
  EXPECT_EQ(result.status, 1) << result.err;
  EXPECT_NE(result.err.find("another rassl run (pid " + std::to_string(::getpid()) +
                            ") is writing this folder"),
            std::string::npos)
      << result.err;
  EXPECT_FALSE(fs::exists(folder));
}

TEST_F(OutputSafety, OutputSetSimulateReplacesTheFolderAsOneSet) {
  const fs::path folder = dir_ / "out";
  auto result = RunRassl("simulate '" + kTiny + "' --seed 1 --out " + Quote(folder), dir_);
  ASSERT_EQ(result.status, 0) << result.err;
  std::ofstream(folder / "notes.txt") << "mine\n";
  const std::string first = ReadAll(folder / "observations.jsonl");
  result = RunRassl("simulate '" + kTiny + "' --seed 2 --out " + Quote(folder), dir_);
  ASSERT_EQ(result.status, 0) << result.err;
  EXPECT_NE(ReadAll(folder / "observations.jsonl"), first);
  EXPECT_EQ(ReadAll(folder / "notes.txt"), "mine\n");
  EXPECT_EQ(ReadAll(folder / ".rassl-set"),
            "observations.jsonl\ntruth.jsonl\nmap.bt\ntiny.toml\nrecording.wav\narray.json\n");
  // Beside the folder: its lock, no temporary.
  for (const auto& entry : fs::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().filename().string().find(".rassl-tmp"), std::string::npos)
        << entry.path();
  }
}

}  // namespace
}  // namespace rassl
