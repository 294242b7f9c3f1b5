// Mesh surfaces as occupied voxels: every voxel whose box overlaps a
// triangle is occupied, by an exact triangle-box overlap test, so walls have
// no gaps at any resolution. Keys follow core/voxel_map.h: key = floor(p/res).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/voxel_map.h"
#include "sim/mesh/mesh.h"

namespace rassl::sim {

// The most voxel columns (one per voxel of a triangle's bounding box, along
// the two axes across its normal, summed over the triangles) a voxelization
// may visit: 2^24, about a 7 x 7 x 3 m room at 5 mm, or a few hundred MB of
// keys. Finer grids are refused rather than exhausting memory.
inline constexpr long long kMaxVoxelColumns = 1LL << 24;

// The largest |coordinate| / resolution allowed, so keys fit in int32.
inline constexpr double kMaxVoxelKey = 1 << 30;

// True if the closed triangle (a, b, c) and the closed box overlap (touching
// counts), by the separating-axis test of Akenine-Moller (2001), in double.
bool TriangleOverlapsBox(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b, const Eigen::Vector3d& c);

// The occupied voxels of the mesh's surfaces at the given resolution (m).
// Throws rassl::Error if the resolution is not finite and > 0, or the grid
// would need more than kMaxVoxelColumns columns or keys beyond kMaxVoxelKey.
// The mesh must be valid (finite vertices, indices in range: checked).
// Deterministic: the map's keys are inserted in sorted order.
VoxelMap Voxelize(const TriangleMesh& mesh, double resolution);

// Throws the rassl::Error that Voxelize would throw for this mesh and
// resolution, without voxelizing (one pass over the triangles): so that a
// scenario's resolution is refused where it is read, not after a run.
void CheckVoxelizable(const TriangleMesh& mesh, double resolution);

}  // namespace rassl::sim
