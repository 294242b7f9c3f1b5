// Specular paths from a source to a receiver by the image-source method on a
// triangle mesh (method and limits: sim/acoustics/image_sources.cpp).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <vector>

#include "sim/acoustics/embree_scene.h"
#include "sim/mesh/face_index.h"
#include "sim/mesh/mesh.h"
#include "sim/mesh/planar_faces.h"

namespace rassl::sim {

// One valid specular path. Reflections are listed from the receiver's end,
// as truth.jsonl's `points` run from the array centre to the source.
struct SpecularPath {
  int order = 0;                        // number of reflections
  std::vector<Eigen::Vector3d> points;  // receiver, reflection points, source (order + 2)
  std::vector<int> faces;               // planar face per reflection, same order as points
  std::vector<int> surfaces;            // surface of the triangle hit, per reflection, same order
  double length = 0.0;                  // |receiver - final image|, m, from images in double
};

// What a FindPaths call tried: image sources the search visited (including
// the source itself, order 0), those of them traced back (the beam search
// traces only those whose beam holds the receiver), the paths found, and
// Embree calls. edge_duplicates: paths through an interior edge or corner
// found again by another face order (the same path), dropped so each counts
// once.
struct ImageSourceStats {
  int64_t candidates = 0;
  int64_t traced = 0;
  int64_t valid = 0;
  int64_t embree_queries = 0;
  int64_t edge_duplicates = 0;
};

// Which faces the search tries as the next reflector of an image.
enum class ImageSearch {
  // Those the image's beam meets: the beam is the pyramid from the image
  // through its face (grown by the edge band), cut by the face's plane. Exact:
  // a face outside it cannot hold the next reflection of any valid path
  // through the image, so its whole subtree is pruned.
  kBeam,
  // Every face that has the image strictly on its air side: the reference.
  kExhaustive,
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
  // A reflection point this close to a face's boundary is on it: on an
  // interior edge or corner the path is valid and counted once, on an
  // exterior edge it is diffraction and dropped (sim/mesh/face_index.h).
  double relative_edge_band = 1e-5;
  ImageSearch search = ImageSearch::kBeam;
  // Whether a leg's visibility is decided in double against the faces that
  // can block it (those whose plane cuts the room) where that is certain,
  // leaving to Embree only the legs that meet a face within the edge band of
  // its boundary or touch its plane at an end (sim/acoustics/image_sources.cpp). Used
  // in rooms of up to kMaxExactOccluders such faces; false: Embree for
  // every leg (the reference the property tests compare against).
  bool exact_visibility = true;
  // The most image candidates one search may try (shared/spec/bad-input.md:
  // every input answered in bounded time). Candidates grow as faces^order;
  // 10^8 is about 10 s of one core at the exhaustive search's rate, more than
  // any shipped or generated scene needs by two orders of magnitude (the
  // exhaustive search of 20 boxes at order 4 tried 1.45 x 10^7). A search
  // that would try more throws rassl::Error naming the cap. >= 1.
  int64_t max_candidates = 100000000;

  bool IsValid() const;
};

// The image sources of one point up to an order, independent of the other
// end: built once for a source that stays still and reused for every
// receiver (FindPaths(tree, receiver)), or for a receiver that stays still
// and reused for every source (FindPathsToTreeSource: a path is the same
// both ways). Built by ImageSourceSolver::BuildImageTree; valid for that
// solver only. With the beam search it keeps each inner image's beam, so
// that the other end traces back only the images a fresh search would (the
// same paths, the same work less the search).
class ImageTree {
 public:
  const Eigen::Vector3d& source() const { return source_; }
  int max_order() const { return max_order_; }
  int64_t size() const { return static_cast<int64_t>(nodes_.size()); }

 private:
  friend class ImageSourceSolver;
  struct Node {
    Eigen::Vector3d image;
    int face = -1;    // the face it mirrors across (-1: the source)
    int parent = -1;  // index into nodes_
    int order = 0;
    // Its beam's side planes, beam_planes_[beam_first, beam_first +
    // beam_count); beam_first = -1: none kept (the source, the last order,
    // or the exhaustive search).
    int beam_first = -1;
    int beam_count = 0;
  };
  Eigen::Vector3d source_ = Eigen::Vector3d::Zero();
  int max_order_ = 0;
  std::vector<Node> nodes_;  // depth-first order; nodes_[0] is the source
  std::vector<Eigen::Vector4d> beam_planes_;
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

  // The images of `source` up to max_order, for FindPaths(tree, ...). Without
  // a receiver, max_path_length does not prune here (it filters in FindPaths).
  ImageTree BuildImageTree(const Eigen::Vector3d& source, int max_order) const;

  // The same paths as FindPaths(tree.source(), receiver, tree.max_order()),
  // from a tree built by this solver. Thread-safe.
  std::vector<SpecularPath> FindPaths(const ImageTree& tree, const Eigen::Vector3d& receiver,
                                      ImageSourceStats* stats = nullptr) const;

  // The paths from `source` to tree.source(), which is here the receiver (a
  // tree built at an array that stands still while its sources move), listed
  // as FindPaths(source, tree.source(), tree.max_order()) lists them, to the
  // last bit (each traced from the source's own images). Thread-safe.
  std::vector<SpecularPath> FindPathsToTreeSource(const Eigen::Vector3d& source,
                                                  const ImageTree& tree,
                                                  ImageSourceStats* stats = nullptr) const;

  const std::vector<PlanarFace>& faces() const { return faces_; }
  const TriangleMesh& mesh() const { return mesh_; }  // oriented toward the air
  const ImageSourceOptions& options() const { return options_; }

 private:
  // A face's outline for the beam test: its convex hull and bounding sphere.
  struct FaceShape {
    std::vector<Eigen::Vector3d> hull;        // counter-clockwise about the normal
    std::vector<Eigen::Vector3d> grown_hull;  // grown outward by the edge band
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    double radius = 0.0;
  };
  // A bounding-volume hierarchy over the faces' grown hulls, so a narrow
  // beam visits the few faces near it, not all of them.
  struct BvhNode {
    Eigen::AlignedBox3d box;
    int left = -1, right = -1;  // children, or -1 for a leaf
    int first = 0, count = 0;   // a leaf's faces: bvh_faces_[first, first + count)
  };
  struct Chain;

  int BuildBvh(int first, int count);
  void BeamCandidates(const Chain& chain, std::vector<int>& faces) const;
  template <typename Visit>
  void Expand(Chain& chain, const Eigen::Vector3d* receiver, int max_order, Visit& visit) const;
  void MakeBeam(Chain& chain) const;
  bool InBeam(const Chain& chain, int face) const;
  bool ReceiverInBeam(const Chain& chain, const Eigen::Vector3d& mirrored_receiver) const;
  bool InPlanes(const Eigen::Vector4d* planes, int count, const Eigen::Vector3d& p) const;
  // Per face, p mirrored across it, NaN where p is not strictly on its air
  // side; `mirroring` (may be null): the faces it is mirrored across.
  void MirrorAcrossFaces(const Eigen::Vector3d& p, std::vector<Eigen::Vector3d>& mirrored,
                         std::vector<int>* mirroring) const;
  // The tree's images that the receiver may see, traced back (turned: the
  // receiver is a source, traced from its own images to the tree's source):
  // the paths in the tree's order, before SortAndDropEdgeDuplicates.
  void TraceTree(const ImageTree& tree, const Eigen::Vector3d& receiver, bool turned,
                 std::vector<SpecularPath>& paths, std::vector<bool>& on_edge,
                 ImageSourceStats& stats) const;
  // TraceTree's paths sorted and each path through an edge counted once, the
  // stats into *stats if not null: the result of both FindPaths(tree, ...)
  // and FindPathsToTreeSource.
  std::vector<SpecularPath> TreePaths(const ImageTree& tree, const Eigen::Vector3d& receiver,
                                      bool turned, ImageSourceStats* stats) const;
  bool TraceBack(const Chain& chain, const Eigen::Vector3d& receiver, SpecularPath& path,
                 bool& on_edge, ImageSourceStats& stats) const;
  void SortAndDropEdgeDuplicates(std::vector<SpecularPath>& paths, std::vector<bool>& on_edge,
                                 ImageSourceStats& stats) const;
  double SignedDistance(int face, const Eigen::Vector3d& p) const {  // here to be inlined
    return faces_[face].normal.dot(p) - faces_[face].offset;
  }
  // The exact test of one leg from a to b (b on face `to`, a on face `from`
  // or -1 for the receiver; to = -1 for the final leg to the source).
  enum class Leg { kClear, kBlocked, kUnsure };
  Leg ExactLeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b, int from, int to) const;
  Eigen::Vector3d OffsetDirection(int face, const FaceLocation& location) const;

  TriangleMesh mesh_;
  ImageSourceOptions options_;
  std::vector<PlanarFace> faces_;
  std::vector<FaceIndex> face_index_;
  std::vector<FaceShape> face_shapes_;
  std::vector<BvhNode> bvh_;
  std::vector<int> bvh_faces_;
  std::vector<int> triangle_face_;  // mesh triangle -> face
  // The faces with a mesh vertex behind their plane (beyond the edge band):
  // the only ones a leg between two points of the room can cross.
  std::vector<int> occluders_;
  bool exact_visibility_ = false;
  double plane_epsilon_ = 0.0;
  double ray_epsilon_ = 0.0;
  double hit_tolerance_ = 0.0;
  double edge_band_ = 0.0;
  EmbreeScene scene_;
};

}  // namespace rassl::sim
