// The particle filter's speed (core/localize/particle_filter.h):
//  - BM_ParticleWeighting: the likelihood of 2000 particles against 60 paths
//    of 5 segments, as particle x segment pairs per second.
//  - BM_RobustWeighting: the same for the robust likelihood (the default).
//  - BM_ClockEstimate: a chain of dependent integer adds (one per cycle on
//    any x86 core since the Pentium Pro), so its adds/s is the core's clock.
//    The weighting loop's arithmetic limit follows from it: per pair the
//    kernel does 3 subtractions, 2 dot products (1 mul + 2 FMA each) and
//    1 FMA = 15 flops, plus ~30 flops of exp per particle and path (6 per
//    pair at 5 segments), ~21 flops per pair; a core with two 256-bit FMA
//    pipes peaks at 16 double flops per cycle, so the limit is ~0.76 pairs
//    per cycle, i.e. clock x 0.76 pairs/s.
//  - BM_FrameToConvergence: one frame of 60 signals traced to order 4, 2000
//    particles initialised along the rays, run to convergence (the issue's
//    <= 5 ms target), with the iteration count as a counter.
//  - BM_TrackingFrame: the next frame of a static source, from the persisting
//    cloud (diffuse + run), the steady state of `rassl localize`.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "core/localize/particle_filter.h"
#include "tests/core/localize/shoebox_paths.h"

namespace rassl {
namespace {

const Eigen::Vector3d kRoom(7.0, 7.0, 3.0);
const Eigen::Vector3d kArray(1.5, 2.0, 0.6);
const Eigen::Vector3d kSource(4.2, 5.1, 1.2);

// 60 signals toward the lowest-order images, 1 degree of direction noise,
// each traced with 4 reflections (5 segments).
std::vector<RayPath> SixtyPaths() {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, M_PI / 180.0);
  auto images = testing::ShoeboxImages(kRoom, kSource, 3);
  images.resize(60);
  std::vector<RayPath> paths;
  for (const auto& image : images) {
    const Eigen::Vector3d d = ((image.position - kArray).normalized() +
                               Eigen::Vector3d(noise(rng), noise(rng), noise(rng)))
                                  .normalized();
    paths.push_back(testing::TraceShoebox(kRoom, kArray, d, 4, static_cast<int>(paths.size())));
  }
  return paths;
}

// Particle x segment pairs per second of one weighting kernel, over W
// particles along the sixty paths (W = the benchmark's argument).
template <typename Weigh>
void WeighParticles(benchmark::State& state, const Weigh& weigh) {
  const std::vector<RayPath> paths = SixtyPaths();
  const SegmentSet segments = MakeSegmentSet(paths, 1.0);
  std::mt19937_64 rng(2);
  ParticleFilterOptions options;
  options.num_particles = static_cast<int>(state.range(0));
  ParticleFilter filter(options);
  filter.InitializeAlongRays(paths, rng);
  const ParticleSet& particles = filter.particles();
  for (auto _ : state) {
    std::vector<double> w = weigh(particles, segments, options);
    benchmark::DoNotOptimize(w.data());
  }
  const double pairs = static_cast<double>(particles.size()) * segments.num_segments();
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * pairs));
  state.counters["pairs"] = pairs;
}

void BM_ParticleWeighting(benchmark::State& state) {
  WeighParticles(state,
                 [](const ParticleSet& p, const SegmentSet& s, const ParticleFilterOptions&) {
                   return ParticleLikelihoods(p, s, 0.2);
                 });
}
BENCHMARK(BM_ParticleWeighting)->Arg(2000);

// The robust likelihood's kernel on the same particles and paths: per pair it
// adds a division for the cone (and per particle and path a log); with the
// energies' consistency term it also tracks the best segment's travel.
void BM_RobustWeighting(benchmark::State& state) {
  WeighParticles(state, [](const ParticleSet& p, const SegmentSet& s, ParticleFilterOptions o) {
    o.energy_std_db = 0.0;
    return RobustLogLikelihoods(p, s, 0.2, o);
  });
}
BENCHMARK(BM_RobustWeighting)->Arg(2000);

void BM_RobustWeightingWithEnergies(benchmark::State& state) {
  WeighParticles(state, [](const ParticleSet& p, const SegmentSet& s, ParticleFilterOptions o) {
    o.energy_std_db = 6.0;
    return RobustLogLikelihoods(p, s, 0.2, o);
  });
}
BENCHMARK(BM_RobustWeightingWithEnergies)->Arg(2000);

void BM_ClockEstimate(benchmark::State& state) {
  uint64_t x = 0;
  for (auto _ : state) {
    // 64 dependent adds: 64 cycles.
    for (int i = 0; i < 4; ++i) {
      asm volatile(
          "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\t"
          "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\t"
          "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\t"
          "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\t"
          : "+r"(x));
    }
  }
  benchmark::DoNotOptimize(x);
  state.SetItemsProcessed(state.iterations() * 64);
}
BENCHMARK(BM_ClockEstimate);

void BM_FrameToConvergence(benchmark::State& state) {
  const std::vector<RayPath> paths = SixtyPaths();
  std::mt19937_64 rng(3);
  double iterations = 0, converged = 0, error = 0;
  for (auto _ : state) {
    ParticleFilter filter(ParticleFilterOptions{});
    filter.InitializeAlongRays(paths, rng);
    const FilterSummary summary = filter.Run(paths, rng, false);
    iterations += summary.iterations;
    converged += summary.converged;
    error += (summary.mean - kSource).norm();
  }
  state.counters["iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  state.counters["converged"] = benchmark::Counter(converged, benchmark::Counter::kAvgIterations);
  state.counters["error_m"] = benchmark::Counter(error, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_FrameToConvergence)->Unit(benchmark::kMillisecond)->Repetitions(5);

void BM_TrackingFrame(benchmark::State& state) {
  const std::vector<RayPath> paths = SixtyPaths();
  std::mt19937_64 rng(4);
  ParticleFilter filter(ParticleFilterOptions{});
  filter.InitializeAlongRays(paths, rng);
  filter.Run(paths, rng, false);
  double iterations = 0;
  for (auto _ : state) {
    filter.Diffuse(0.5 * std::sqrt(0.1), rng);  // the localizer's default, 0.1 s apart
    iterations += filter.Run(paths, rng).iterations;
  }
  state.counters["iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_TrackingFrame)->Unit(benchmark::kMillisecond)->Repetitions(5);

}  // namespace
}  // namespace rassl
