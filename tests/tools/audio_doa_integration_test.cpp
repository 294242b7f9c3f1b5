// The two halves of the audio chain against each other: microphone signals
// rendered by sim/ (audio_renderer) and directions found by core/ (doa),
// which share no code. In an anechoic room (every surface absorbs all, order
// 0, no tail) at 20 dB SNR, the direction of a clap is found within 2 degrees
// on average over random directions, and two claps 60 degrees apart are both
// found.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "core/doa/doa.h"
#include "sim/acoustics/audio_renderer.h"
#include "sim/acoustics/image_sources.h"
#include "sim/mesh/mesh_builders.h"
#include "sim/scenario/scenario.h"

namespace rassl {
namespace {

constexpr double kFrameRate = 4.0;  // a clap every 0.25 s: its tail-free gap sets the noise floor
const Eigen::Vector3d kRoom(12.0, 12.0, 6.0);
const Eigen::Vector3d kArray(6.0, 6.0, 3.0);
constexpr double kSourceDistance = 2.5;  // m from the array centre

std::string Vec(const Eigen::Vector3d& v) {
  return fmt::format("[{}, {}, {}]", v.x(), v.y(), v.z());
}

// An anechoic box scenario; `sources` holds the [[sources]] tables.
sim::Scenario AnechoicScenario(const std::string& sources, double duration) {
  const std::string text = fmt::format(
      "mesh = \"room.obj\"\nmax_order = 0\nframe_rate = {}\nduration = {}\n"
      "[materials]\ndefault = 1.0\n[air]\nspeed_of_sound = 343.0\n{}"
      "[array]\nposition = {}\n[audio]\nsnr_db = 20.0\nreverb_tail = false\n",
      kFrameRate, duration, sources, Vec(kArray));
  return sim::ParseScenario(text, "anechoic.toml", /*check_files=*/false);
}

std::vector<DoaFrame> FindDirections(const sim::Scenario& scenario, uint64_t seed) {
  const sim::ImageSourceSolver solver(
      sim::MakeBox(Eigen::Vector3d::Zero(), kRoom, sim::kRoomSideNames, sim::Facing::kInward));
  const sim::AudioRecording recording = sim::RenderAudio(scenario, solver, seed);
  DoaOptions options;
  options.frame_rate = kFrameRate;
  options.speed_of_sound = 343.0;
  return DirectionFinder(recording.array, options).Run(recording.audio);
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

Eigen::Vector3d RandomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
}

TEST(AudioChain, AnechoicClapAtSnr20IsWithinTwoDegreesOnAverage) {
  // One source jumping to a new random direction at every frame time (the
  // renderer holds each frame's position for the whole frame).
  constexpr int kFrames = 40;
  std::mt19937_64 rng(2026);
  std::vector<Eigen::Vector3d> directions;
  std::string trajectory = "[[sources]]\nname = \"clap\"\ntrajectory = [\n";
  for (int k = 0; k < kFrames; ++k) {
    directions.push_back(RandomUnit(rng));
    trajectory += fmt::format("  {{time = {}, position = {}}},\n", k / kFrameRate,
                              Vec(kArray + kSourceDistance * directions.back()));
  }
  trajectory += "]\n";
  const std::vector<DoaFrame> frames =
      FindDirections(AnechoicScenario(trajectory, kFrames / kFrameRate), 5);

  ASSERT_EQ(frames.size(), static_cast<size_t>(kFrames));
  double sum = 0.0, worst = 0.0;
  for (int k = 0; k < kFrames; ++k) {
    ASSERT_FALSE(frames[k].signals.empty())
        << "frame " << k << " is silent (power " << frames[k].power << ", frame 0 "
        << frames[0].power << ", direction " << directions[k].transpose() << ")";
    const double error = AngleDeg(frames[k].signals.front().direction_array, directions[k]);
    sum += error;
    worst = std::max(worst, error);
  }
  std::cout << "[ measured ] rendered anechoic clap, SNR 20 dB, " << kFrames
            << " directions: mean error " << sum / kFrames << " deg, max " << worst << " deg\n";
  EXPECT_LE(sum / kFrames, 2.0);
}

TEST(AudioChain, TwoClapsSixtyDegreesApartAreBothFound) {
  constexpr double kToleranceDeg = 5.0;
  std::mt19937_64 rng(60);
  for (int trial = 0; trial < 4; ++trial) {
    const Eigen::Vector3d d1 = RandomUnit(rng);
    const Eigen::Vector3d axis = d1.cross(RandomUnit(rng)).normalized();
    const Eigen::Vector3d d2 = Eigen::AngleAxisd(M_PI / 3.0, axis) * d1;
    const std::string sources = fmt::format(
        "[[sources]]\nname = \"a\"\nposition = {}\n[[sources]]\nname = \"b\"\nposition = {}\n",
        Vec(kArray + kSourceDistance * d1), Vec(kArray + kSourceDistance * d2));
    const std::vector<DoaFrame> frames = FindDirections(AnechoicScenario(sources, 2.0), 7 + trial);
    for (const DoaFrame& frame : frames) {
      double nearest1 = 180.0, nearest2 = 180.0;
      for (const Signal& s : frame.signals) {
        nearest1 = std::min(nearest1, AngleDeg(s.direction_array, d1));
        nearest2 = std::min(nearest2, AngleDeg(s.direction_array, d2));
      }
      EXPECT_LE(nearest1, kToleranceDeg) << "trial " << trial << " frame " << frame.frame;
      EXPECT_LE(nearest2, kToleranceDeg) << "trial " << trial << " frame " << frame.frame;
    }
  }
}

}  // namespace
}  // namespace rassl
