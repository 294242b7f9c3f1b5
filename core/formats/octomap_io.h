// Occupancy maps on disk: OctoMap's .bt (binary) and .ot (full) files. This
// header's implementation (core/formats/octomap_io.cpp) is the only place that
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

// Plausible resolutions: a millimetre map is already a lab instrument's, a
// 10 m voxel cannot describe a room.
inline constexpr double kMinMapResolution = 1e-3;  // m
inline constexpr double kMaxMapResolution = 10.0;  // m

// Resolutions outside 1 mm .. 10 m are refused as implausible (the commands
// that voxelize a mesh take the same range). OctoMap may
// print its own messages to stdout/stderr while reading ("Reading octree
// type ..."); that is OctoMap's behaviour, not rassl's.
//
// Writes the map as an OctoMap .bt file (or .ot, full format, if the path
// ends in .ot), atomically (core/formats/atomic_file.h): every occupied key at the
// maximum log-odds, inner nodes updated, pruned. Throws rassl::Error naming
// the file for a map that ReadOccupancyMap would refuse (empty, implausible
// resolution) or with a key outside OctoMap's range [-32768, 32767].
void WriteOccupancyMap(const VoxelMap& map, const std::filesystem::path& path);

}  // namespace rassl
