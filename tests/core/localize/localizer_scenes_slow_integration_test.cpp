// Simulator to localizer on the shipped classroom scenes with the `paper`
// front-end preset and the `slam` map model (issue 3, section 5): over ten
// seeds, the run's mean error stays below a stated bound in at least 90% of
// the runs, with the line of sight (stationary) and without it (hidden).
// The bounds are set from measured runs (README, "Results"); they guard
// against regressions, they are not the accuracy targets of issue 4.
#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "core/localize/localizer.h"
#include "sim/scenario/scenario.h"
#include "sim/simulator.h"

namespace rassl {
namespace {

constexpr int kSeeds = 10;
constexpr double kRequiredShare = 0.9;  // issue 3: "in at least 90% of seeded runs"

struct RunError {
  double reflection_aware = 0.0;  // mean error at maximum order 4, m
  double direct_only = 0.0;       // mean error at maximum order 0, m
};

double MeanError(const std::vector<sim::SimulatedFrame>& frames, const VoxelMap& map, int order,
                 uint64_t seed) {
  LocalizerOptions options;
  options.tracer.max_order = order;
  options.seed = seed;
  Localizer localizer(map, options);
  double sum = 0.0;
  int count = 0;
  for (const auto& frame : frames) {
    const Estimate estimate = localizer.ProcessFrame(frame.observation);
    if (!estimate.position) continue;
    sum += (*estimate.position - frame.truth.sources.front().position).norm();
    ++count;
  }
  return count > 0 ? sum / count : 1e9;
}

std::vector<RunError> RunScene(const std::string& scenario_file) {
  const sim::Scenario scenario =
      sim::LoadScenario(std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/" + scenario_file);
  const sim::Simulator simulator(scenario);
  std::vector<RunError> errors;
  for (uint64_t seed = 1; seed <= kSeeds; ++seed) {
    const auto frames = simulator.Run(seed);
    const VoxelMap map = simulator.RenderMap(seed);
    errors.push_back({MeanError(frames, map, 4, seed), MeanError(frames, map, 0, seed)});
    std::printf("%s seed %d: order 4 %.3f m, direct only %.3f m\n", scenario_file.c_str(),
                static_cast<int>(seed), errors.back().reflection_aware, errors.back().direct_only);
  }
  return errors;
}

double ShareBelow(const std::vector<RunError>& errors, double bound) {
  int below = 0;
  for (const RunError& e : errors) below += e.reflection_aware <= bound ? 1 : 0;
  return static_cast<double>(below) / errors.size();
}

double ShareBetterThanDirect(const std::vector<RunError>& errors) {
  int better = 0;
  for (const RunError& e : errors) better += e.reflection_aware < e.direct_only ? 1 : 0;
  return static_cast<double>(better) / errors.size();
}

TEST(LocalizerOnScenes, LineOfSightStationarySourceWithinBound) {
  // Measured over seeds 1-10 (2026-12-16, robust likelihood and segmented
  // planes): per-run means 0.50-0.73 m at order 4, 2.59-2.74 m direct only
  // (2026-12-14, the paper's likelihood: 0.85-1.36 m); 0.8 m leaves room for
  // one bad run.
  constexpr double kBound = 0.8;  // m, mean error of one 30 s run
  const auto errors = RunScene("stationary.toml");
  EXPECT_GE(ShareBelow(errors, kBound), kRequiredShare);
  EXPECT_GE(ShareBetterThanDirect(errors), kRequiredShare);
}

TEST(LocalizerOnScenes, HiddenSourceWithinBoundAndBetterThanDirectOnly) {
  // No direct path reaches the array: only reflections locate the source.
  // Measured over seeds 1-10 (2026-12-16): per-run means 0.52-0.87 m at
  // order 4 (2026-12-14, the paper's likelihood: 0.97-1.84 m), 2.18-2.26 m
  // direct only; their mean 0.655 m holds issue 9's target for hidden
  // sources, 0.7 m.
  constexpr double kBound = 0.95;  // m, mean error of one 30 s run
  constexpr double kTarget = 0.7;  // m, issue 9: the mean over the runs
  const auto errors = RunScene("hidden.toml");
  EXPECT_GE(ShareBelow(errors, kBound), kRequiredShare);
  EXPECT_GE(ShareBetterThanDirect(errors), kRequiredShare);
  double sum = 0.0;
  for (const RunError& e : errors) sum += e.reflection_aware;
  EXPECT_LE(sum / errors.size(), kTarget);
}

}  // namespace
}  // namespace rassl
