// Occupancy maps on disk: OctoMap's .bt (binary) and .ot (full) files. This
// header's implementation (core/octomap_io.cpp) is the only place that
// includes OctoMap; everything else sees rassl::VoxelMap.
#pragma once

#include <filesystem>

#include "core/voxel_map.h"

namespace rassl {

// Reads a .bt or .ot file into its occupied leaf voxels (pruned inner nodes
// expanded to the finest resolution). Throws rassl::Error naming the file if
// it is missing, empty, corrupt, truncated, not an OcTree, has a resolution
// that is not finite or implausible, or has no occupied voxel.
VoxelMap ReadOccupancyMap(const std::filesystem::path& path);

// Writes the map as an OctoMap .bt file, atomically (core/atomic_file.h).
void WriteOccupancyMap(const VoxelMap& map, const std::filesystem::path& path);

}  // namespace rassl
