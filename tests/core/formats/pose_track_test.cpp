// Pose tracks (core/formats/pose_track.h): interpolation (linear position, slerp),
// holding outside the track, reading truth.jsonl and observations.jsonl
// lines as they are, and one test per refusal, each with the line number.
#include "core/formats/pose_track.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"

namespace rassl {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Interpolated values are a few operations from exact.
constexpr double kTolerance = 1e-12;

Pose MakePose(const Eigen::Vector3d& position, double yaw) {
  Pose pose;
  pose.position = position;
  pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return pose;
}

// The angle between two orientations, rad.
double AngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b);
}

TEST(PoseTrack, MidpointIsHalfwayInPositionAndAngle) {
  const PoseTrack track({{1.0, MakePose({0, 0, 0}, 0.0)}, {3.0, MakePose({2, 4, -6}, 1.0)}});
  const Pose mid = track.At(2.0);
  EXPECT_LT((mid.position - Eigen::Vector3d(1, 2, -3)).norm(), kTolerance);
  EXPECT_NEAR(AngleBetween(mid.orientation, MakePose({0, 0, 0}, 0.5).orientation), 0.0, kTolerance);
  // A quarter of the way.
  const Pose quarter = track.At(1.5);
  EXPECT_LT((quarter.position - Eigen::Vector3d(0.5, 1, -1.5)).norm(), kTolerance);
  EXPECT_NEAR(AngleBetween(quarter.orientation, MakePose({0, 0, 0}, 0.25).orientation), 0.0,
              kTolerance);
  EXPECT_NEAR(mid.orientation.norm(), 1.0, kTolerance);
}

TEST(PoseTrack, SlerpKeepsAConstantAngularRateAndTakesTheShortArc) {
  // A half-turn plus a bit about an oblique axis: slerp's angle grows linearly.
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, 3).normalized();
  Pose start;
  Pose end;
  end.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(2.0, axis));
  const PoseTrack track({{0.0, start}, {1.0, end}});
  for (double s : {0.1, 0.3, 0.5, 0.9}) {
    const Pose pose = track.At(s);
    EXPECT_NEAR(AngleBetween(pose.orientation, start.orientation), 2.0 * s, 1e-9) << s;
    EXPECT_NEAR(AngleBetween(pose.orientation, end.orientation), 2.0 * (1 - s), 1e-9) << s;
  }
  // The same rotation written as -q: still the short way, not around the long arc.
  Pose flipped = end;
  flipped.orientation.coeffs() *= -1.0;
  const PoseTrack short_arc({{0.0, start}, {1.0, flipped}});
  EXPECT_NEAR(AngleBetween(short_arc.At(0.5).orientation, start.orientation), 1.0, 1e-9);
}

TEST(PoseTrack, HoldsTheEndsOutsideTheTrack) {
  const Pose first = MakePose({1, 2, 3}, 0.3);
  const Pose last = MakePose({4, 5, 6}, -0.7);
  const PoseTrack track({{10.0, first}, {11.0, MakePose({0, 0, 0}, 0)}, {12.0, last}});
  for (double t : {-1e9, 0.0, 9.999, 10.0}) {
    EXPECT_EQ(track.At(t).position, first.position) << t;
    EXPECT_EQ(track.At(t).orientation.coeffs(), first.orientation.coeffs()) << t;
  }
  for (double t : {12.0, 12.001, 1e9}) {
    EXPECT_EQ(track.At(t).position, last.position) << t;
    EXPECT_EQ(track.At(t).orientation.coeffs(), last.orientation.coeffs()) << t;
  }
  // At a pose's own time, that pose.
  EXPECT_EQ(track.At(11.0).position, Eigen::Vector3d::Zero());
}

TEST(PoseTrack, OnePoseIsHeldEverywhere) {
  const PoseTrack track({{5.0, MakePose({1, 1, 1}, 1.0)}});
  EXPECT_EQ(track.At(0.0).position, Eigen::Vector3d(1, 1, 1));
  EXPECT_EQ(track.At(5.0).position, Eigen::Vector3d(1, 1, 1));
  EXPECT_EQ(track.At(50.0).position, Eigen::Vector3d(1, 1, 1));
}

TEST(PoseTrack, EqualTimesJumpWithoutDividingByZero) {
  // A jump at t = 1: before it the first segment, after it the second.
  const PoseTrack track({{0.0, MakePose({0, 0, 0}, 0)},
                         {1.0, MakePose({1, 0, 0}, 0)},
                         {1.0, MakePose({5, 0, 0}, 0)},
                         {2.0, MakePose({7, 0, 0}, 0)}});
  EXPECT_LT((track.At(0.5).position - Eigen::Vector3d(0.5, 0, 0)).norm(), kTolerance);
  EXPECT_LT((track.At(1.0).position - Eigen::Vector3d(5, 0, 0)).norm(), kTolerance);
  EXPECT_LT((track.At(1.5).position - Eigen::Vector3d(6, 0, 0)).norm(), kTolerance);
  EXPECT_TRUE(track.At(1.0).position.allFinite());
}

// Builds a track (for the death tests, whose macros split on commas).
void Build(std::vector<TimedPose> poses) { PoseTrack track(std::move(poses)); }

TEST(PoseTrackDeathTest, ConstructorChecksItsInvariants) {
  const std::vector<TimedPose> none;
  EXPECT_DEATH(Build(none), "at least one pose");
  const std::vector<TimedPose> backwards = {{1.0, Pose{}}, {0.5, Pose{}}};
  EXPECT_DEATH(Build(backwards), "follows");
  Pose unnormalised;
  unnormalised.orientation.coeffs() << 0, 0, 0, 2;
  const std::vector<TimedPose> long_quaternion = {{0.0, unnormalised}};
  EXPECT_DEATH(Build(long_quaternion), "\\|q\\|");
  const std::vector<TimedPose> nan_time = {{std::nan(""), Pose{}}};
  EXPECT_DEATH(Build(nan_time), "check failed");
}

// A scratch directory per test, removed at the end.
class ReadPoseTrackTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rassl_pose_track_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path Write(const std::string& text) const {
    const fs::path path = dir_ / "poses.jsonl";
    std::ofstream(path) << text;
    return path;
  }

  // ReadPoseTrack's message for a file holding `text` ("" if accepted).
  std::string ReadError(const std::string& text) const {
    try {
      ReadPoseTrack(Write(text));
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }

  // The message for a file whose first line is valid and second is `second`.
  std::string SecondLineError(const std::string& second) const {
    return ReadError(Line(0.0) + "\n" + second + "\n");
  }

  static std::string Line(double time, const std::string& position = "[1, 2, 0.6]",
                          const std::string& orientation = "[1, 0, 0, 0]") {
    return R"({"time": )" + std::to_string(time) + R"(, "array": {"position": )" + position +
           R"(, "orientation": )" + orientation + "}}";
  }

  fs::path dir_;
};

// As `rassl simulate` writes them (shared/spec/interfaces.md).
const std::string kTruthLine =
    R"({"schema": "rassl.truth/1", "frame": 0, "time": 0.5,)"
    R"( "array": {"position": [1.0, 2.0, 0.6], "orientation": [0, 0, 0, 2]},)"
    R"( "sources": [{"id": 0, "position": [4.2, 5.1, 1.2], "active": true}],)"
    R"( "paths": [{"source": 0, "order": 1, "length": 6.31,)"
    R"( "points": [[1.0, 2.0, 0.6], [3.1, 4.0, 3.0], [4.2, 5.1, 1.2]],)"
    R"( "surfaces": ["ceiling"], "direction": [0.41, 0.44, 0.79],)"
    R"( "energy": 0.027, "delay": 0.01840}]})";
const std::string kObservationLine =
    R"({"schema": "rassl.observation/1", "frame": 1, "time": 1.5,)"
    R"( "array": {"position": [3.0, 2.0, 0.6], "orientation": [1, 0, 0, 0]},)"
    R"( "signals": [{"direction": [0.71, 0.70, 0.05], "energy": 0.82, "frequency": 3150.0}]})";

TEST_F(ReadPoseTrackTest, ReadsTruthAndObservationLinesAsTheyAre) {
  const PoseTrack track = ReadPoseTrack(Write(kTruthLine + "\n\n" + kObservationLine + "\n"));
  ASSERT_EQ(track.poses().size(), 2u);
  EXPECT_EQ(track.poses()[0].time, 0.5);
  EXPECT_EQ(track.poses()[0].world_T_array.position, Eigen::Vector3d(1.0, 2.0, 0.6));
  // [0, 0, 0, 2] is normalised to a half-turn about z.
  EXPECT_EQ(track.poses()[0].world_T_array.orientation.coeffs(), Eigen::Vector4d(0, 0, 1, 0));
  EXPECT_EQ(track.poses()[1].time, 1.5);
  EXPECT_EQ(track.poses()[1].world_T_array.position, Eigen::Vector3d(3.0, 2.0, 0.6));
  EXPECT_LT((track.At(1.0).position - Eigen::Vector3d(2.0, 2.0, 0.6)).norm(), kTolerance);
}

TEST_F(ReadPoseTrackTest, OtherKeysAreReadAsJsonButNotKept) {
  // Only time and array are built (a truth line's paths are most of it); the
  // rest must still be JSON, an out-of-range number there is no error, and a
  // nested "time" or "array" does not stand for the line's.
  const std::string line = Line(2.0);
  const std::string extra = line.substr(0, line.size() - 1) +
                            R"(, "paths": [{"time": 9, "array": 1e999}], "n": {"time": "x"}})";
  const PoseTrack track = ReadPoseTrack(Write(extra + "\n"));
  ASSERT_EQ(track.poses().size(), 1u);
  EXPECT_EQ(track.poses()[0].time, 2.0);
  EXPECT_EQ(track.poses()[0].world_T_array.position, Eigen::Vector3d(1, 2, 0.6));
  EXPECT_THAT(SecondLineError(line.substr(0, line.size() - 1) + R"(, "paths": [1, }})"),
              HasSubstr("poses.jsonl:2: not JSON"));
}

TEST_F(ReadPoseTrackTest, AcceptsEqualTimesAndWindowsLineEnds) {
  const PoseTrack track = ReadPoseTrack(Write(Line(0) + "\r\n" + Line(0) + "\r\n" + Line(1)));
  EXPECT_EQ(track.poses().size(), 3u);
}

TEST_F(ReadPoseTrackTest, RefusesAMissingFile) {
  EXPECT_THROW(ReadPoseTrack(dir_ / "nowhere.jsonl"), Error);
  try {
    ReadPoseTrack(dir_ / "nowhere.jsonl");
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("nowhere.jsonl: no such file (a pose file was meant)"));
  }
}

TEST_F(ReadPoseTrackTest, CapLineLengthIsRefusedWithTheCapNamed) {
  // A line of 5 MiB (one huge unknown key) is refused without being parsed.
  const std::string line = Line(1.0);
  const std::string huge =
      line.substr(0, line.size() - 1) + ", \"pad\": \"" + std::string(5 << 20, 'x') + "\"}";
  EXPECT_THAT(ReadError(Line(0.0) + "\n" + huge + "\n"),
              HasSubstr("poses.jsonl:2: the line is longer than 4194304 bytes (4 MiB)"));
  // Just under the cap is read.
  const std::string big =
      line.substr(0, line.size() - 1) + ", \"pad\": \"" + std::string(4 << 19, 'x') + "\"}";
  EXPECT_EQ(ReadError(Line(0.0) + "\n" + big + "\n"), "");
}

TEST_F(ReadPoseTrackTest, MessageAFolderIsNamed) {
  try {
    ReadPoseTrack(dir_);
    FAIL() << "a folder was read";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(dir_.string() + ": is a folder, not a pose file"));
  }
}

TEST_F(ReadPoseTrackTest, RefusesAFileWithNoPose) {
  EXPECT_THAT(ReadError(""), HasSubstr("poses.jsonl: no pose"));
  EXPECT_THAT(ReadError("\n  \n"), HasSubstr("poses.jsonl: no pose"));
}

TEST_F(ReadPoseTrackTest, RefusesALineThatIsNotJson) {
  EXPECT_THAT(SecondLineError(R"({"time": 1.0, "array": )"), HasSubstr("poses.jsonl:2: not JSON"));
  EXPECT_THAT(SecondLineError("[1, 2]"),
              HasSubstr("poses.jsonl:2: the line must be a JSON object"));
}

TEST_F(ReadPoseTrackTest, RefusesAMissingTimeOrArray) {
  EXPECT_THAT(SecondLineError(R"({"array": {"position": [0, 0, 0], "orientation": [1, 0, 0, 0]}})"),
              HasSubstr("poses.jsonl:2: time is missing"));
  EXPECT_THAT(SecondLineError(R"({"time": 1.0})"), HasSubstr("poses.jsonl:2: array is missing"));
  EXPECT_THAT(SecondLineError(R"({"time": 1.0, "array": {"orientation": [1, 0, 0, 0]}})"),
              HasSubstr("poses.jsonl:2: array.position is missing"));
  EXPECT_THAT(SecondLineError(R"({"time": 1.0, "array": {"position": [0, 0, 0]}})"),
              HasSubstr("poses.jsonl:2: array.orientation is missing"));
}

TEST_F(ReadPoseTrackTest, RefusesIllTypedKeys) {
  EXPECT_THAT(SecondLineError(R"({"time": "1.0", "array": {}})"),
              HasSubstr("poses.jsonl:2: time must be a number, got string"));
  EXPECT_THAT(SecondLineError(R"({"time": 1.0, "array": [1, 2, 3]})"),
              HasSubstr("poses.jsonl:2: array must be an object"));
  EXPECT_THAT(SecondLineError(Line(1.0, "[1, 2]")),
              HasSubstr("poses.jsonl:2: array.position must be an array of 3 numbers"));
  EXPECT_THAT(SecondLineError(Line(1.0, "[1, 2, 3]", "[1, 0, 0]")),
              HasSubstr("poses.jsonl:2: array.orientation must be an array of 4 numbers"));
  EXPECT_THAT(SecondLineError(Line(1.0, "[1, 2, true]")),
              HasSubstr("poses.jsonl:2: array.position must be a number, got boolean"));
}

TEST_F(ReadPoseTrackTest, RefusesANonFiniteTimeOrPosition) {
  EXPECT_THAT(SecondLineError(R"({"time": 1e999, "array": {}})"),
              HasSubstr("poses.jsonl:2: time is not finite"));
  EXPECT_THAT(SecondLineError(Line(1.0, "[1, -1e999, 3]")),
              HasSubstr("poses.jsonl:2: array.position is not finite"));
}

TEST_F(ReadPoseTrackTest, RefusesAZeroOrNonFiniteQuaternionAndNormalisesAHugeOne) {
  EXPECT_THAT(SecondLineError(Line(1.0, "[1, 2, 3]", "[0, 0, 0, 0]")),
              HasSubstr("poses.jsonl:2: array.orientation is zero"));
  EXPECT_THAT(SecondLineError(Line(1.0, "[1, 2, 3]", "[1, 0, 1e999, 0]")),
              HasSubstr("poses.jsonl:2: array.orientation is not finite"));
  // Huge but finite components are normalised without overflow (the norm of
  // [1e308, 1e308, 0, 0] was refused as too large; a hostile sweep found the
  // simulator writing such a quaternion as zero).
  EXPECT_EQ(SecondLineError(Line(1.0, "[1, 2, 3]", "[1e308, 1e308, 0, 0]")), "");
  const PoseTrack track = ReadPoseTrack(
      Write(Line(0.0) + "\n" + Line(1.0, "[1, 2, 3]", "[1e308, 1e308, 0, 0]") + "\n"));
  EXPECT_NEAR(track.At(1.0).orientation.w(), std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(track.At(1.0).orientation.x(), std::sqrt(0.5), 1e-15);
}

TEST_F(ReadPoseTrackTest, RefusesTimeGoingBackwards) {
  EXPECT_THAT(ReadError(Line(0.0) + "\n" + Line(2.0) + "\n\n" + Line(1.5) + "\n"),
              HasSubstr("poses.jsonl:4: time goes backwards: 1.5 s follows 2 s"));
}

}  // namespace
}  // namespace rassl
