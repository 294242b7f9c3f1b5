// The room's triangles in an Embree 3 scene, for visibility queries only: the
// one file that includes Embree is sim/acoustics/embree_scene.cpp (pimpl here). Queries
// take and return double; float exists only inside, at Embree's boundary.
// Path geometry (lengths, reflection points) is never taken from Embree.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>

#include "sim/mesh/mesh.h"

namespace rassl::sim {

class EmbreeScene {
 public:
  struct Hit {
    int triangle = -1;  // index into TriangleMesh::triangles
    double t = 0.0;     // ray parameter: hit point = origin + t * direction
  };

  // Builds a robust, high-quality scene of the mesh's triangles and commits it.
  // The mesh must already be checked (finite vertices, valid indices): a bad
  // mesh here, or any Embree error, is a broken invariant and aborts with the
  // Embree message.
  explicit EmbreeScene(const TriangleMesh& mesh);
  ~EmbreeScene();
  EmbreeScene(EmbreeScene&&) noexcept;
  EmbreeScene& operator=(EmbreeScene&&) noexcept;
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // The closest triangle hit by origin + t * direction with t in [t_near, t_far],
  // or nullopt. `direction` need not be unit (t is in its units). Origin and
  // direction must be finite and direction non-zero (checked: Embree aborts on
  // NaN rays). Thread-safe.
  std::optional<Hit> ClosestHit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                double t_near, double t_far) const;

  // Whether any triangle cuts the segment from `from` to `to`, ignoring the
  // first and last `epsilon` metres (so a segment may start or end on a
  // surface). A segment no longer than 2 epsilon is never occluded. Thread-safe.
  bool Occluded(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double epsilon) const;

  int triangle_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rassl::sim
