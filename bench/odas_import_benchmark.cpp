// `rassl import-odas`'s work (core/odas): 30 s of ODAS SSL output, as
// odaslive prints it at 16 kHz with 128-sample hops (3750 hops of 4
// potential sources, multi-line objects), read and framed into 4 Hz
// observations, which are written as JSON lines into memory. The stream is
// built outside the timed loop; items/s is hops per second, and the counter
// stream_seconds_per_s how many seconds of ODAS output one core imports per
// second (the target: a 30 s stream in <= 0.1 s, i.e. >= 300); the time
// per iteration is the time of one 30 s stream.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <random>
#include <sstream>
#include <string>

#include "core/formats/observation_io.h"
#include "core/odas/hop_framer.h"
#include "core/odas/odas_reader.h"

namespace rassl {
namespace {

constexpr int kHops = 3750;  // 30 s of 8 ms hops

std::string OdasStream() {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::string text;
  char line[160];
  for (int k = 1; k <= kHops; ++k) {
    text += "{\n    \"timeStamp\": " + std::to_string(k) + ",\n    \"src\": [\n";
    for (int s = 0; s < 4; ++s) {
      // A clap's first hops loud, then silence slots at E 0.000, as ODAS prints.
      const bool loud = k % 31 < 6;
      std::snprintf(line, sizeof line,
                    "        { \"x\": %1.3f, \"y\": %1.3f, \"z\": %1.3f, \"E\": %1.3f }%s\n",
                    loud ? u(rng) : 0.0, loud ? u(rng) : 0.0, loud ? u(rng) : 1.0,
                    loud ? 0.1 + 0.5 * (u(rng) + 1.0) / 2.0 : 0.0, s < 3 ? "," : "");
      text += line;
    }
    text += "    ]\n}\n";
  }
  return text;
}

void BM_ImportOdas30s(benchmark::State& state) {
  const std::string stream = OdasStream();
  for (auto _ : state) {
    std::istringstream in(stream);
    std::ostringstream out;
    odas::OdasReader reader(in, "ssl.json", odas::OdasStream::kPotentials);
    odas::HopFramer framer(odas::HopFraming{}, [](double) { return Pose{}; });
    while (const auto hop = reader.Next()) {
      for (const Observation& o : framer.Add(*hop, "ssl.json")) WriteObservationLine(out, o);
    }
    for (const Observation& o : framer.Finish()) WriteObservationLine(out, o);
    benchmark::DoNotOptimize(out.str().size());
  }
  state.SetItemsProcessed(state.iterations() * kHops);
  state.counters["stream_seconds_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * 30.0, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ImportOdas30s)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rassl
