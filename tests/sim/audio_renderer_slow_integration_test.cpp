// Audio of a shipped benchmark at full length: the classroom stationary
// scenario (30 s, 8 microphones, order 4, late tail) renders to 8 channels
// of 30 s at 16 kHz, peak at -6 dBFS, reproducibly. Records the wall time.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "sim/scenario.h"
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

}  // namespace
}  // namespace rassl::sim
