// ReadStreamBytes: every byte, whether the expected size is right, too small,
// too large or unknown.
#include "core/formats/file_bytes.h"

#include <gtest/gtest.h>

#include <sstream>
#include <string>

namespace rassl {
namespace {

std::string Bytes(size_t count) {
  std::string bytes(count, '\0');
  for (size_t i = 0; i < count; ++i) bytes[i] = static_cast<char>((i * 131 + 7) % 256);
  return bytes;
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
