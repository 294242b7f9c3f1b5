// Specular paths from a source to a receiver by the image-source method on a
// triangle mesh (method and limits: sim/image_sources.cpp).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <vector>

#include "sim/embree_scene.h"
#include "sim/mesh.h"
#include "sim/planar_faces.h"

namespace rassl::sim {

// One valid specular path. Reflections are listed from the receiver's end,
// as truth.jsonl's `points` run from the array centre to the source.
struct SpecularPath {
  int order = 0;                        // number of reflections
  std::vector<Eigen::Vector3d> points;  // receiver, reflection points, source (order + 2)
  std::vector<int> faces;               // planar face per reflection, same order as points
  std::vector<int> surfaces;            // surface index per reflection, same order
  double length = 0.0;                  // |receiver - final image|, m, from images in double
};

// What a FindPaths call tried: image sources whose visibility was traced
// (including the source itself, order 0), the paths found, and Embree calls.
struct ImageSourceStats {
  int64_t candidates = 0;
  int64_t valid = 0;
  int64_t embree_queries = 0;
};

// How ImageSourceSolver searches; the defaults suit rooms of any size.
struct ImageSourceOptions {
  // Images farther than this from the receiver are not expanded: every path
  // through an image is at least as long as the image's distance (triangle
  // inequality), so this drops exactly the paths longer than it. m.
  double max_path_length = std::numeric_limits<double>::infinity();
  // Geometric tolerances, relative to the mesh's bounding-box diagonal.
  double relative_plane_epsilon = 1e-9;  // "strictly on the air side"
  double relative_ray_epsilon = 1e-5;    // ray offset from surfaces (float at Embree)
  double relative_hit_tolerance = 1e-4;  // Embree hit versus the double reflection point
  double barycentric_tolerance = 1e-7;   // relative slack of the point-in-triangle test

  bool IsValid() const;
};

class ImageSourceSolver {
 public:
  // Orients a copy of the mesh toward the air, merges coplanar triangles into
  // planar faces, and builds the Embree scene. The mesh must be a checked,
  // closed room (LoadMesh and CheckClosed).
  explicit ImageSourceSolver(const TriangleMesh& mesh, const ImageSourceOptions& options = {});

  // Every valid specular path of order 0..max_order from `source` to
  // `receiver` (both in the air), in depth-first order. Thread-safe.
  std::vector<SpecularPath> FindPaths(const Eigen::Vector3d& source,
                                      const Eigen::Vector3d& receiver, int max_order,
                                      ImageSourceStats* stats = nullptr) const;

  const std::vector<PlanarFace>& faces() const { return faces_; }
  const TriangleMesh& mesh() const { return mesh_; }  // oriented toward the air
  const ImageSourceOptions& options() const { return options_; }

 private:
  // A mesh triangle of a face, ready for barycentric tests of points on its plane.
  struct FaceTriangle {
    Eigen::Vector3d v0, e1, e2;
    double d00 = 0, d01 = 0, d11 = 0, inverse_denominator = 0;
  };
  struct Chain;

  void Expand(Chain& chain, const Eigen::Vector3d& receiver, int max_order, SpecularPath& scratch,
              std::vector<SpecularPath>& paths, ImageSourceStats& stats) const;
  bool TraceBack(const Chain& chain, const Eigen::Vector3d& receiver, SpecularPath& path,
                 ImageSourceStats& stats) const;
  bool InsideFace(int face, const Eigen::Vector3d& p) const;
  double SignedDistance(int face, const Eigen::Vector3d& p) const;

  TriangleMesh mesh_;
  ImageSourceOptions options_;
  std::vector<PlanarFace> faces_;
  std::vector<std::vector<FaceTriangle>> face_triangles_;
  std::vector<int> triangle_face_;  // mesh triangle -> face
  double plane_epsilon_ = 0.0;
  double ray_epsilon_ = 0.0;
  double hit_tolerance_ = 0.0;
  EmbreeScene scene_;
};

}  // namespace rassl::sim
