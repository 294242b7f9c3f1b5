// libFuzzer harness for the ODAS hop-stream reader and framer (core/odas/):
// any bytes are read as ODAS SSL output (or SST when they mention "activity")
// and framed into observations; bad input must end in rassl::Error, never in
// a crash, a hang or another exception, and whatever is framed must be a
// valid observation that survives the writer's checks.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "core/error.h"
#include "core/formats/observation_io.h"
#include "core/odas/hop_framer.h"
#include "core/odas/odas_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  const auto kind = bytes.find("activity") != std::string::npos
                        ? rassl::odas::OdasStream::kTracks
                        : rassl::odas::OdasStream::kPotentials;
  std::istringstream in(bytes);
  rassl::odas::OdasReader reader(in, "fuzz.json", kind);
  rassl::odas::HopFramer framer(rassl::odas::HopFraming{}, [](double) { return rassl::Pose{}; });
  std::ostringstream out;
  try {
    while (const auto hop = reader.Next()) {
      // WriteObservationLine aborts on anything invalid: a finding.
      for (const auto& o : framer.Add(*hop, "fuzz.json")) rassl::WriteObservationLine(out, o);
    }
    for (const auto& o : framer.Finish()) rassl::WriteObservationLine(out, o);
  } catch (const rassl::Error&) {
    // Refused, as bad input must be.
  }
  return 0;
}
