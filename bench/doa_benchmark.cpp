// The direction finder's speed (core/doa/doa.h): 10 s of an 8-channel 16 kHz
// recording of a 0.2 m cube (the default is 0.3 m, kDefaultCubeEdge; this one
// is kept as the benchmark was first written, so that its figures in
// README.md compare from day to day), one clap (30 ms, 8 ms decay) 5 ms into every
// 0.1 s frame from a fixed direction, on white noise 30 dB below the claps,
// with the default options (frame_rate 10, fft_size 512, up to 4 directions)
// in both modes: the time-resolved hops (the default, 4 ms hops) and the
// whole 64 ms window. BM_ContinuousSound: the continuous mode instead (white
// noise from one direction and its copy 5 ms later from another, as a
// reflection, 8 s of sound then 2 s of quiet for the noise floor). The recording is
// rendered outside the timed loop; items/s is audio seconds per second, i.e.
// the real-time factor on one core, also given as the counter realtime_factor.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "core/doa/doa.h"
#include "tests/core/doa/doa_signals.h"

namespace rassl {
namespace {

constexpr double kRate = 16000.0;
constexpr double kSeconds = 10.0;

// One clap rendered once (exact delays, tests/core/doa/doa_signals.h), then
// copied into every frame at a whole-sample offset.
AudioBuffer ClapPerFrame(const MicrophoneArray& array, const DoaOptions& options) {
  std::mt19937_64 rng(1);
  const Eigen::Vector3d d = Eigen::Vector3d(0.3, 0.8, 0.2).normalized();
  AudioBuffer clap = testing::SilentRecording(array, static_cast<int64_t>(0.05 * kRate));
  testing::AddSource(array, {d, testing::Clap(0.03, 0.008, 0.3, kRate, rng), 0.005}, &clap);
  AudioBuffer recording = testing::SilentRecording(array, static_cast<int64_t>(kSeconds * kRate));
  for (int k = 0; k < static_cast<int>(kSeconds * options.frame_rate); ++k) {
    const int64_t start = std::llround(k / options.frame_rate * kRate);
    for (int m = 0; m < array.size(); ++m) {
      for (int64_t t = 0; t < clap.FrameCount(); ++t) {
        recording.channels[m][start + t] += clap.channels[m][t];
      }
    }
  }
  testing::AddNoise(0.3 * 0.3 * 1e-3, rng, &recording);
  return recording;
}

void BM_DirectionFinder(benchmark::State& state) {
  const MicrophoneArray array = CubeArray(0.2, kRate);
  DoaOptions options;
  options.weighting = static_cast<DoaWeighting>(state.range(0));
  options.mode = static_cast<DoaMode>(state.range(1));
  const AudioBuffer recording = ClapPerFrame(array, options);
  const DirectionFinder finder(array, options);
  double directions = 0;
  for (auto _ : state) {
    DoaSummary summary;
    std::vector<DoaFrame> frames = finder.Run(recording, &summary);
    benchmark::DoNotOptimize(frames.data());
    directions += static_cast<double>(summary.directions);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * kSeconds));
  state.counters["realtime_factor"] =
      benchmark::Counter(state.iterations() * kSeconds, benchmark::Counter::kIsRate);
  state.counters["directions"] = benchmark::Counter(directions, benchmark::Counter::kAvgIterations);
}
void BM_ContinuousSound(benchmark::State& state) {
  const MicrophoneArray array = CubeArray(0.2, kRate);
  const DoaOptions options;  // hops, 10 frames per second
  std::mt19937_64 rng(2);
  AudioBuffer recording = testing::SilentRecording(array, static_cast<int64_t>(kSeconds * kRate));
  const std::vector<double> sound =
      testing::WhiteNoise(static_cast<int64_t>(0.8 * kSeconds * kRate), 0.1, rng);
  testing::AddSource(array, {Eigen::Vector3d(0.3, 0.8, 0.2).normalized(), sound}, &recording);
  testing::AddSource(array, {Eigen::Vector3d(-0.6, 0.5, -0.3).normalized(), sound, 0.005, 0.6},
                     &recording);
  testing::AddNoise(0.1 * 0.1 * 1e-3, rng, &recording);
  const DirectionFinder finder(array, options);
  double continuous = 0;
  for (auto _ : state) {
    DoaSummary summary;
    std::vector<DoaFrame> frames = finder.Run(recording, &summary);
    benchmark::DoNotOptimize(frames.data());
    continuous += static_cast<double>(summary.continuous_frames);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * kSeconds));
  state.counters["realtime_factor"] =
      benchmark::Counter(state.iterations() * kSeconds, benchmark::Counter::kIsRate);
  state.counters["continuous_frames"] =
      benchmark::Counter(continuous, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_ContinuousSound)->Unit(benchmark::kMillisecond);

// Weighting 0: PHAT (the default), 1: whitened (the window's; hops always
// use the whitened weighting); mode 0: window, 1: hops (the default).
BENCHMARK(BM_DirectionFinder)
    ->Args({0, 1})
    ->Args({0, 0})
    ->Args({1, 0})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rassl
