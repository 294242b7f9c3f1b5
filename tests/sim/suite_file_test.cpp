// Suite files are read as strictly as scenarios: every kind of bad key is
// refused with the file, the line and the key.
#include "sim/worlds/suite_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/error.h"

namespace rassl::sim {
namespace {

using ::testing::HasSubstr;

const char* const kFile = "suites/bad.toml";

// The smallest valid suite; line numbers matter below.
const std::string kMinimal =
    "seed = 3\n"     // 1
    "worlds = 9\n";  // 2

void ExpectRefused(const std::string& text, long line, const std::vector<std::string>& fragments) {
  try {
    ParseSuite(text, kFile);
    ADD_FAILURE() << "accepted:\n" << text;
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), kFile) << e.what();
    EXPECT_EQ(e.line(), line) << e.what() << "\nfor:\n" << text;
    EXPECT_THAT(std::string(e.what()), HasSubstr(std::string(kFile) + ":")) << e.what();
    for (const std::string& fragment : fragments) {
      EXPECT_THAT(std::string(e.what()), HasSubstr(fragment)) << e.what();
    }
  }
}

TEST(SuiteFile, DefaultsAreApplied) {
  const SuiteSpec s = ParseSuite(kMinimal, kFile);
  EXPECT_EQ(s.name, "bad");
  EXPECT_EQ(s.seed, 3u);
  EXPECT_EQ(s.worlds, 9);
  EXPECT_EQ(s.max_order, 4);
  EXPECT_EQ(s.front_end, "paper");
  EXPECT_EQ(s.map, "slam");
  EXPECT_EQ(s.placements.size(), 3u);
  EXPECT_EQ(s.motions.size(), 3u);
  EXPECT_EQ(s.shapes.size(), 5u);
}

TEST(SuiteFile, UnknownKeysAreRefused) {
  ExpectRefused(kMinimal + "wrlds = 3\n", 3, {"wrlds", "unknown key"});
  ExpectRefused(kMinimal + "[rooms]\nsizes = [4, 5]\n", 4, {"rooms.sizes", "unknown key"});
  ExpectRefused(kMinimal + "[obstacles]\nchairs = [0, 1]\n", 4, {"obstacles.chairs", "unknown"});
}

TEST(SuiteFile, MissingKeysAreRefused) {
  try {
    ParseSuite("worlds = 3\n", kFile);
    ADD_FAILURE() << "accepted a suite without a seed";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("seed: missing required key"));
    EXPECT_THAT(std::string(e.what()), HasSubstr(kFile));
  }
}

TEST(SuiteFile, WrongTypesAreRefused) {
  ExpectRefused("seed = 1.5\nworlds = 3\n", 1, {"seed", "expected an integer"});
  ExpectRefused("seed = 1\nworlds = \"many\"\n", 2, {"worlds", "expected an integer"});
  ExpectRefused(kMinimal + "audio = 1\n", 3, {"audio", "expected true or false"});
  ExpectRefused(kMinimal + "duration = \"10 s\"\n", 3, {"duration", "expected a number"});
  ExpectRefused(kMinimal + "placements = \"occluded\"\n", 3, {"placements", "expected an array"});
  ExpectRefused(kMinimal + "[rooms]\nsize = 5.0\n", 4, {"rooms.size", "expected an array"});
  ExpectRefused(kMinimal + "[obstacles]\npillars = [0.5, 1]\n", 4,
                {"obstacles.pillars[0]", "expected an integer"});
  ExpectRefused(kMinimal + "rooms = 3\n", 3, {"rooms", "expected a table"});
}

TEST(SuiteFile, OutOfRangeValuesAreRefused) {
  ExpectRefused("seed = -1\nworlds = 3\n", 1, {"seed", ">= 0"});
  ExpectRefused("seed = 1\nworlds = 0\n", 2, {"worlds", "must be in [1, 100000]"});
  ExpectRefused(kMinimal + "duration = 0\n", 3, {"duration", "> 0"});
  ExpectRefused(kMinimal + "duration = 1e9\n", 3, {"duration", "must be in"});
  ExpectRefused(kMinimal + "frame_rate = nan\n", 3, {"frame_rate", "finite"});
  ExpectRefused(kMinimal + "max_order = 9\n", 3, {"max_order", "[0, 8]"});
  ExpectRefused(kMinimal + "front_end = \"perfect\"\n", 3, {"front_end", "ideal"});
  ExpectRefused(kMinimal + "map = \"lidar\"\n", 3, {"map", "slam"});
  ExpectRefused(kMinimal + "[rooms]\nsize = [2.0, 5.0]\n", 4, {"rooms.size[0]", "must be in"});
  ExpectRefused(kMinimal + "[rooms]\nsize = [9.0, 5.0]\n", 4, {"rooms.size[1]", "lower bound"});
  ExpectRefused(kMinimal + "[rooms]\nheight = [2.5, 30]\n", 4, {"rooms.height[1]", "must be in"});
  ExpectRefused(kMinimal + "[rooms]\nslanted_share = 1.5\n", 4, {"rooms.slanted_share"});
  ExpectRefused(kMinimal + "[obstacles]\nfurniture = [0, 99]\n", 4,
                {"obstacles.furniture[1]", "[0, 12]"});
  ExpectRefused(kMinimal + "[obstacles]\nfurniture = [0, 1, 2]\n", 4,
                {"obstacles.furniture", "expected 2 elements"});
}

TEST(SuiteFile, BadCategoryListsAreRefused) {
  ExpectRefused(kMinimal + "placements = []\n", 3, {"placements", "at least one"});
  ExpectRefused(kMinimal + "placements = [\"hidden\"]\n", 3, {"placements[0]", "line_of_sight"});
  ExpectRefused(kMinimal + "motions = [\"static\", \"static\"]\n", 3, {"motions[1]", "twice"});
  ExpectRefused(kMinimal + "[rooms]\nshapes = [\"dome\"]\n", 4, {"rooms.shapes[0]", "orthogonal"});
  // Around a corner needs a room with a corner.
  ExpectRefused(kMinimal + "placements = [\"around_corner\"]\n[rooms]\nshapes = [\"box\"]\n", 3,
                {"around_corner", "box"});
}

TEST(SuiteFile, SyntaxErrorsCarryTheLine) {
  ExpectRefused(kMinimal + "name = \n", 3, {"TOML syntax"});
}

}  // namespace
}  // namespace rassl::sim
