// Output files and folders (core/formats/atomic_file.h): what may not be
// overwritten (devices, FIFOs, folders, inputs under another name), symlinks
// written through, no temporary left behind, stale temporaries of dead runs
// removed, and folders replaced as whole sets under a lock.
#include "core/formats/atomic_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "core/error.h"
#include "tests/core/formats/temp_files.h"

namespace rassl {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class AtomicFile : public testing::TempFilesTest {
 protected:
  AtomicFile() : TempFilesTest("rassl_atomic_file_test_") {}

  // The message of the Error `f` throws, or "" if it throws none.
  template <typename F>
  static std::string ErrorOf(F&& f) {
    try {
      f();
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }

  static void WriteText(const fs::path& path, const std::string& text) {
    WriteFileAtomically(path, [&](std::ostream& out) { out << text; });
  }

  // The names in `folder`, sorted.
  static std::vector<std::string> Names(const fs::path& folder) {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(folder)) {
      names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }

  // A PID that no process has: a child's, after it was reaped.
  static pid_t DeadPid() {
    const pid_t child = ::fork();
    if (child == 0) ::_exit(0);
    ::waitpid(child, nullptr, 0);
    return child;
  }
};

TEST_F(AtomicFile, OutputThatIsADeviceOrAFifoOrAFolderIsRefused) {
  // Run as root, `--out /dev/null` replaced the device by a regular file.
  EXPECT_THAT(ErrorOf([] { WriteText("/dev/null", "x"); }),
              HasSubstr("/dev/null: is a character device, not a regular file"));
  EXPECT_THAT(ErrorOf([] { CheckOutputFile("/dev/null", {}); }),
              HasSubstr("/dev/null: is a character device"));
  ASSERT_EQ(::mkfifo(Path("pipe").c_str(), 0600), 0);
  EXPECT_THAT(ErrorOf([&] { WriteText(Path("pipe"), "x"); }), HasSubstr("pipe: is a FIFO"));
  EXPECT_THAT(ErrorOf([&] { CheckOutputFile(Path("pipe"), {}); }), HasSubstr("pipe: is a FIFO"));
  fs::create_directories(Path("folder"));
  EXPECT_THAT(ErrorOf([&] { WriteText(Path("folder"), "x"); }), HasSubstr("folder: is a folder"));
  // Nothing was created beside them.
  EXPECT_EQ(Names(dir_), (std::vector<std::string>{"folder", "pipe"}));
  // A new path and a regular file are fine.
  EXPECT_EQ(ErrorOf([&] { CheckOutputFile(Path("new.txt"), {}); }), "");
  WriteText(Path("new.txt"), "one");
  EXPECT_EQ(ErrorOf([&] { CheckOutputFile(Path("new.txt"), {}); }), "");
}

TEST_F(AtomicFile, OutputThroughASymlinkReplacesTheTargetAndKeepsTheLink) {
  fs::create_directories(Path("real"));
  WriteText(Path("real/data.txt"), "old");
  fs::create_symlink("real/data.txt", Path("link.txt"));
  WriteText(Path("link.txt"), "new");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(Path("link.txt"))));
  EXPECT_EQ(ReadBytes(Path("real/data.txt")), "new");
  // A chain of links, and a dangling one (its target is created).
  fs::create_symlink("link.txt", Path("chain.txt"));
  WriteText(Path("chain.txt"), "newer");
  EXPECT_EQ(ReadBytes(Path("real/data.txt")), "newer");
  fs::create_symlink("real/later.txt", Path("dangling.txt"));
  WriteText(Path("dangling.txt"), "born");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(Path("dangling.txt"))));
  EXPECT_EQ(ReadBytes(Path("real/later.txt")), "born");
  // A loop of links is an error, not a hang.
  fs::create_symlink("loop_b", Path("loop_a"));
  fs::create_symlink("loop_a", Path("loop_b"));
  EXPECT_THAT(ErrorOf([&] { WriteText(Path("loop_a"), "x"); }),
              HasSubstr("too many levels of symlinks"));
}

TEST_F(AtomicFile, OutputThatIsAnInputUnderAnotherNameIsRefused) {
  WriteText(Path("obs.jsonl"), "input");
  fs::create_directories(Path("sub"));
  fs::create_symlink("../obs.jsonl", Path("sub/alias.jsonl"));
  fs::create_hard_link(Path("obs.jsonl"), Path("hard.jsonl"));
  const std::vector<fs::path> inputs = {Path("obs.jsonl"), Path("missing.bt")};
  for (const fs::path& out :
       {Path("obs.jsonl"), Path("sub/../obs.jsonl"), Path("sub/alias.jsonl"), Path("hard.jsonl")}) {
    EXPECT_THAT(ErrorOf([&] { CheckOutputFile(out, inputs); }),
                HasSubstr("the output is the same file as the input " + Path("obs.jsonl").string()))
        << out;
  }
  EXPECT_EQ(ReadBytes(Path("obs.jsonl")), "input");
  EXPECT_EQ(ErrorOf([&] { CheckOutputFile(Path("est.jsonl"), inputs); }), "");
}

TEST_F(AtomicFile, OutputKeepsThePermissionsAndLeavesNoTemporary) {
  WriteText(Path("out.txt"), "one");
  fs::permissions(Path("out.txt"),
                  fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  WriteText(Path("out.txt"), "two");
  EXPECT_EQ(ReadBytes(Path("out.txt")), "two");
  EXPECT_EQ(fs::status(Path("out.txt")).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  EXPECT_EQ(Names(dir_), std::vector<std::string>{"out.txt"});
  // A failed write leaves the old file and nothing else.
  EXPECT_THROW(WriteFileAtomically(Path("out.txt"),
                                   [](std::ostream&) { throw Error("out.txt", 0, "boom"); }),
               Error);
  EXPECT_EQ(ReadBytes(Path("out.txt")), "two");
  EXPECT_EQ(Names(dir_), std::vector<std::string>{"out.txt"});
}

TEST_F(AtomicFile, OutputSetRemovesTheStaleTemporariesOfDeadRuns) {
  // What a SIGKILL leaves: a temporary of a dead run, and the fixed name
  // that rassl used before.
  const std::string dead = std::to_string(DeadPid());
  WriteBytes(".out.txt.rassl-tmp." + dead + ".0123456789abcdef", "half");
  WriteBytes("out.txt.rassl-tmp", "half");
  // A live run's temporary (this process's) is left alone.
  const std::string live = ".out.txt.rassl-tmp." + std::to_string(::getpid()) + ".feed";
  WriteBytes(live, "busy");
  WriteText(Path("out.txt"), "whole");
  EXPECT_EQ(Names(dir_), (std::vector<std::string>{live, "out.txt"}));
}

TEST_F(AtomicFile, OutputSetCommitReplacesTheWholeSetAndKeepsOtherFiles) {
  const fs::path folder = Path("run");
  {
    OutputFolder out(folder, {});
    WriteText(out.File("a.txt"), "a1");
    WriteText(out.File("b.txt"), "b1");
    // Nothing is in the folder before the commit.
    EXPECT_FALSE(fs::exists(folder));
    out.Commit();
  }
  EXPECT_EQ(Names(folder), (std::vector<std::string>{".rassl-set", "a.txt", "b.txt"}));
  WriteBytes("run/notes.txt", "mine");  // a file rassl did not write
  {
    OutputFolder out(folder, {});
    WriteText(out.File("a.txt"), "a2");
    WriteText(out.File("c.txt"), "c2");
    EXPECT_EQ(ReadBytes(folder / "a.txt"), "a1");  // the old set until the commit
    out.Commit();
  }
  // The new set, without the old set's b.txt, and the user's file kept.
  EXPECT_EQ(Names(folder), (std::vector<std::string>{".rassl-set", "a.txt", "c.txt", "notes.txt"}));
  EXPECT_EQ(ReadBytes(folder / "a.txt"), "a2");
  EXPECT_EQ(ReadBytes(folder / "notes.txt"), "mine");
  // Beside the folder only its lock file.
  EXPECT_EQ(Names(dir_), (std::vector<std::string>{".run.rassl-lock", "run"}));
}

TEST_F(AtomicFile, OutputSetNotCommittedLeavesTheOldSet) {
  const fs::path folder = Path("run");
  {
    OutputFolder out(folder, {});
    WriteText(out.File("a.txt"), "old");
    out.Commit();
  }
  {
    OutputFolder out(folder, {});
    WriteText(out.File("a.txt"), "new");
    // A failure before the commit: the destructor removes the temporary.
  }
  EXPECT_EQ(ReadBytes(folder / "a.txt"), "old");
  EXPECT_EQ(Names(dir_), (std::vector<std::string>{".run.rassl-lock", "run"}));
}

TEST_F(AtomicFile, OutputSetSecondWriterOfTheSameFolderIsRefused) {
  const fs::path folder = Path("run");
  OutputFolder first(folder, {});
  EXPECT_THAT(ErrorOf([&] { OutputFolder second(folder, {}); }),
              HasSubstr("another rassl run (pid " + std::to_string(::getpid()) +
                        ") is writing this folder"));
  // The same folder under another name is the same lock.
  fs::create_symlink("run", Path("alias"));
  EXPECT_THAT(ErrorOf([&] { OutputFolder second(Path("alias"), {}); }),
              HasSubstr("is writing this folder"));
  WriteText(first.File("a.txt"), "first");
  first.Commit();
  EXPECT_EQ(ReadBytes(folder / "a.txt"), "first");
}

TEST_F(AtomicFile, OutputSetRemovesTemporaryFoldersOfDeadRuns) {
  const std::string stale = ".run.rassl-tmp." + std::to_string(DeadPid()) + ".00000000000000aa";
  fs::create_directories(Path(stale));
  WriteBytes(stale + "/observations.jsonl", "half");
  OutputFolder out(Path("run"), {});
  EXPECT_FALSE(fs::exists(Path(stale)));
}

TEST_F(AtomicFile, OutputSetThroughASymlinkedFolderReplacesItsTarget) {
  fs::create_directories(Path("real"));
  fs::create_symlink("real", Path("link"));
  {
    OutputFolder out(Path("link"), {});
    WriteText(out.File("a.txt"), "a");
    out.Commit();
  }
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(Path("link"))));
  EXPECT_EQ(ReadBytes(Path("real/a.txt")), "a");
}

TEST_F(AtomicFile, OutputSetRefusesAForeignSubfolderAFileAndAnInputAmongItsFiles) {
  fs::create_directories(Path("run/keep"));
  EXPECT_THAT(ErrorOf([&] { OutputFolder out(Path("run"), {}); }),
              HasSubstr("run/keep: is not a file rassl wrote"));
  WriteBytes("plain", "x");
  EXPECT_THAT(ErrorOf([&] { OutputFolder out(Path("plain"), {}); }),
              HasSubstr("plain: is a regular file, not a folder"));
  // The scenario given as DIR/scenario.toml, which the set's copy replaces.
  fs::create_directories(Path("sim"));
  WriteBytes("sim/scenario.toml", "mesh = 'room.obj'\n");
  const std::vector<fs::path> inputs = {Path("sim/scenario.toml")};
  EXPECT_THAT(ErrorOf([&] { CheckOutputFolder(Path("sim"), {"scenario.toml"}, inputs); }),
              HasSubstr("sim/scenario.toml: the output is the same file as the input"));
  // Found at the commit too, for names known only then.
  EXPECT_THAT(ErrorOf([&] {
                OutputFolder out(Path("sim"), inputs);
                WriteText(out.File("scenario.toml"), "copy");
                out.Commit();
              }),
              HasSubstr("the output is the same file as the input"));
  EXPECT_EQ(ReadBytes(Path("sim/scenario.toml")), "mesh = 'room.obj'\n");
}

}  // namespace
}  // namespace rassl
