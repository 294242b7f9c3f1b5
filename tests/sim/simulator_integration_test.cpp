// The simulator assembled from its parts, on the shipped classroom mesh:
// positions are checked against the room (bad-input.md, "room mesh for
// simulation"), every surface needs a material, a path's energy and
// direction follow the documented model, moving sources are recomputed at
// each frame, silent frames are empty, and the seed fixes every bit.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "core/air.h"
#include "core/error.h"
#include "sim/mesh/mesh_builders.h"
#include "sim/mesh/mesh_loader.h"
#include "sim/scenario/scenario.h"
#include "sim/scenario/trajectory.h"
#include "sim/simulator.h"

namespace rassl::sim {
namespace {

using ::testing::HasSubstr;

const std::string kFile = std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/test.toml";

// A classroom scenario with the given source and array lines; materials for
// every surface unless `materials` says otherwise.
std::string ScenarioText(const std::string& source, const std::string& array,
                         const std::string& materials = "default = 0.1\n",
                         const std::string& front_end = "ideal") {
  return "mesh = \"classroom.obj\"\nduration = 2.0\nframe_rate = 4.0\nmax_order = 2\n"
         "seed = 9\n[materials]\n" +
         materials + "[front_end]\npreset = \"" + front_end + "\"\n[map]\npreset = \"ideal\"\n" +
         "[[sources]]\n" + source + "\n[array]\n" + array + "\n";
}

Scenario Parse(const std::string& text) { return ParseScenario(text, kFile); }

void ExpectRefused(const std::string& text, const std::string& fragment) {
  try {
    const Simulator simulator(Parse(text));
    FAIL() << "accepted: " << text;
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("test.toml")) << e.what();
    EXPECT_THAT(e.what(), HasSubstr(fragment)) << e.what();
  }
}

const std::string kArray = "position = [2.0, 2.0, 0.6]";
const std::string kSource = "position = [4.5, 5.0, 1.2]";

TEST(Simulator, MessageAResolutionTooFineForTheMeshNamesFileAndLine) {
  // A 60 x 60 x 20 m hall at 1 cm needs 1.2e8 voxel columns, beyond the
  // voxelizer's cap: refused when the simulator is made, at the key's line,
  // not after the run without a place.
  const auto dir = std::filesystem::temp_directory_path() /
                   ("rassl_simulator_resolution_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  WriteObj(MakeBox(Eigen::Vector3d::Zero(), Eigen::Vector3d(60, 60, 20), "hall", Facing::kInward),
           dir / "hall.obj");
  const std::string text =
      "mesh = \"hall.obj\"\nduration = 1.0\nframe_rate = 4.0\nmax_order = 1\nseed = 9\n"
      "[materials]\ndefault = 0.1\n[map]\npreset = \"ideal\"\nresolution = 0.01\n"
      "[[sources]]\nposition = [30.0, 30.0, 2.0]\n[array]\nposition = [10.0, 10.0, 1.0]\n";
  try {
    const Simulator simulator(ParseScenario(text, dir / "hall.toml"));
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.line(), 10) << e.what();
    EXPECT_THAT(e.what(),
                HasSubstr("hall.toml:10: map.resolution = 0.01 m does not suit the mesh"));
    EXPECT_THAT(e.what(), HasSubstr("voxel columns"));
  }
  // At 0.2 m the same hall is fine.
  const std::string coarse = std::string(text).replace(text.find("0.01"), 4, "0.2");
  EXPECT_NO_THROW(Simulator(ParseScenario(coarse, dir / "hall.toml")));
  std::filesystem::remove_all(dir);
}

TEST(Simulator, YUpMillimetreMeshWithItsKeysSimulatesLikeTheOriginal) {
  // The classroom written y-up in millimetres: refused with a hint without
  // the keys, the original's paths with mesh_up = "y", mesh_unit_scale = 0.001.
  const auto dir = std::filesystem::temp_directory_path() /
                   ("rassl_simulator_frame_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string classroom = std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/classroom.obj";
  TriangleMesh scan = LoadMesh(classroom);
  for (Eigen::Vector3d& v : scan.vertices) v = 1000.0 * Eigen::Vector3d(v.x(), v.z(), -v.y());
  WriteObj(scan, dir / "scan.obj");
  const std::string body = ScenarioText(kSource, kArray);
  const std::string scan_text =
      std::string(body).replace(body.find("classroom.obj"), 13, (dir / "scan.obj").string());
  try {
    const Simulator refused(ParseScenario(scan_text, dir / "scan.toml"));
    ADD_FAILURE() << "accepted a y-up millimetre mesh as z-up metres";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("mesh_unit_scale = 0.001")) << e.what();
  }
  const Simulator original(Parse(body));
  const Simulator fixed(
      ParseScenario("mesh_up = \"y\"\nmesh_unit_scale = 0.001\n" + scan_text, dir / "scan.toml"));
  const auto a = original.Run(1), b = fixed.Run(1);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a[0].truth.paths.size(), b[0].truth.paths.size());
  for (size_t i = 0; i < a[0].truth.paths.size(); ++i) {
    // Lengths from vertices scaled by 1000 and back: rounding of 1e-12 m.
    EXPECT_NEAR(a[0].truth.paths[i].length, b[0].truth.paths[i].length, 1e-9) << "path " << i;
  }
  std::filesystem::remove_all(dir);
}

TEST(Simulator, SourceOutsideTheRoomIsRefused) {
  ExpectRefused(ScenarioText("position = [8.0, 3.0, 1.0]", kArray), "source");
}

TEST(Simulator, SourceInsideAnOccluderIsRefused) {
  // The lectern occupies [5.0, 5.6] x [5.6, 6.1] x [0.002, 1.1].
  ExpectRefused(ScenarioText("position = [5.3, 5.85, 0.5]", kArray), "source");
}

TEST(Simulator, SourceOnASurfaceIsRefused) {
  ExpectRefused(ScenarioText("position = [3.0, 3.0, 0.004]", kArray), "source");
}

TEST(Simulator, ArrayOutsideTheRoomIsRefused) {
  ExpectRefused(ScenarioText(kSource, "position = [3.0, 3.0, -1.0]"), "the array");
}

TEST(Simulator, MovingSourceLeavingTheRoomIsRefused) {
  ExpectRefused(ScenarioText("trajectory = [{ time = 0.0, position = [3.0, 3.0, 1.0] }, "
                             "{ time = 1.0, position = [9.0, 3.0, 1.0] }]",
                             kArray),
                "source");
}

TEST(Simulator, SourceOnTheArrayIsRefused) {
  // Found by a hostile sweep: a direct path of length zero, an infinite
  // energy and an abort in the front-end model. Also a walk through it.
  ExpectRefused(ScenarioText("position = [3.0, 3.0, 1.0]", "position = [3.0, 3.0, 1.0]"),
                "within 0.01 m of the array");
  ExpectRefused(ScenarioText("trajectory = [{ time = 0.0, position = [2.0, 3.0, 1.0] }, "
                             "{ time = 0.5, position = [3.0, 3.0, 1.0] }, "
                             "{ time = 1.0, position = [4.0, 3.0, 1.0] }]",
                             "position = [3.0, 3.0, 1.0]"),
                "within 0.01 m of the array");
}

TEST(SimulatorAudio, SourceOnAMicrophoneIsRefused) {
  const Simulator simulator(Parse(ScenarioText(kSource, kArray)));
  const Eigen::Vector3d source(4.5, 5.0, 1.2);  // kSource's position
  AudioSpec audio;
  audio.microphones = {Eigen::Vector3d(0.1, 0.0, 0.0), Eigen::Vector3d(-0.1, 0.0, 0.0)};
  const Pose array = PoseAt(Parse(ScenarioText(kSource, kArray)).array, 0.0);
  audio.microphones.push_back(array.PointToArray(source));
  try {
    simulator.RenderAudio(1, audio);
    FAIL() << "rendered a microphone on the source";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("within 0.01 m of audio: microphone 2"));
  }
}

TEST(Simulator, SurfaceWithoutMaterialIsRefused) {
  ExpectRefused(ScenarioText(kSource, kArray, "floor = 0.1\n"), "no absorption for surface");
}

// Energy = power * exp(-m L) / (4 pi L^2) for the direct path, and its
// direction in the array frame points at the source.
TEST(Simulator, DirectPathFollowsTheEnergyModelAndPointsAtTheSource) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 0.3, 1.0).normalized()));
  const std::string array = "position = [2.0, 2.0, 0.6]\norientation = [" + std::to_string(q.w()) +
                            ", " + std::to_string(q.x()) + ", " + std::to_string(q.y()) + ", " +
                            std::to_string(q.z()) + "]";
  const Scenario scenario = Parse(ScenarioText(kSource, array));
  const Simulator simulator(scenario);
  const auto frames = simulator.Run(1);
  ASSERT_EQ(frames.size(), 8u);  // 2 s at 4 frames/s

  const Eigen::Vector3d source(4.5, 5.0, 1.2), array_position(2.0, 2.0, 0.6);
  const double length = (source - array_position).norm();
  const Pose& pose = frames[0].truth.world_T_array;
  int direct = 0;
  for (const PathTruth& path : frames[0].truth.paths) {
    if (path.order != 0) continue;
    ++direct;
    // Tolerances: lengths come from double geometry (1e-9 m); the
    // quaternion was written with 6 digits (so 1e-6 in directions).
    EXPECT_NEAR(path.length, length, 1e-9);
    const double m = AirAttenuation(3150.0, scenario.air.conditions);
    EXPECT_NEAR(path.energy, std::exp(-m * length) / (4 * M_PI * length * length), 1e-15);
    EXPECT_NEAR(path.delay, length / SpeedOfSound(scenario.air), 1e-12);
    const Eigen::Vector3d expected = pose.DirectionToArray((source - array_position) / length);
    EXPECT_LT((path.direction_array - expected).norm(), 1e-9);
    EXPECT_LT(
        (pose.DirectionToWorld(path.direction_array) - (source - array_position) / length).norm(),
        1e-9);
  }
  EXPECT_EQ(direct, 1);
  // The ideal front end reports every path, the direct one included.
  EXPECT_EQ(frames[0].observation.signals.size(), frames[0].truth.paths.size());
}

TEST(Simulator, MovingSourceIsRecomputedAtEveryFrame) {
  const Scenario scenario =
      Parse(ScenarioText("trajectory = [{ time = 0.0, position = [3.0, 3.0, 1.0] }, "
                         "{ time = 2.0, position = [5.0, 4.0, 1.5] }]",
                         kArray));
  const Simulator simulator(scenario);
  for (const SimulatedFrame& frame : simulator.Run(1)) {
    const Eigen::Vector3d expected = PositionAt(scenario.sources[0].trajectory, frame.truth.time);
    EXPECT_LT((frame.truth.sources[0].position - expected).norm(), 1e-12);
    ASSERT_FALSE(frame.truth.paths.empty());
    for (const PathTruth& path : frame.truth.paths) {
      EXPECT_LT((path.points.back() - expected).norm(), 1e-9) << "t = " << frame.truth.time;
    }
  }
}

TEST(Simulator, AStillSourceHeardByAnArrayTurningInPlaceHasItsPathsFoundOnce) {
  // The array stays at one position and turns 90 degrees about z over the
  // first second: every frame shares the source's paths (found once, their
  // candidates counted once), and each frame's records are in its own pose.
  const std::string turning =
      "trajectory = [{ time = 0.0, position = [2.0, 2.0, 0.6] }, { time = 1.0, position = "
      "[2.0, 2.0, 0.6], orientation = [0.7071067811865476, 0.0, 0.0, 0.7071067811865476] }]";
  const Simulator simulator(Parse(ScenarioText(kSource, turning)));
  SimulationSummary summary;
  const std::vector<SimulatedFrame> frames = simulator.Run(1, &summary);
  ASSERT_EQ(frames.size(), 8u);
  const std::vector<PathTruth>& first = frames.front().truth.paths;
  ASSERT_FALSE(first.empty());
  for (const SimulatedFrame& frame : frames) {
    ASSERT_EQ(frame.truth.paths.size(), first.size()) << frame.truth.time;
    for (size_t i = 0; i < first.size(); ++i) {
      const PathTruth& path = frame.truth.paths[i];
      EXPECT_EQ(path.length, first[i].length);
      EXPECT_EQ(path.points, first[i].points);
      const Eigen::Vector3d world = (path.points[1] - path.points[0]).normalized();
      EXPECT_LT((path.direction_array - frame.truth.world_T_array.DirectionToArray(world)).norm(),
                1e-12);
    }
  }
  // The last frames are turned by 90 degrees from the first.
  EXPECT_GT((frames.back().truth.paths[0].direction_array - first[0].direction_array).norm(), 0.1);
  // Two frames of the same still scene try as many candidates as all eight
  // (both through the source's image tree, which a single frame would not
  // build).
  std::string two_frames = ScenarioText(kSource, kArray);
  two_frames.replace(two_frames.find("duration = 2.0"), 14, "duration = 0.5");
  SimulationSummary two;
  EXPECT_EQ(Simulator(Parse(two_frames)).Run(1, &two).size(), 2u);
  EXPECT_GT(two.candidates, 0);
  EXPECT_EQ(summary.candidates, two.candidates);
}

TEST(Simulator, SilentFramesHaveNoPathsAndNoSignals) {
  const Scenario scenario =
      Parse(ScenarioText(kSource + "\nschedule = { intervals = [[0.0, 0.5], [1.5, 2.0]] }", kArray,
                         "default = 0.1\n", "paper"));
  const Simulator simulator(scenario);
  for (const SimulatedFrame& frame : simulator.Run(3)) {
    const bool active = frame.truth.time < 0.5 || frame.truth.time >= 1.5;
    EXPECT_EQ(frame.truth.sources[0].active, active) << frame.truth.time;
    EXPECT_EQ(frame.truth.paths.empty(), !active) << frame.truth.time;
    if (!active) {
      EXPECT_TRUE(frame.observation.signals.empty()) << frame.truth.time;
    }
  }
}

TEST(Simulator, SameSeedGivesTheSameBitsAndAnotherSeedDiffers) {
  const Simulator simulator(Parse(ScenarioText(kSource, kArray, "default = 0.1\n", "paper")));
  const auto a = simulator.Run(5), b = simulator.Run(5), c = simulator.Run(6);
  bool any_difference = false;
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].observation.signals.size(), b[i].observation.signals.size());
    for (size_t k = 0; k < a[i].observation.signals.size(); ++k) {
      EXPECT_EQ(a[i].observation.signals[k].direction_array,
                b[i].observation.signals[k].direction_array);
      EXPECT_EQ(a[i].observation.signals[k].energy, b[i].observation.signals[k].energy);
    }
    any_difference |=
        a[i].observation.signals.size() != c[i].observation.signals.size() ||
        (!a[i].observation.signals.empty() && a[i].observation.signals[0].direction_array !=
                                                  c[i].observation.signals[0].direction_array);
  }
  EXPECT_TRUE(any_difference);
  EXPECT_EQ(simulator.RenderMap(5).occupied(), simulator.RenderMap(5).occupied());
}

TEST(SimulatorAudio, MicrophoneOutsideTheRoomIsRefused) {
  // The array centre is in the air; a microphone 3 m to its west is not.
  const Simulator simulator(Parse(ScenarioText(kSource, kArray)));
  AudioSpec audio;
  audio.microphones = {Eigen::Vector3d(0.1, 0.0, 0.0), Eigen::Vector3d(-3.0, 0.0, 0.0)};
  try {
    simulator.RenderAudio(1, audio);
    FAIL() << "rendered a microphone outside the room";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("test.toml"));
    EXPECT_THAT(e.what(), HasSubstr("microphone 1"));
  }
  // Without [audio] there is nothing to render.
  EXPECT_THROW(simulator.RenderAudio(1), Error);
}

TEST(SimulatorAudio, ClassroomTinyRendersEightChannels) {
  const Simulator simulator(
      LoadScenario(std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/tiny.toml"));
  const AudioRecording recording = simulator.RenderAudio(3);
  ASSERT_EQ(recording.audio.ChannelCount(), 8);
  EXPECT_EQ(recording.audio.sample_rate, 16000.0);
  EXPECT_EQ(recording.audio.FrameCount(), 12000);  // 0.75 s
  EXPECT_EQ(recording.array.size(), 8);
  EXPECT_GT(recording.summary.paths, 8 * 3);
  EXPECT_GT(recording.summary.reverberation_time, 0.1);
  EXPECT_LT(recording.summary.reverberation_time, 2.0);
  float peak = 0.0f;
  for (const auto& channel : recording.audio.channels) {
    for (float v : channel) peak = std::max(peak, std::abs(v));
  }
  EXPECT_FLOAT_EQ(peak, 0.5f);
}

}  // namespace
}  // namespace rassl::sim
