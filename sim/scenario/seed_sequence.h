// The simulator's random streams: a std::mt19937_64 seeded as from
// std::seed_seq{w0, w1, w2, w3}, the same state to the bit, in half the
// time. The standard fixes seed_seq's mixing ([rand.util.seedseq]), so the
// streams, and every output drawn from them, stay as they were; libstdc++
// indexes its 624 words modulo n at every step. An engine and its first
// draw took 13 us, 6 us with this (one core, -O2, 20000 seedings); a
// frame's front-end model seeds one, 2% of the moving benchmark's profile
// (tests/sim/seed_sequence_test.cpp holds the equality).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <random>

namespace rassl::sim {

// A SeedSequence of four 32-bit words, for the engines' constructors.
class FourWordSeedSequence {
 public:
  using result_type = uint32_t;

  explicit FourWordSeedSequence(const std::array<uint32_t, 4>& words) : words_(words) {}

  // std::seed_seq::generate on the four words, with running indices.
  template <class It>
  void generate(It begin, It end) const {
    const auto n = static_cast<size_t>(end - begin);
    if (n == 0) return;
    for (It it = begin; it != end; ++it) *it = 0x8b8b8b8bu;
    const size_t s = words_.size();
    const size_t t = n >= 623 ? 11 : n >= 68 ? 7 : n >= 39 ? 5 : n >= 7 ? 3 : (n - 1) / 2;
    const size_t p = (n - t) / 2;
    const size_t q = p + t;
    const size_t m = std::max(s + 1, n);
    const auto mix = [](uint32_t x) { return x ^ (x >> 27); };
    // k mod n, (k + p) mod n, (k + q) mod n and (k - 1) mod n, advanced together.
    size_t k0 = 0, kp = p % n, kq = q % n, km = n - 1;
    const auto advance = [&] {
      k0 = k0 + 1 == n ? 0 : k0 + 1;
      kp = kp + 1 == n ? 0 : kp + 1;
      kq = kq + 1 == n ? 0 : kq + 1;
      km = km + 1 == n ? 0 : km + 1;
    };
    for (size_t k = 0; k < m; ++k) {
      const uint32_t r1 = 1664525u * mix(static_cast<uint32_t>(begin[k0] ^ begin[kp] ^ begin[km]));
      uint32_t r2 = r1;
      if (k == 0) {
        r2 += static_cast<uint32_t>(s);
      } else if (k <= s) {
        r2 += static_cast<uint32_t>(k0) + words_[k - 1];
      } else {
        r2 += static_cast<uint32_t>(k0);
      }
      begin[kp] = static_cast<uint32_t>(begin[kp] + r1);
      begin[kq] = static_cast<uint32_t>(begin[kq] + r2);
      begin[k0] = r2;
      advance();
    }
    for (size_t k = m; k < m + n; ++k) {
      const uint32_t r3 =
          1566083941u * mix(static_cast<uint32_t>(begin[k0] + begin[kp] + begin[km]));
      const uint32_t r4 = r3 - static_cast<uint32_t>(k0);
      begin[kp] = static_cast<uint32_t>(begin[kp] ^ r3);
      begin[kq] = static_cast<uint32_t>(begin[kq] ^ r4);
      begin[k0] = r4;
      advance();
    }
  }

 private:
  std::array<uint32_t, 4> words_;
};

// The engine std::seed_seq{words...} would seed.
inline std::mt19937_64 SeededEngine(const std::array<uint32_t, 4>& words) {
  FourWordSeedSequence sequence(words);
  return std::mt19937_64(sequence);
}

}  // namespace rassl::sim
