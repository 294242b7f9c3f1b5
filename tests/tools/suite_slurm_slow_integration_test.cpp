// scripts/suite-slurm.sh against a real, private single-node Slurm
// (scripts/slurm-single-node.sh: slurm-wlm and munge from Debian, as root):
// the job array's shards and the dependent merge job give the same bytes as
// one unsharded `rassl evaluate --suite`. Skipped, saying why, where Slurm is
// not installed or the test does not run as root (slurmd must).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include "tests/tools/cli_test_support.h"

namespace rassl::testing {
namespace {

namespace fs = std::filesystem;

const char* const kTinySuite =
    "seed = 9\nworlds = 4\nduration = 1.0\nframe_rate = 4.0\nmax_order = 1\n"
    "[rooms]\nsize = [5.0, 8.0]\n";

// How long the jobs may take on a loaded 2-core machine.
constexpr auto kJobTimeout = std::chrono::seconds(240);

int Shell(const std::string& command) {
  const int raw = std::system(command.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

TEST(SuiteSlurm, ArrayJobAndMergeJobGiveTheUnshardedResult) {
  if (Shell("command -v slurmctld >/dev/null 2>&1 || test -x /usr/sbin/slurmctld") != 0) {
    GTEST_SKIP() << "slurm-wlm is not installed (apt-get install slurm-wlm munge)";
  }
  if (getuid() != 0) GTEST_SKIP() << "a private slurmd needs root";
  const fs::path scratch = MakeTempDir("suite-slurm");
  const fs::path cluster = scratch / "cluster";
  const std::string script_dir = std::string(RASSL_SOURCE_DIR) + "/scripts/";
  std::ofstream(scratch / "tiny.toml") << kTinySuite;
  const RunResult generated = RunRassl("generate '" + (scratch / "tiny.toml").string() +
                                           "' --out '" + (scratch / "tiny").string() + "'",
                                       scratch);
  ASSERT_EQ(generated.status, 0) << generated.err;

  ASSERT_EQ(Shell("'" + script_dir + "slurm-single-node.sh' start '" + cluster.string() + "' >'" +
                  (scratch / "start.txt").string() + "' 2>&1"),
            0)
      << ReadAll(scratch / "start.txt");
  const std::string env = "SLURM_CONF='" + (cluster / "slurm.conf").string() + "' ";
  const int submitted =
      Shell(env + "'" + script_dir + "suite-slurm.sh' '" + (scratch / "tiny").string() + "' '" +
            (scratch / "slurm").string() + "' --shards 2 --cpus 1 --time 00:10:00 --rassl '" +
            RASSL_BINARY + "' >'" + (scratch / "submit.txt").string() + "' 2>&1");
  // Wait for the merge job's result.
  const auto deadline = std::chrono::steady_clock::now() + kJobTimeout;
  while (submitted == 0 && !fs::exists(scratch / "slurm" / "categories.csv") &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::seconds(1));
  }
  Shell("'" + script_dir + "slurm-single-node.sh' stop '" + cluster.string() + "'");
  ASSERT_EQ(submitted, 0) << ReadAll(scratch / "submit.txt");
  ASSERT_TRUE(fs::exists(scratch / "slurm" / "categories.csv"))
      << ReadAll(scratch / "submit.txt") << ReadAll(cluster / "slurmctld.log");

  const RunResult full = RunRassl("evaluate --suite '" + (scratch / "tiny").string() + "' --out '" +
                                      (scratch / "full").string() + "'",
                                  scratch);
  ASSERT_EQ(full.status, 0) << full.err;
  EXPECT_EQ(FilesUnder(scratch / "full"), FilesUnder(scratch / "slurm"));
  fs::remove_all(scratch);
}

}  // namespace
}  // namespace rassl::testing
