// The simulator's fast seed sequence (sim/scenario/seed_sequence.h) gives exactly
// std::seed_seq's words, and so the same engines: every random stream of
// the simulator and the audio renderer depends on it.
#include "sim/scenario/seed_sequence.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <random>
#include <vector>

namespace rassl::sim {
namespace {

TEST(FourWordSeedSequence, GeneratesStdSeedSeqsWordsForEveryLength) {
  std::mt19937_64 rng(3);
  for (const size_t n :
       {0u, 1u, 2u, 3u, 4u, 5u, 6u, 7u, 38u, 39u, 67u, 68u, 622u, 623u, 624u, 1000u}) {
    SCOPED_TRACE(n);
    for (int trial = 0; trial < 20; ++trial) {
      const std::array<uint32_t, 4> words{
          static_cast<uint32_t>(rng()), static_cast<uint32_t>(rng()), static_cast<uint32_t>(rng()),
          static_cast<uint32_t>(rng())};
      std::seed_seq reference{words[0], words[1], words[2], words[3]};
      std::vector<uint32_t> expected(n), got(n);
      reference.generate(expected.begin(), expected.end());
      FourWordSeedSequence(words).generate(got.begin(), got.end());
      EXPECT_EQ(got, expected);
    }
  }
}

TEST(FourWordSeedSequence, SeedsTheSameEngineAsStdSeedSeq) {
  std::mt19937_64 rng(4);
  for (int trial = 0; trial < 200; ++trial) {
    const std::array<uint32_t, 4> words{static_cast<uint32_t>(rng()), 0u,
                                        static_cast<uint32_t>(rng()), static_cast<uint32_t>(trial)};
    std::seed_seq reference{words[0], words[1], words[2], words[3]};
    std::mt19937_64 expected(reference);
    std::mt19937_64 got = SeededEngine(words);
    EXPECT_TRUE(got == expected);
    EXPECT_EQ(got(), expected());
  }
}

}  // namespace
}  // namespace rassl::sim
