// Portable draws on a per-world mt19937_64 (sim/worlds/world_random.h).
#include "sim/worlds/world_random.h"

#include <cmath>

#include "core/check.h"

namespace rassl::sim {

WorldRandom::WorldRandom(uint64_t suite_seed, uint64_t index) {
  // std::seed_seq's mixing is specified by the standard, so the engine's
  // state is a fixed function of the two numbers (split into 32-bit words).
  std::seed_seq seq{static_cast<uint32_t>(suite_seed), static_cast<uint32_t>(suite_seed >> 32),
                    static_cast<uint32_t>(index), static_cast<uint32_t>(index >> 32),
                    // A constant word tells this stream apart from other uses
                    // of the same two numbers (the scenario seeds).
                    0x7261736cu};  // "rasl"
  engine_.seed(seq);
}

double WorldRandom::Uniform(double lo, double hi) {
  RASSL_CHECK_MSG(std::isfinite(lo) && std::isfinite(hi) && lo <= hi, "lo " << lo << " hi " << hi);
  // The top 53 bits as a double in [0, 1).
  const double u = static_cast<double>(engine_() >> 11) * 0x1.0p-53;
  const double value = lo + (hi - lo) * u;
  return value < hi ? value : lo;  // rounding may reach hi; [lo, hi) holds
}

int64_t WorldRandom::Integer(int64_t lo, int64_t hi) {
  RASSL_CHECK_MSG(lo <= hi, "lo " << lo << " hi " << hi);
  const uint64_t span = static_cast<uint64_t>(hi - lo) + 1;
  if (span == 0) return static_cast<int64_t>(engine_());  // the whole int64 range
  // Rejection of the top partial block keeps every value equally likely.
  const uint64_t limit = UINT64_MAX - UINT64_MAX % span;
  uint64_t draw = engine_();
  while (draw >= limit) draw = engine_();
  return lo + static_cast<int64_t>(draw % span);
}

bool WorldRandom::Chance(double p) {
  RASSL_CHECK_MSG(p >= 0.0 && p <= 1.0, "p " << p);
  return Uniform(0.0, 1.0) < p;
}

}  // namespace rassl::sim
