// libFuzzer harness for the observations.jsonl reader (core/formats/observation_io.h):
// any bytes are read line by line as an observations file; bad input must end
// in rassl::Error, never in a crash, a hang or another exception. Whatever
// is accepted must be valid (finite, unit directions, positive energies) and
// must survive a write/read round trip.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/formats/observation_io.h"

namespace {

void Require(bool condition) {
  if (!condition) std::abort();
}

void CheckValid(const rassl::Observation& o) {
  Require(std::isfinite(o.time));
  Require(o.world_T_array.position.allFinite());
  Require(std::abs(o.world_T_array.orientation.norm() - 1.0) < 1e-9);
  for (const rassl::Signal& s : o.signals) {
    Require(s.direction_array.allFinite() && std::abs(s.direction_array.norm() - 1.0) < 1e-9);
    Require(std::isfinite(s.energy) && s.energy > 0.0);
    Require(std::isfinite(s.frequency) && s.frequency > 0.0);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  rassl::ObservationReader reader(in, "fuzz.jsonl");
  std::vector<rassl::Observation> accepted;
  try {
    while (auto observation = reader.Next()) {
      CheckValid(*observation);
      accepted.push_back(*observation);
    }
  } catch (const rassl::Error&) {
    // Refused with a message: fine.
  }
  // What was accepted writes and reads back as the same frames.
  std::ostringstream out;
  for (const auto& o : accepted) rassl::WriteObservationLine(out, o);
  std::istringstream again(out.str());
  rassl::ObservationReader reread(again, "rewritten.jsonl");
  for (const auto& o : accepted) {
    const auto r = reread.Next();
    Require(r && r->frame == o.frame && r->time == o.time && r->signals.size() == o.signals.size());
  }
  Require(!reread.Next());
  return 0;
}
