// The random draws of the world generator (sim/worlds/world_generator.h): one
// std::mt19937_64 per world, seeded from (suite seed, world index) alone, so
// world 17 of a suite is the same whether it is generated first, last or on
// another machine. The draws are written here from the engine's raw 64-bit
// output rather than with std::uniform_*_distribution, whose algorithms the
// C++ standard leaves to each library: mt19937_64's output is specified bit
// for bit, so the worlds are the same bytes under libstdc++ and libc++.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

namespace rassl::sim {

class WorldRandom {
 public:
  // The stream of world `index` of a suite with seed `suite_seed`.
  WorldRandom(uint64_t suite_seed, uint64_t index);

  // Uniform in [lo, hi) (lo when lo == hi); requires lo <= hi, both finite.
  double Uniform(double lo, double hi);
  // Uniform integer in [lo, hi]; requires lo <= hi.
  int64_t Integer(int64_t lo, int64_t hi);
  // True with probability p in [0, 1].
  bool Chance(double p);
  // A raw 64-bit draw (for seeds handed on).
  uint64_t Bits() { return engine_(); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace rassl::sim
