// The files a rendered scenario leaves (shared/spec/interfaces.md, `rassl
// simulate`): observations.jsonl, truth.jsonl, map.bt, and with an [audio]
// table recording.wav and array.json. Written by `rassl simulate` and by
// `rassl generate --render` through this one path, so a suite's dataset is
// what simulate would write for the same scenario and seed.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/formats/atomic_file.h"
#include "core/voxel_map.h"
#include "sim/scenario/scenario.h"
#include "sim/simulator.h"

namespace rassl::tools {

struct RenderedScenario {
  sim::SimulationSummary summary;
  VoxelMap map{0.1};
  std::optional<sim::AudioRecording> audio;
};

// The names RenderScenarioInto writes for `scenario`.
std::vector<std::string> RenderedFileNames(const sim::Scenario& scenario);

// Renders everything in memory first (a failure writes nothing), then
// writes the files into the output set `out` (not committed here).
RenderedScenario RenderScenarioInto(const sim::Scenario& scenario, uint64_t seed,
                                    OutputFolder& out);

}  // namespace rassl::tools
