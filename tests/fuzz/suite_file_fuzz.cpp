// libFuzzer harness for the suite file reader: any bytes must either parse to
// a suite whose values pass the reader's own checks, or throw rassl::Error.
// Anything else (another exception, a crash, a hang) is a bug.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "core/check.h"
#include "core/error.h"
#include "sim/scenario/scenario.h"
#include "sim/worlds/suite_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const rassl::sim::SuiteSpec s = rassl::sim::ParseSuite(text, "fuzz/suite.toml");
    // What the reader promises the generator.
    RASSL_CHECK(s.worlds >= 1 && s.worlds <= rassl::sim::kMaxSuiteWorlds);
    RASSL_CHECK(std::isfinite(s.duration) && s.duration > 0.0);
    RASSL_CHECK(std::isfinite(s.frame_rate) && s.frame_rate > 0.0);
    RASSL_CHECK(s.max_order >= 0 && s.max_order <= rassl::sim::kMaxReflectionOrder);
    RASSL_CHECK(!s.placements.empty() && !s.motions.empty() && !s.shapes.empty());
    RASSL_CHECK(s.size.lo >= 3.0 && s.size.lo <= s.size.hi && s.size.hi <= 50.0);
    RASSL_CHECK(s.height.lo >= 2.2 && s.height.lo <= s.height.hi);
    RASSL_CHECK(s.slanted_share >= 0.0 && s.slanted_share <= 1.0);
    RASSL_CHECK(s.max_slope >= 0.0 && s.max_slope <= 1.0);
    for (const auto& c : {s.furniture, s.partitions, s.pillars}) {
      RASSL_CHECK(c.lo >= 0 && c.lo <= c.hi && c.hi <= rassl::sim::kMaxObstaclesPerKind);
    }
  } catch (const rassl::Error&) {
    // Refused bad input: the expected outcome for most inputs.
  }
  return 0;
}
