// Rendering a scenario into its output files (tools/scenario_outputs.h).
#include "tools/scenario_outputs.h"

#include "core/formats/microphone_array.h"
#include "core/formats/observation_io.h"
#include "core/formats/octomap_io.h"
#include "core/formats/truth_io.h"
#include "core/formats/wav_io.h"

namespace rassl::tools {

std::vector<std::string> RenderedFileNames(const sim::Scenario& scenario) {
  std::vector<std::string> names = {"observations.jsonl", "truth.jsonl", "map.bt"};
  if (scenario.audio) names.insert(names.end(), {"recording.wav", "array.json"});
  return names;
}

RenderedScenario RenderScenarioInto(const sim::Scenario& scenario, uint64_t seed,
                                    OutputFolder& out) {
  // Render everything in memory first: a failure writes nothing.
  const sim::Simulator simulator(scenario);
  RenderedScenario rendered;
  const std::vector<sim::SimulatedFrame> frames = simulator.Run(seed, &rendered.summary);
  rendered.map = simulator.RenderMap(seed);
  if (scenario.audio) rendered.audio = simulator.RenderAudio(seed);

  // Then the files of the set.
  WriteFileAtomically(out.File("observations.jsonl"), [&](std::ostream& stream) {
    for (const auto& frame : frames) WriteObservationLine(stream, frame.observation);
  });
  WriteFileAtomically(out.File("truth.jsonl"), [&](std::ostream& stream) {
    for (const auto& frame : frames) WriteTruthLine(stream, frame.truth);
  });
  WriteOccupancyMap(rendered.map, out.File("map.bt"));
  if (rendered.audio) {
    WriteWav(rendered.audio->audio, out.File("recording.wav"));
    WriteFileAtomically(out.File("array.json"), [&](std::ostream& stream) {
      WriteMicrophoneArray(stream, rendered.audio->array);
    });
  }
  return rendered;
}

}  // namespace rassl::tools
