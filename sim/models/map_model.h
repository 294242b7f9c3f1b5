// The model of a map built by SLAM (RTAB-Map from a Kinect and a laser
// scanner, as in the paper): the exact surface voxels with jitter, holes,
// stray voxels near the surfaces and a small global registration error.
// Seeded: the same RNG state gives the same map.
#pragma once

#include <random>

#include "core/voxel_map.h"
#include "sim/scenario/scenario.h"

namespace rassl::sim {

// Outliers land within this many voxels (per axis) of the surface voxel
// that spawned them: stray returns sit near real surfaces.
inline constexpr int kOutlierReachVoxels = 3;

// What the model did (counts of voxels).
struct MapModelSummary {
  int surface = 0;   // voxels of the exact map
  int holes = 0;     // dropped
  int jittered = 0;  // moved to a neighbour
  int outliers = 0;  // stray voxels added
  int result = 0;    // voxels of the returned map
};

struct MapModelResult {
  VoxelMap map;
  MapModelSummary summary;
};

// Applies the map model to the exact map, at the exact map's resolution
// (spec.resolution is the voxelizer's, not used here). The spec's values
// must be valid (checked: probabilities in [0, 1], deviations finite >= 0).
MapModelResult ApplyMapModelWithSummary(const VoxelMap& exact, const MapModelSpec& spec,
                                        std::mt19937_64& rng);

// The same, the map only.
VoxelMap ApplyMapModel(const VoxelMap& exact, const MapModelSpec& spec, std::mt19937_64& rng);

}  // namespace rassl::sim
