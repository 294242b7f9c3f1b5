// libFuzzer harness for the WAV reader (core/formats/wav_io.h): any bytes are parsed
// as a WAV file in memory; bad input must end in rassl::Error, never in a
// crash, a hang or another exception. Whatever is accepted must be a valid
// recording: 1 .. 64 channels of equal, non-zero length, a plausible rate,
// finite samples.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "core/error.h"
#include "core/formats/wav_io.h"

namespace {

void Require(bool condition) {
  if (!condition) std::abort();
}

void CheckValid(const rassl::AudioBuffer& audio) {
  Require(audio.ChannelCount() >= 1 && audio.ChannelCount() <= 64);
  Require(audio.sample_rate >= 1000.0 && audio.sample_rate <= 768000.0);
  Require(audio.FrameCount() > 0);
  for (const auto& channel : audio.channels) {
    Require(static_cast<int64_t>(channel.size()) == audio.FrameCount());
    for (float x : channel) Require(std::isfinite(x));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    CheckValid(rassl::ParseWav(bytes, "fuzz.wav"));
  } catch (const rassl::Error&) {
    // Refused with a message: fine.
  }
  return 0;
}
