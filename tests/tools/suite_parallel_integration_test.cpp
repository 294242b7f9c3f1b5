// scripts/suite-parallel.sh: shards run by GNU parallel on this machine and
// merged give the same bytes as one unsharded `rassl evaluate --suite`.
// Skipped, saying so, only where GNU parallel is not installed
// (scripts/install-deps.sh installs it). scripts/suite-slurm.sh is checked
// through its --dry-run: the jobs it would submit, run here without Slurm.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "tests/tools/cli_test_support.h"

namespace rassl::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const char* const kTinySuite =
    "seed = 5\nworlds = 4\nduration = 1.0\nframe_rate = 4.0\nmax_order = 1\n"
    "[rooms]\nsize = [5.0, 8.0]\n";

// Runs a shell command line, its output into the scratch folder.
RunResult Shell(const std::string& command, const fs::path& scratch) {
  const auto out = scratch / "sh_out.txt";
  const auto err = scratch / "sh_err.txt";
  const int raw =
      std::system((command + " >'" + out.string() + "' 2>'" + err.string() + "'").c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, ReadAll(out), ReadAll(err)};
}

class SuiteScripts : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_ = MakeTempDir("suite-scripts");
    std::ofstream(scratch_ / "tiny.toml") << kTinySuite;
    const RunResult r = RunRassl("generate '" + (scratch_ / "tiny.toml").string() + "' --out '" +
                                     (scratch_ / "tiny").string() + "'",
                                 scratch_);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  void TearDown() override { fs::remove_all(scratch_); }
  fs::path scratch_;
};

TEST_F(SuiteScripts, GnuParallelShardsMergeToTheUnshardedResult) {
  if (std::system("command -v parallel >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "GNU parallel is not installed (scripts/install-deps.sh installs it)";
  }
  const std::string suite = (scratch_ / "tiny").string();
  const RunResult full = RunRassl(
      "evaluate --suite '" + suite + "' --out '" + (scratch_ / "full").string() + "'", scratch_);
  ASSERT_EQ(full.status, 0) << full.err;
  const RunResult script = Shell("'" RASSL_SOURCE_DIR "/scripts/suite-parallel.sh' '" + suite +
                                     "' '" + (scratch_ / "parallel").string() +
                                     "' --shards 3 --jobs 2 --rassl '" + RASSL_BINARY + "'",
                                 scratch_);
  ASSERT_EQ(script.status, 0) << script.out << script.err;
  EXPECT_TRUE(fs::exists(scratch_ / "parallel.parts" / "part-2" / "shard.json"));
  const auto a = FilesUnder(scratch_ / "full");
  const auto b = FilesUnder(scratch_ / "parallel");
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, b);
}

TEST_F(SuiteScripts, SlurmJobsShardAndMergeToTheUnshardedResult) {
  // No Slurm here: the script's --dry-run prints the sbatch commands and the
  // shell command of each job, which this test runs as Slurm would (task i
  // with SLURM_ARRAY_TASK_ID = i, then the merge).
  const std::string suite = (scratch_ / "tiny").string();
  const RunResult dry = Shell("'" RASSL_SOURCE_DIR "/scripts/suite-slurm.sh' '" + suite + "' '" +
                                  (scratch_ / "slurm").string() +
                                  "' --shards 3 --dry-run --rassl '" + RASSL_BINARY + "'",
                              scratch_);
  ASSERT_EQ(dry.status, 0) << dry.err;
  EXPECT_THAT(dry.out, HasSubstr("--array 0-2"));
  EXPECT_THAT(dry.out, HasSubstr("--dependency afterany:ARRAY_JOB_ID"));
  std::string task, merge;
  std::istringstream lines(dry.out);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("task: ", 0) == 0) task = line.substr(6);
    if (line.rfind("merge: ", 0) == 0) merge = line.substr(7);
  }
  ASSERT_FALSE(task.empty()) << dry.out;
  ASSERT_FALSE(merge.empty()) << dry.out;
  std::ofstream(scratch_ / "task.sh") << task << "\n";
  std::ofstream(scratch_ / "merge.sh") << merge << "\n";
  for (int i = 0; i < 3; ++i) {
    const RunResult r = Shell("SLURM_ARRAY_TASK_ID=" + std::to_string(i) + " bash '" +
                                  (scratch_ / "task.sh").string() + "'",
                              scratch_);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  const RunResult merged = Shell("bash '" + (scratch_ / "merge.sh").string() + "'", scratch_);
  ASSERT_EQ(merged.status, 0) << merged.err;
  const RunResult full = RunRassl(
      "evaluate --suite '" + suite + "' --out '" + (scratch_ / "full").string() + "'", scratch_);
  ASSERT_EQ(full.status, 0) << full.err;
  EXPECT_EQ(FilesUnder(scratch_ / "full"), FilesUnder(scratch_ / "slurm"));
  EXPECT_EQ(Shell("'" RASSL_SOURCE_DIR "/scripts/suite-slurm.sh' x y", scratch_).status, 2);
}

}  // namespace
}  // namespace rassl::testing
