// The forward world, frame by frame: for each frame time, the array pose and
// the source positions from their trajectories, every specular path up to the
// scenario's order (image sources on Embree), the path energies, the front
// end's view of them (observations) and the map a SLAM system would build.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "core/observation.h"
#include "core/truth.h"
#include "core/voxel_map.h"
#include "sim/acoustics/audio_renderer.h"
#include "sim/scenario/scenario.h"

namespace rassl::sim {

struct SimulatedFrame {
  Observation observation;  // what the front end reports
  TruthFrame truth;         // what happened
};

struct SimulationSummary {
  int64_t frames = 0;
  int64_t silent_frames = 0;            // frames whose observation has no signal
  int64_t paths = 0;                    // valid specular paths over all frames
  std::vector<int64_t> paths_by_order;  // index: reflection order
  int64_t signals = 0;                  // directions reported by the front end
  int64_t candidates = 0;               // image sources tried (once for frames sharing their paths)
  double seconds = 0.0;                 // wall time of Run
};

class Simulator {
 public:
  // Loads and checks the scenario's mesh (closed; every surface has a
  // material; the array and every source strictly in the air at every frame).
  // Throws rassl::Error naming the scenario file otherwise.
  explicit Simulator(const Scenario& scenario);
  ~Simulator();

  const Scenario& scenario() const;
  int64_t FrameCount() const;
  double FrameTime(int64_t frame) const;

  // Renders every frame; frames run in parallel, each with its own RNG
  // stream derived from `seed`, so the result depends on the seed only.
  std::vector<SimulatedFrame> Run(uint64_t seed, SimulationSummary* summary = nullptr) const;

  // The occupancy map of the room as the scenario's map model builds it.
  VoxelMap RenderMap(uint64_t seed) const;

  // What the microphones record (sim/acoustics/audio_renderer.h); the scenario must
  // have an [audio] table, or `audio` overrides it.
  AudioRecording RenderAudio(uint64_t seed) const;
  AudioRecording RenderAudio(uint64_t seed, const AudioSpec& audio) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rassl::sim
