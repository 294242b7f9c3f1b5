// CheckInputFile: what an input path may not be (missing, a folder, a FIFO,
// a device), and ReadStreamBytes: every byte, whether the expected size is
// right, too small, too large or unknown.
#include "core/formats/input_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/error.h"

namespace rassl {
namespace {

std::string Bytes(size_t count) {
  std::string bytes(count, '\0');
  for (size_t i = 0; i < count; ++i) bytes[i] = static_cast<char>((i * 131 + 7) % 256);
  return bytes;
}

std::string Refusal(const std::filesystem::path& path) {
  try {
    CheckInputFile(path, "a scenario file");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(CheckInputFile, RefusesWhatIsNotARegularFileNamingIt) {
  using ::testing::HasSubstr;
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("rassl_input_file_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "ok.toml") << "x = 1\n";
  EXPECT_EQ(Refusal(dir / "ok.toml"), "");
  EXPECT_THAT(Refusal(dir / "missing.toml"),
              HasSubstr("missing.toml: no such file (a scenario file was meant)"));
  EXPECT_THAT(Refusal(dir), HasSubstr(": is a folder, not a scenario file"));
  // A FIFO that nothing writes to blocked its reader forever (a hostile sweep).
  ASSERT_EQ(mkfifo((dir / "fifo").c_str(), 0600), 0);
  EXPECT_THAT(Refusal(dir / "fifo"),
              HasSubstr("fifo: is not a regular file (a FIFO or a device?)"));
  EXPECT_THAT(Refusal("/dev/zero"), HasSubstr("/dev/zero: is not a regular file"));
  EXPECT_THAT(Refusal(""), HasSubstr("an empty path where a scenario file was meant"));
  std::filesystem::remove_all(dir);
}

TEST(ReadStreamBytes, ReadsEveryByteWhateverSizeIsExpected) {
  // Past one block (64 KiB), with NUL and high bytes.
  const std::string bytes = Bytes(200'003);
  for (const uintmax_t expected :
       {uintmax_t{0}, uintmax_t{1}, uintmax_t{65'536}, uintmax_t{200'002}, uintmax_t{200'003},
        uintmax_t{200'004}, uintmax_t{10'000'000}}) {
    std::istringstream in(bytes);
    EXPECT_EQ(ReadStreamBytes(in, expected), bytes) << "expected " << expected;
    EXPECT_FALSE(in.bad());
  }
}

TEST(ReadStreamBytes, AnEmptyStreamGivesNoBytes) {
  for (const uintmax_t expected : {uintmax_t{0}, uintmax_t{100}}) {
    std::istringstream in("");
    EXPECT_EQ(ReadStreamBytes(in, expected), "");
  }
}

TEST(ReadStreamBytes, ReadsFromWhereTheStreamIs) {
  std::istringstream in("RIFF....WAVE");
  in.ignore(4);
  EXPECT_EQ(ReadStreamBytes(in, 8), "....WAVE");
}

}  // namespace
}  // namespace rassl
