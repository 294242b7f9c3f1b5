// Audio of the shipped benchmarks at full length: the classroom stationary
// scenario (30 s, 8 microphones, order 4, late tail) renders to 8 channels
// of 30 s at 16 kHz, peak at -6 dBFS (its wall time is recorded); the
// intermittent one is sensor noise alone once a silent span's tail has
// decayed; every classroom scenario renders to finite samples.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "sim/scenario/scenario.h"
#include "sim/simulator.h"

namespace rassl::sim {
namespace {

TEST(AudioRendererSlow, ClassroomStationaryRendersThirtySeconds) {
  const Simulator simulator(
      LoadScenario(std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/stationary.toml"));
  const AudioRecording recording = simulator.RenderAudio(101);
  ASSERT_EQ(recording.audio.ChannelCount(), 8);
  EXPECT_EQ(recording.audio.FrameCount(), 30 * 16000);
  float peak = 0.0f;
  for (const auto& channel : recording.audio.channels) {
    for (float v : channel) {
      ASSERT_TRUE(std::isfinite(v));
      peak = std::max(peak, std::abs(v));
    }
  }
  EXPECT_FLOAT_EQ(peak, 0.5f);
  EXPECT_GT(recording.summary.paths, 120 * 8);
  RecordProperty("seconds", std::to_string(recording.summary.seconds));
  RecordProperty("paths", std::to_string(recording.summary.paths));
  RecordProperty("t60_1k", std::to_string(recording.summary.reverberation_time));
}

// The RMS of all channels over [begin, end) s.
double Rms(const AudioRecording& recording, double begin, double end) {
  const auto lo = static_cast<size_t>(begin * recording.audio.sample_rate);
  const auto hi = static_cast<size_t>(end * recording.audio.sample_rate);
  double sum = 0.0;
  for (const auto& channel : recording.audio.channels) {
    for (size_t n = lo; n < hi; ++n) sum += double{channel[n]} * channel[n];
  }
  return std::sqrt(sum / static_cast<double>((hi - lo) * recording.audio.channels.size()));
}

TEST(AudioRendererSlow, IntermittentSourceIsSilentWhenOff) {
  const Simulator simulator(
      LoadScenario(std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/intermittent.toml"));
  const AudioRecording recording = simulator.RenderAudio(7);
  // On over [0, 5): claps every 0.25 s. Off over [5, 10): the tail is gone
  // (1.5 T60 + t0 < 1 s) after 6 s, leaving the sensor noise.
  const double noise = recording.summary.noise_std;
  EXPECT_NEAR(Rms(recording, 6.5, 9.5), noise, 0.02 * noise);
  EXPECT_GT(Rms(recording, 1.0, 4.0), 3.0 * noise);
}

TEST(AudioRendererSlow, EveryClassroomScenarioRenders) {
  for (const char* name : {"tiny", "hidden", "moving", "speech"}) {
    const Simulator simulator(
        LoadScenario(std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/" + name + ".toml"));
    const AudioRecording recording = simulator.RenderAudio(1);
    ASSERT_EQ(recording.audio.ChannelCount(), 8) << name;
    EXPECT_EQ(recording.audio.FrameCount(),
              static_cast<int64_t>(std::ceil(simulator.scenario().duration * 16000.0 - 1e-9)))
        << name;
    float peak = 0.0f;
    for (const auto& channel : recording.audio.channels) {
      for (float v : channel) {
        ASSERT_TRUE(std::isfinite(v)) << name;
        peak = std::max(peak, std::abs(v));
      }
    }
    EXPECT_FLOAT_EQ(peak, 0.5f) << name;
    EXPECT_GT(recording.summary.noise_std, 0.0) << name;
  }
}

}  // namespace
}  // namespace rassl::sim
