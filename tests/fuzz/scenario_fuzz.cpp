// libFuzzer harness for the scenario reader: any bytes must either parse to
// a scenario whose values pass the reader's own checks, or throw
// rassl::Error. Anything else (another exception, a crash, a hang) is a bug.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "core/check.h"
#include "core/error.h"
#include "sim/scenario/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const rassl::sim::Scenario s =
        rassl::sim::ParseScenario(text, "fuzz/scenario.toml", /*check_files=*/false);
    // What the reader promises to every consumer.
    RASSL_CHECK(std::isfinite(s.duration) && s.duration > 0.0);
    RASSL_CHECK(std::isfinite(s.frame_rate) && s.frame_rate > 0.0);
    RASSL_CHECK(s.max_order >= 0 && s.max_order <= rassl::sim::kMaxReflectionOrder);
    RASSL_CHECK(!s.sources.empty() && !s.array.empty());
    for (const auto& source : s.sources) {
      RASSL_CHECK(!source.trajectory.empty());
      for (size_t i = 1; i < source.trajectory.size(); ++i) {
        RASSL_CHECK(source.trajectory[i].time > source.trajectory[i - 1].time);
      }
      for (const auto& w : source.trajectory) RASSL_CHECK(w.position.allFinite());
      RASSL_CHECK(std::isfinite(source.sound.level) && source.sound.level > 0.0);
      if (source.sound.kind != rassl::sim::SoundSpec::Kind::kFile) {
        RASSL_CHECK(source.sound.duration > 0.0);
        RASSL_CHECK(source.sound.duration <= (1.0 + 1e-9) / s.frame_rate);
      }
    }
    if (s.audio) {
      RASSL_CHECK(s.audio->sample_rate >= 8000.0 && s.audio->sample_rate <= 192000.0);
      RASSL_CHECK(std::isfinite(s.audio->snr_db));
      RASSL_CHECK(s.audio->microphones.empty() || s.audio->microphones.size() >= 2);
      for (const auto& p : s.audio->microphones) RASSL_CHECK(p.allFinite());
    }
    for (const auto& w : s.array) {
      RASSL_CHECK(w.pose.position.allFinite());
      RASSL_CHECK(std::abs(w.pose.orientation.norm() - 1.0) < 1e-9);
    }
    for (const auto& m : s.materials) {
      for (double a : m.absorption) RASSL_CHECK(a >= 0.0 && a <= 1.0);
    }
  } catch (const rassl::Error&) {
    // Refused bad input: the expected outcome for most inputs.
  }
  return 0;
}
