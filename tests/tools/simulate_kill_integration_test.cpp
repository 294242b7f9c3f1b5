// Output sets under SIGKILL (issue 11): `rassl simulate` killed at 20 random
// moments (seeded) of a run that replaces one set by another leaves the
// folder holding one whole set, old or new, never a mix; the next run
// removes what the killed ones left beside it.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <thread>

#include "cli_test_support.h"

namespace rassl {
namespace {

namespace fs = std::filesystem;
using testing::MakeTempDir;
using testing::ReadAll;

const std::string kTiny = std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/tiny.toml";

// Every file of a folder and its bytes.
using Snapshot = std::map<std::string, std::string>;

Snapshot Take(const fs::path& folder) {
  Snapshot files;
  for (const auto& entry : fs::directory_iterator(folder)) {
    files[entry.path().filename().string()] =
        entry.is_regular_file() ? ReadAll(entry.path()) : "<not a regular file>";
  }
  return files;
}

// Starts `rassl simulate tiny --seed SEED --out OUT`, quiet; returns its pid.
pid_t StartSimulate(int seed, const fs::path& out) {
  std::fflush(stdout);  // or the child prints this process's buffered output again
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    const std::string seed_text = std::to_string(seed);
    ::execl(RASSL_BINARY, RASSL_BINARY, "simulate", kTiny.c_str(), "--seed", seed_text.c_str(),
            "--out", out.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

// Runs it to the end; returns the exit status and the wall time.
std::pair<int, double> RunSimulate(int seed, const fs::path& out) {
  const auto start = std::chrono::steady_clock::now();
  int status = 0;
  ::waitpid(StartSimulate(seed, out), &status, 0);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, seconds};
}

TEST(OutputSetKill, SimulateKilledAtTwentyRandomMomentsLeavesOneWholeSet) {
  const fs::path dir = MakeTempDir("simulate-kill");
  // The two complete sets, written into folders of their own.
  ASSERT_EQ(RunSimulate(1, dir / "a").first, 0);
  const auto [status_b, seconds] = RunSimulate(2, dir / "b");
  ASSERT_EQ(status_b, 0);
  const Snapshot sets[2] = {Take(dir / "a"), Take(dir / "b")};
  ASSERT_NE(sets[0], sets[1]);

  // The folder starts as set 0; each run tries to replace the set it holds
  // by the other one, and is killed at a random moment between a fifth of a
  // run's length (the process has started) and a little beyond its end (so
  // that some runs reach and pass the commit).
  const fs::path out = dir / "out";
  ASSERT_EQ(RunSimulate(1, out).first, 0);
  std::mt19937 rng(20261216);
  std::uniform_real_distribution<double> moment(0.2 * seconds, 1.3 * seconds);
  int held = 0, replaced = 0;
  for (int kill = 0; kill < 20; ++kill) {
    const pid_t pid = StartSimulate(held == 0 ? 2 : 1, out);
    std::this_thread::sleep_for(std::chrono::duration<double>(moment(rng)));
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    const Snapshot now = Take(out);
    const bool old_set = now == sets[held];
    const bool new_set = now == sets[1 - held];
    ASSERT_TRUE(old_set || new_set)
        << "kill " << kill << ": a mixed folder of " << now.size() << " files";
    if (new_set) {
      held = 1 - held;
      ++replaced;
    }
  }
  std::printf("20 kills: %d left the new set, %d the old one (a run takes %.2f s)\n", replaced,
              20 - replaced, seconds);

  // The next run cleans what the killed runs left beside the folder.
  ASSERT_EQ(RunSimulate(held == 0 ? 2 : 1, out).first, 0);
  EXPECT_EQ(Take(out), sets[1 - held]);
  for (const auto& entry : fs::directory_iterator(dir)) {
    EXPECT_EQ(entry.path().filename().string().find("rassl-tmp"), std::string::npos)
        << entry.path();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rassl
