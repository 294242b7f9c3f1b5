// libFuzzer harness for the array file reader (core/formats/microphone_array.h): any
// bytes are parsed as rassl.array/1; bad input must end in rassl::Error,
// never in a crash, a hang or another exception. Whatever is accepted must
// meet the documented limits and survive a write/read round trip exactly.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "core/error.h"
#include "core/formats/microphone_array.h"

namespace {

void Require(bool condition) {
  if (!condition) std::abort();
}

void CheckValid(const rassl::MicrophoneArray& array) {
  Require(std::isfinite(array.sample_rate));
  Require(array.sample_rate >= 1000.0 && array.sample_rate <= 768000.0);
  Require(array.size() >= 2 && array.size() <= 64);
  for (int i = 0; i < array.size(); ++i) {
    Require(array.positions_array[i].allFinite());
    for (int j = i + 1; j < array.size(); ++j) {
      Require((array.positions_array[i] - array.positions_array[j]).norm() >= 1e-3);
    }
  }
  Require(array.Aperture() <= 10.0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  rassl::MicrophoneArray array;
  try {
    array = rassl::ParseMicrophoneArray(text, "fuzz.json");
  } catch (const rassl::Error&) {
    return 0;  // refused with a message: fine
  }
  CheckValid(array);
  // What was accepted writes and reads back as the same array.
  std::ostringstream out;
  rassl::WriteMicrophoneArray(out, array);
  const rassl::MicrophoneArray back = rassl::ParseMicrophoneArray(out.str(), "rewritten.json");
  Require(back.sample_rate == array.sample_rate);
  Require(back.positions_array == array.positions_array);
  return 0;
}
