// Scenario reading from text built in the test: defaults are applied, and
// every bad input of bad-input.md's "scenario file" row is refused with the
// file, the line and the key in the message.
#include "sim/scenario/scenario.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "sim/scenario/presets.h"

namespace rassl::sim {
namespace {

using ::testing::HasSubstr;

const char* const kFile = "scenes/test/bad.toml";

// The smallest valid scenario; line numbers matter to the tests below.
const char* const kMinimal =
    "mesh = \"room.obj\"\n"          // 1
    "duration = 2.0\n"               // 2
    "\n"                             // 3
    "[[sources]]\n"                  // 4
    "position = [1.0, 1.0, 1.0]\n"   // 5
    "\n"                             // 6
    "[array]\n"                      // 7
    "position = [2.0, 2.0, 1.0]\n";  // 8

// Parses `text` expecting a rassl::Error at `line` whose message holds
// every one of `fragments` (the key path, and what is wrong).
void ExpectRefused(const std::string& text, long line, const std::vector<std::string>& fragments) {
  try {
    ParseScenario(text, kFile, /*check_files=*/false);
    ADD_FAILURE() << "accepted:\n" << text;
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), kFile) << e.what();
    EXPECT_EQ(e.line(), line) << e.what() << "\nfor:\n" << text;
    EXPECT_THAT(std::string(e.what()), HasSubstr(std::string(kFile) + ":")) << e.what();
    for (const std::string& fragment : fragments) {
      EXPECT_THAT(std::string(e.what()), HasSubstr(fragment)) << "for:\n" << text;
    }
  }
}

TEST(Scenario, DefaultsAreApplied) {
  const Scenario s = ParseScenario(kMinimal, kFile, false);
  EXPECT_EQ(s.name, "bad");
  EXPECT_EQ(s.file, kFile);
  EXPECT_EQ(s.mesh, std::filesystem::path("scenes/test/room.obj"));
  EXPECT_EQ(s.frame_rate, 10.0);
  EXPECT_EQ(s.max_order, 4);
  EXPECT_EQ(s.seed, 1u);
  EXPECT_EQ(s.air.conditions.temperature_c, 20.0);
  EXPECT_EQ(s.air.conditions.relative_humidity, 50.0);
  EXPECT_EQ(s.air.conditions.pressure_kpa, 101.325);
  EXPECT_FALSE(s.air.speed_of_sound.has_value());
  EXPECT_EQ(SpeedOfSound(s.air), rassl::SpeedOfSound(s.air.conditions));
  const Scenario fixed_c =
      ParseScenario(std::string(kMinimal) + "[air]\nspeed_of_sound = 340.0\n", kFile, false);
  EXPECT_EQ(SpeedOfSound(fixed_c.air), 340.0);
  EXPECT_TRUE(s.air.absorption);
  EXPECT_TRUE(s.materials.empty());
  EXPECT_FALSE(s.default_absorption.has_value());
  ASSERT_EQ(s.sources.size(), 1u);
  EXPECT_EQ(s.sources[0].name, "source0");
  EXPECT_EQ(s.sources[0].frequency, 3150.0);
  EXPECT_EQ(s.sources[0].power, 1.0);
  EXPECT_EQ(s.sources[0].schedule.kind, SignalSchedule::Kind::kContinuous);
  ASSERT_EQ(s.array.size(), 1u);
  EXPECT_EQ(s.array[0].pose.orientation.coeffs(), Eigen::Quaterniond::Identity().coeffs());
  EXPECT_TRUE(s.windows.empty());
  // The front end defaults to "paper", the map model to "slam".
  const FrontEndSpec paper = *FrontEndPreset("paper");
  EXPECT_EQ(s.front_end.preset, "paper");
  EXPECT_EQ(s.front_end.max_directions, paper.max_directions);
  EXPECT_EQ(s.front_end.angular_noise_deg, paper.angular_noise_deg);
  EXPECT_EQ(s.front_end.clutter_rate, paper.clutter_rate);
  const MapModelSpec slam = *MapModelPreset("slam");
  EXPECT_EQ(s.map.preset, "slam");
  EXPECT_EQ(s.map.resolution, slam.resolution);
  EXPECT_EQ(s.map.hole_rate, slam.hole_rate);
  EXPECT_EQ(s.map.pose_error_angle_deg, slam.pose_error_angle_deg);
}

TEST(Scenario, MeshUpAndUnitScaleAreReadStrictly) {
  const Scenario plain = ParseScenario(kMinimal, kFile, false);
  EXPECT_EQ(plain.mesh_frame.up, 'z');
  EXPECT_EQ(plain.mesh_frame.unit_scale, 1.0);
  const Scenario scan = ParseScenario(
      "mesh_up = \"y\"\nmesh_unit_scale = 0.001\n" + std::string(kMinimal), kFile, false);
  EXPECT_EQ(scan.mesh_frame.up, 'y');
  EXPECT_EQ(scan.mesh_frame.unit_scale, 0.001);
  ExpectRefused("mesh_up = \"up\"\n" + std::string(kMinimal), 1, {"mesh_up", "\"y\""});
  ExpectRefused("mesh_up = 2\n" + std::string(kMinimal), 1, {"mesh_up"});
  ExpectRefused("mesh_unit_scale = 0.0\n" + std::string(kMinimal), 1, {"mesh_unit_scale"});
  ExpectRefused("mesh_unit_scale = -1.0\n" + std::string(kMinimal), 1, {"mesh_unit_scale"});
  ExpectRefused("mesh_units = 0.001\n" + std::string(kMinimal), 1, {"mesh_units: unknown key"});
}

TEST(Scenario, PresetOverridesAreAppliedAndRecorded) {
  const Scenario s = ParseScenario(std::string(kMinimal) +
                                       "[front_end]\npreset = \"ideal\"\nangular_noise_deg = 3\n"
                                       "max_directions = 2\n[map]\npreset = \"ideal\"\n"
                                       "resolution = 0.05\n",
                                   kFile, false);
  EXPECT_EQ(s.front_end.preset, "ideal");
  EXPECT_EQ(s.front_end.angular_noise_deg, 3.0);
  EXPECT_EQ(s.front_end.max_directions, 2);
  EXPECT_EQ(s.front_end.miss_probability, 0.0);
  EXPECT_THAT(s.front_end.overrides, ::testing::ElementsAre("max_directions", "angular_noise_deg"));
  EXPECT_EQ(s.map.preset, "ideal");
  EXPECT_EQ(s.map.resolution, 0.05);
  EXPECT_EQ(s.map.jitter, 0.0);
  EXPECT_THAT(s.map.overrides, ::testing::ElementsAre("resolution"));
}

TEST(Scenario, MaterialsTakeOneValueOrSevenBandsAndADefault) {
  const Scenario s = ParseScenario(
      std::string(kMinimal) +
          "[materials]\nfloor = 0.2\nwalls = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]\ndefault = 0.05\n",
      kFile, false);
  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_EQ(FindAbsorption(s, "floor")->at(6), 0.2);
  EXPECT_EQ(FindAbsorption(s, "walls")->at(3), 0.4);
  EXPECT_EQ(FindAbsorption(s, "unlisted")->at(0), 0.05);
  // The representative frequency picks the nearest octave band.
  const std::array<double, 7> bands = *FindAbsorption(s, "walls");
  EXPECT_EQ(AbsorptionAt(bands, 1000.0), 0.4);
  EXPECT_EQ(AbsorptionAt(bands, 3150.0), 0.6);  // log2(3150/125) = 4.66: the 4 kHz band
  EXPECT_EQ(AbsorptionAt(bands, 20.0), 0.1);
  EXPECT_EQ(AbsorptionAt(bands, 20000.0), 0.7);
}

TEST(Scenario, ScheduleFormsAreRead) {
  const std::string base =
      "mesh = \"room.obj\"\nduration = 20.0\n[array]\nposition = [2.0, 2.0, 1.0]\n"
      "[[sources]]\nposition = [1.0, 1.0, 1.0]\n";
  const Scenario periodic = ParseScenario(
      base + "schedule = { period = { on = 2.0, off = 3.0, start = 1.0 } }\n", kFile, false);
  EXPECT_EQ(periodic.sources[0].schedule.kind, SignalSchedule::Kind::kPeriodic);
  EXPECT_EQ(periodic.sources[0].schedule.on_duration, 2.0);
  EXPECT_EQ(periodic.sources[0].schedule.off_duration, 3.0);
  EXPECT_EQ(periodic.sources[0].schedule.start, 1.0);
  const Scenario intervals =
      ParseScenario(base + "schedule = { intervals = [[0.0, 1.5], [4, 9]] }\n", kFile, false);
  EXPECT_EQ(intervals.sources[0].schedule.kind, SignalSchedule::Kind::kIntervals);
  EXPECT_THAT(intervals.sources[0].schedule.intervals,
              ::testing::ElementsAre(std::pair(0.0, 1.5), std::pair(4.0, 9.0)));
  // Refused forms, at the schedule's line (7).
  ExpectRefused(base + "schedule = \"sometimes\"\n", 7, {"sources[0].schedule", "\"sometimes\""});
  ExpectRefused(base + "schedule = { intervals = [[2.0, 1.0]] }\n", 7,
                {"sources[0].schedule.intervals[0][1]", "end must be > begin"});
  ExpectRefused(base + "schedule = { intervals = [[0, 5], [4, 9]] }\n", 7,
                {"sources[0].schedule.intervals[1][0]", "overlap"});
  ExpectRefused(base + "schedule = { period = { on = 0.0, off = 1.0 } }\n", 7,
                {"sources[0].schedule.period.on", "must be > 0"});
  ExpectRefused(base + "schedule = { period = { on = 0.001, off = 0.001 } }\n", 7,
                {"sources[0].schedule.period.off", "on + off must be >= 0.01 s"});
  ExpectRefused(base + "schedule = { period = { on = 1.0 } }\n", 7,
                {"sources[0].schedule.period.off", "missing required key"});
}

TEST(Scenario, ArrayTrajectoryIsReadAndQuaternionsNormalised) {
  const Scenario s = ParseScenario(
      "mesh = \"room.obj\"\nduration = 4.0\n[[sources]]\nposition = [1.0, 1.0, 1.0]\n"
      "[array]\ntrajectory = [\n"
      "  { time = 0.0, position = [2.0, 2.0, 1.0], orientation = [2.0, 0.0, 0.0, 0.0] },\n"
      "  { time = 4.0, position = [3.0, 2.0, 1.0], orientation = [0.0, 0.0, 0.0, 3.0] },\n"
      "]\n",
      kFile, false);
  ASSERT_EQ(s.array.size(), 2u);
  EXPECT_EQ(s.array[0].pose.orientation.w(), 1.0);
  EXPECT_EQ(s.array[1].pose.orientation.z(), 1.0);
  EXPECT_EQ(s.array[1].pose.position, Eigen::Vector3d(3.0, 2.0, 1.0));
  // Huge finite components: the norm overflowed and the outputs carried
  // [0, 0, 0, 0] (a hostile sweep); now the same rotation as [1, 1, 0, 0].
  const Scenario huge = ParseScenario(
      "mesh = \"room.obj\"\nduration = 4.0\n[[sources]]\nposition = [1.0, 1.0, 1.0]\n"
      "[array]\nposition = [2.0, 2.0, 1.0]\norientation = [1e308, 1e308, 0.0, 0.0]\n",
      kFile, false);
  EXPECT_NEAR(huge.array[0].pose.orientation.w(), std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(huge.array[0].pose.orientation.x(), std::sqrt(0.5), 1e-15);
}

// ---- One test per row entry of bad-input.md "scenario file".

TEST(ScenarioBadInput, UnknownTopLevelKeyNamesFileLineAndKey) {
  std::string text = kMinimal;
  text.insert(text.find("\n[[sources]]"), "\nduraton = 3.0");  // line 4
  ExpectRefused(text, 4, {"duraton: unknown key"});
}

TEST(ScenarioBadInput, UnknownNestedKeyNamesItsFullPath) {
  ExpectRefused(std::string(kMinimal) + "orientaton = [1.0, 0.0, 0.0, 0.0]\n", 9,
                {"array.orientaton: unknown key"});
  ExpectRefused(std::string(kMinimal) + "[[sources]]\nposition = [1.0, 1.5, 1.0]\nnmae = \"b\"\n",
                11, {"sources[1].nmae: unknown key"});
  ExpectRefused(
      "mesh = \"room.obj\"\nduration = 2.0\n[array]\nposition = [2.0, 2.0, 1.0]\n"
      "[[sources]]\ntrajectory = [\n  { time = 0.0, position = [1.0, 1.0, 1.0], speed = 2 },\n]\n",
      7, {"sources[0].trajectory[0].speed: unknown key"});
  ExpectRefused(std::string(kMinimal) + "[air]\ntemperature = 20.0\n", 10,
                {"air.temperature: unknown key"});
}

TEST(ScenarioBadInput, MissingRequiredKeyIsNamed) {
  // Top level: the root table has no line of its own.
  std::string text = kMinimal;
  text.replace(text.find("duration = 2.0"), 14, "frame_rate = 2.0");
  try {
    ParseScenario(text, kFile, false);
    ADD_FAILURE() << "accepted a scenario without duration";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("duration: missing required key"));
    EXPECT_EQ(e.file(), kFile);
    EXPECT_EQ(e.line(), 0);
  }
  // Nested: the line of the table that lacks the key.
  ExpectRefused(
      "mesh = \"m.obj\"\nduration = 2.0\n[array]\nposition = [2.0, 2.0, 1.0]\n"
      "[[sources]]\ntrajectory = [\n  { position = [1.0, 1.0, 1.0] },\n]\n",
      7, {"sources[0].trajectory[0].time: missing required key"});
  ExpectRefused("mesh = \"m.obj\"\nduration = 2.0\n[array]\nposition = [2.0, 2.0, 1.0]\n", 0,
                {"sources: missing required key"});
  ExpectRefused(
      "mesh = \"m.obj\"\nduration = 2.0\n[[sources]]\nposition = [1.0, 1.0, 1.0]\n"
      "[array]\norientation = [1.0, 0.0, 0.0, 0.0]\n",
      5, {"array: give exactly one of position or trajectory"});
}

TEST(ScenarioBadInput, WrongTypeIsNamedWithItsValue) {
  std::string text = kMinimal;
  text.replace(text.find("duration = 2.0"), 14, "duration = \"2 s\"");
  ExpectRefused(text, 2, {"duration: expected a number, got a string", "(\"2 s\")"});
  ExpectRefused("max_order = 2.5\n" + std::string(kMinimal), 1, {"max_order", "integer"});
  ExpectRefused(std::string(kMinimal).replace(std::string(kMinimal).find("[1.0, 1.0, 1.0]"), 15,
                                              "[1.0, 1.0]"),
                5, {"sources[0].position: expected 3 elements"});
  ExpectRefused(std::string(kMinimal) + "[air]\nabsorption = 1\n", 10,
                {"air.absorption: expected true or false"});
}

TEST(ScenarioBadInput, AbsorptionOutsideUnitIntervalIsRefused) {
  ExpectRefused(std::string(kMinimal) + "[materials]\nfloor = 1.5\n", 10,
                {"materials.floor: must be in [0, 1]", "(1.5)"});
  ExpectRefused(
      std::string(kMinimal) + "[materials]\nwalls = [0.1, 0.1, -0.01, 0.1, 0.1, 0.1, 0.1]\n", 10,
      {"materials.walls[2]: must be in [0, 1]", "(-0.01)"});
  ExpectRefused(std::string(kMinimal) + "[materials]\nwalls = [0.1, 0.1]\n", 10,
                {"materials.walls: expected 7 elements"});
}

TEST(ScenarioBadInput, ReflectionOrderNegativeOrAboveCapIsRefused) {
  ExpectRefused("max_order = -1\n" + std::string(kMinimal), 1, {"max_order: must be in [0, 8]"});
  ExpectRefused("max_order = " + std::to_string(kMaxReflectionOrder + 1) + "\n" + kMinimal, 1,
                {"max_order: must be in [0, 8]", "(9)"});
  EXPECT_EQ(ParseScenario("max_order = 0\n" + std::string(kMinimal), kFile, false).max_order, 0);
  EXPECT_EQ(ParseScenario("max_order = 8\n" + std::string(kMinimal), kFile, false).max_order, 8);
}

TEST(ScenarioBadInput, TrajectoryTimesNotIncreasingAreRefused) {
  const std::string head =
      "mesh = \"m.obj\"\nduration = 9.0\n[array]\nposition = [2.0, 2.0, 1.0]\n"
      "[[sources]]\ntrajectory = [\n  { time = 0.0, position = [1.0, 1.0, 1.0] },\n";
  ExpectRefused(head +
                    "  { time = 3.0, position = [1.0, 2.0, 1.0] },\n"
                    "  { time = 3.0, position = [1.0, 3.0, 1.0] },\n]\n",
                9, {"sources[0].trajectory[2].time: times must increase strictly", "(3)"});
  ExpectRefused(head + "  { time = -1.0, position = [1.0, 2.0, 1.0] },\n]\n", 8,
                {"sources[0].trajectory[1].time", "(-1)"});
  // The array's trajectory too.
  ExpectRefused(
      "mesh = \"m.obj\"\nduration = 9.0\n[[sources]]\nposition = [1.0, 1.0, 1.0]\n"
      "[array]\ntrajectory = [\n  { time = 5.0, position = [2.0, 2.0, 1.0] },\n"
      "  { time = 4.0, position = [2.0, 2.0, 1.0] },\n]\n",
      8, {"array.trajectory[1].time: times must increase strictly"});
}

TEST(ScenarioBadInput, NanAndInfinityAreRefused) {
  std::string text = kMinimal;
  ExpectRefused(std::string(text).replace(text.find("2.0\n"), 3, "nan"), 2,
                {"duration: must be finite", "nan"});
  ExpectRefused(std::string(text).replace(text.find("[1.0, 1.0, 1.0]"), 15, "[1.0, inf, 1.0]"), 5,
                {"sources[0].position[1]: must be finite", "inf"});
  ExpectRefused(text + "[air]\ntemperature_c = -inf\n", 10, {"air.temperature_c: must be finite"});
  ExpectRefused(text + "orientation = [nan, 0.0, 0.0, 0.0]\n", 9,
                {"array.orientation[0]: must be finite"});
  ExpectRefused(text + "[materials]\nfloor = nan\n", 10, {"materials.floor: must be finite"});
}

TEST(ScenarioBadInput, ImpossibleValuesAreRefused) {
  const std::string text = kMinimal;
  ExpectRefused(std::string(text).replace(text.find("2.0\n"), 3, "0.0"), 2,
                {"duration: must be > 0"});
  ExpectRefused("frame_rate = -4\n" + text, 1, {"frame_rate: must be > 0", "(-4)"});
  ExpectRefused("seed = -1\n" + text, 1, {"seed: must be >= 0"});
  ExpectRefused("frame_rate = 5000\n" + text, 1, {"frame_rate: must be in [0, 1000]"});
  ExpectRefused(std::string(text).replace(text.find("2.0\n"), 3, "1e9"), 2,
                {"duration: must be in [0, 86400]"});
  ExpectRefused("frame_rate = 500\n" + std::string(text).replace(text.find("2.0\n"), 3, "80000"), 1,
                {"frame_rate: duration x frame_rate must be <= 1e+07 frames"});
  ExpectRefused(text + "orientation = [0.0, 0.0, 0.0, 0.0]\n", 9,
                {"array.orientation: quaternion", "must not be zero"});
  ExpectRefused(text + "[front_end]\nmiss_probability = 1.5\n", 10,
                {"front_end.miss_probability: must be in [0, 1]"});
  ExpectRefused(text + "[front_end]\npreset = \"fancy\"\n", 10, {"front_end.preset", "\"fancy\""});
  // Found by a hostile sweep (each aborted later, in the front-end model,
  // the observation writer or the WAV writer, or ran out of memory).
  ExpectRefused(text + "[front_end]\nenergy_noise_db = 1e308\n", 10,
                {"front_end.energy_noise_db: must be in [0, 60]"});
  ExpectRefused(text + "[front_end]\nclutter_rate = 1e9\n", 10,
                {"front_end.clutter_rate: must be in [0, 100]"});
  std::string with_power = text;
  with_power.insert(with_power.find("\n\n[array]"), "\npower = 1e200");
  ExpectRefused(with_power, 6, {"sources[0].power: must be in (0, 1e+12]"});
  ExpectRefused(text + "[audio]\nsample_rate = 16000.5\n", 10,
                {"audio.sample_rate: must be a whole number", "(16000.5)"});
  ExpectRefused(text + "[map]\nresolution = 0.0\n", 10, {"map.resolution: must be in"});
  // 1 mm was inside the documented range, then refused by the voxelizer
  // without file or line (issue 11): the range now starts at 1 cm.
  ExpectRefused(text + "[map]\nresolution = 0.001\n", 10,
                {"map.resolution: must be in [0.01, 10]", "(0.001)"});
  ExpectRefused(text + "[map]\nhole_rate = 2.0\n", 10, {"map.hole_rate: must be in [0, 1]"});
  ExpectRefused(text + "[map]\npose_error_position = 1000.0\n", 10,
                {"map.pose_error_position: must be in [0, 10]"});
  ExpectRefused(text + "[air]\nspeed_of_sound = 1e-3\n", 10,
                {"air.speed_of_sound: must be in [100, 5000]"});
  ExpectRefused(text + "[air]\nrelative_humidity = 120.0\n", 10,
                {"air.relative_humidity: must be in [0, 100]"});
  std::string with_frequency = text;
  with_frequency.insert(with_frequency.find("\n\n[array]"), "\nfrequency = 0.0");
  ExpectRefused(with_frequency, 6, {"sources[0].frequency: must be > 0"});
  ExpectRefused(text + "[[windows]]\nname = \"w\"\nbegin = 1.0\nend = 1.0\n", 12,
                {"windows[0].end: end must be > begin"});
  ExpectRefused(text + "[[windows]]\nname = \"w\"\nbegin = 0.0\nend = 5.0\n", 12,
                {"windows[0].end: must be in [0, 2]"});
  // A trajectory wholly after the run is never sampled.
  ExpectRefused(
      "mesh = \"m.obj\"\nduration = 2.0\n[array]\nposition = [2.0, 2.0, 1.0]\n"
      "[[sources]]\ntrajectory = [\n  { time = 5.0, position = [1.0, 1.0, 1.0] },\n]\n",
      6, {"sources[0].trajectory: no waypoint time in [0, duration"});
  // Two sources of one name.
  ExpectRefused(text + "[[sources]]\nname = \"source0\"\nposition = [1.0, 1.5, 1.0]\n", 9,
                {"sources[1].name: duplicate source name"});
}

TEST(ScenarioBadInput, TomlSyntaxErrorIsPlaced) {
  ExpectRefused("max_order = = 3\n" + std::string(kMinimal), 1, {"TOML syntax"});
  ExpectRefused("duration = 3.0\n" + std::string(kMinimal), 3, {"TOML syntax"});
}

TEST(ScenarioBadInput, MissingMeshFileIsRefusedAtTheMeshLine) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("rassl_scenario_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / "s.toml";
  std::ofstream(file) << kMinimal;
  try {
    LoadScenario(file);
    ADD_FAILURE() << "accepted a scenario whose mesh does not exist";
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), file.string());
    EXPECT_EQ(e.line(), 1);
    EXPECT_THAT(std::string(e.what()), HasSubstr("mesh: no such file"));
  }
  // With the mesh present it loads, and the path is resolved beside it.
  std::ofstream(dir / "room.obj") << "v 0 0 0\n";
  EXPECT_EQ(LoadScenario(file).mesh, dir / "room.obj");
  std::filesystem::remove_all(dir);
  // A scenario file that does not exist.
  EXPECT_THROW(LoadScenario(dir / "nowhere.toml"), Error);
}

// ---- [audio] and [sources.sound].

TEST(ScenarioAudio, AbsentAudioAndDefaultsAreApplied) {
  const Scenario none = ParseScenario(kMinimal, kFile, false);
  EXPECT_FALSE(none.audio.has_value());
  EXPECT_EQ(none.sources[0].sound.kind, SoundSpec::Kind::kClap);
  EXPECT_EQ(none.sources[0].sound.duration, 0.01);
  EXPECT_EQ(none.sources[0].sound.level, 1.0);
  const Scenario s = ParseScenario(std::string(kMinimal) + "[audio]\n", kFile, false);
  ASSERT_TRUE(s.audio.has_value());
  EXPECT_EQ(s.audio->sample_rate, 16000.0);
  EXPECT_EQ(s.audio->snr_db, 20.0);
  EXPECT_TRUE(s.audio->reverb_tail);
  EXPECT_TRUE(s.audio->microphones.empty());
  const Scenario tone =
      ParseScenario(std::string(kMinimal) + "[sources.sound]\nkind = \"tone\"\n", kFile, false);
  EXPECT_EQ(tone.sources[0].sound.kind, SoundSpec::Kind::kTone);
  EXPECT_EQ(tone.sources[0].sound.duration, 0.05);
}

TEST(ScenarioAudio, EveryKeyIsRead) {
  const Scenario s =
      ParseScenario(std::string(kMinimal) +
                        "[sources.sound]\nkind = \"file\"\nlevel = 0.5\nfile = \"sounds/a.wav\"\n"
                        "[audio]\nsample_rate = 48000\nsnr_db = 35.5\nreverb_tail = false\n"
                        "microphones = [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0]]\n",
                    kFile, false);
  EXPECT_EQ(s.sources[0].sound.kind, SoundSpec::Kind::kFile);
  EXPECT_EQ(s.sources[0].sound.level, 0.5);
  EXPECT_EQ(s.sources[0].sound.file, std::filesystem::path("scenes/test/sounds/a.wav"));
  ASSERT_TRUE(s.audio.has_value());
  EXPECT_EQ(s.audio->sample_rate, 48000.0);
  EXPECT_EQ(s.audio->snr_db, 35.5);
  EXPECT_FALSE(s.audio->reverb_tail);
  ASSERT_EQ(s.audio->microphones.size(), 3u);
  EXPECT_EQ(s.audio->microphones[1], Eigen::Vector3d(0.1, 0.0, 0.0));
  const Scenario clap = ParseScenario(
      std::string(kMinimal) + "[sources.sound]\nkind = \"clap\"\nduration = 0.02\n", kFile, false);
  EXPECT_EQ(clap.sources[0].sound.duration, 0.02);
}

TEST(ScenarioBadInput, CapAudioSamplesIsRefusedWithTheCapNamed) {
  // A day at 192 kHz on 8 microphones is 1.3e11 samples: refused where it
  // is read, not by running out of memory.
  std::string day = std::string(kMinimal) + "[audio]\nsample_rate = 192000\n";
  day.replace(day.find("duration = 2.0"), 14, "duration = 86400");
  ExpectRefused(day, 9,
                {"audio: duration 86400 s x sample_rate 192000 Hz x 8 microphones",
                 "more than the 536870912 a recording may have"});
  // 60 s at 48 kHz on 8 is 2.3e7 samples: fine.
  std::string minute = std::string(kMinimal) + "[audio]\nsample_rate = 48000\n";
  minute.replace(minute.find("duration = 2.0"), 14, "duration = 60");
  EXPECT_NO_THROW(ParseScenario(minute, kFile, false));
}

TEST(ScenarioBadInput, BadAudioTablesAreRefused) {
  const std::string audio = std::string(kMinimal) + "[audio]\n";  // [audio] at line 9
  ExpectRefused(audio + "rate = 16000\n", 10, {"audio.rate", "unknown key"});
  ExpectRefused(audio + "sample_rate = 4000\n", 10, {"audio.sample_rate", "[8000, 192000]"});
  ExpectRefused(audio + "sample_rate = 200000\n", 10, {"audio.sample_rate"});
  ExpectRefused(audio + "sample_rate = \"16k\"\n", 10, {"audio.sample_rate", "expected a number"});
  ExpectRefused(audio + "snr_db = nan\n", 10, {"audio.snr_db", "finite"});
  ExpectRefused(audio + "snr_db = 500.0\n", 10, {"audio.snr_db"});
  ExpectRefused(audio + "reverb_tail = 1\n", 10, {"audio.reverb_tail", "true or false"});
  ExpectRefused(audio + "microphones = [[0.0, 0.0, 0.0]]\n", 10, {"audio.microphones", "2 to 64"});
  ExpectRefused(audio + "microphones = [[0.0, 0.0, 0.0], [0.0, 0.0]]\n", 10,
                {"audio.microphones[1]", "3 elements"});
  ExpectRefused(audio + "microphones = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0005]]\n", 10,
                {"audio.microphones[1]", "1 mm"});
  ExpectRefused(audio + "microphones = [[0.0, 0.0, 0.0], [11.0, 0.0, 0.0]]\n", 10,
                {"audio.microphones[1]", "10 m"});
  ExpectRefused(audio + "microphones = [[0.0, 0.0, 0.0], [0.1, 0.0, inf]]\n", 10,
                {"audio.microphones[1][2]", "finite"});
  ExpectRefused("audio = 3\n" + std::string(kMinimal), 1, {"audio", "expected a table"});
}

TEST(ScenarioBadInput, BadSoundTablesAreRefused) {
  const std::string sound = std::string(kMinimal) + "[sources.sound]\n";  // line 9
  ExpectRefused(sound + "kind = \"whistle\"\n", 10, {"sources[0].sound.kind", "clap"});
  ExpectRefused(sound + "kind = 1\n", 10, {"sources[0].sound.kind", "expected a string"});
  ExpectRefused(sound + "loudness = 1.0\n", 10, {"sources[0].sound.loudness", "unknown key"});
  ExpectRefused(sound + "duration = 0.0\n", 10, {"sources[0].sound.duration", "> 0"});
  // The default frame rate is 10 frames/s: a burst lasts at most 0.1 s.
  ExpectRefused(sound + "duration = 0.2\n", 10, {"sources[0].sound.duration", "frame period"});
  ExpectRefused(sound + "level = 0.0\n", 10, {"sources[0].sound.level", "> 0"});
  ExpectRefused(sound + "level = -1.0\n", 10, {"sources[0].sound.level"});
  ExpectRefused(sound + "file = \"a.wav\"\n", 10, {"sources[0].sound.file", "kind = \"file\""});
  ExpectRefused(sound + "kind = \"file\"\n", 9, {"sources[0].sound.file", "missing required key"});
  ExpectRefused(sound + "kind = \"file\"\nfile = \"\"\n", 11, {"sources[0].sound.file"});
  ExpectRefused(sound + "kind = \"file\"\nfile = \"a.wav\"\nduration = 0.01\n", 12,
                {"sources[0].sound.duration", "file source"});
}

TEST(ScenarioBadInput, MissingSoundFileIsRefused) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("rassl_scenario_sound_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string text =
      std::string(kMinimal) + "[sources.sound]\nkind = \"file\"\nfile = \"missing.wav\"\n";
  std::ofstream(dir / "room.obj") << "v 0 0 0\n";
  try {
    ParseScenario(text, dir / "s.toml", /*check_files=*/true);
    ADD_FAILURE() << "accepted a sound file that does not exist";
  } catch (const Error& e) {
    EXPECT_EQ(e.line(), 11) << e.what();
    EXPECT_THAT(std::string(e.what()), HasSubstr("sources[0].sound.file: no such file"));
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rassl::sim
