// The image-source method on a triangle mesh, after pyroomacoustics' libroom
// (libroom_src/room.cpp: image_sources_dfs, is_visible_dfs), which follows
// Allen & Berkley (1979) for boxes and Borish (1984) for general polyhedra.
//
// 1. Depth-first search over mirror images: the source is reflected across
//    every planar face (adjacent coplanar triangles merged, sim/planar_faces.h)
//    whose air side holds the parent image strictly, never twice in a row
//    across the same face, up to the maximum order.
// 2. Each image is validated by a back-trace from the receiver: each leg is
//    cut with its face's plane in double, the point must lie in one of the
//    face's triangles (barycentric), and Embree confirms that the leg's
//    closest hit is that face at that point and that the final leg to the
//    source is unoccluded. Occluders are part of the mesh: they block legs
//    and are faces that reflect like walls.
// Geometry (reflection points, lengths) is double throughout; Embree answers
// visibility only, and path lengths come from image positions.
//
// Limits. The DFS visits up to F (F - 1)^(K - 1) images at order K for F
// faces; the air-side test prunes most of them (in a box, 625 images in all
// up to order 4 for 129 valid paths; in the 7 x 7 x 3 m classroom with its
// lectern and obstacle, 18 faces, 9376 images up to order 4 for 70 paths,
// about 0.5 ms on one core). The count is reported in
// ImageSourceStats::candidates and grows about tenfold per order there.
// Meshes with thousands of faces at order > 2 are out of reach of this method
// without guided candidate discovery (not implemented);
// ImageSourceOptions::max_path_length prunes exactly (a path through an image
// is at least as long as the image's distance to the receiver) and bounds the
// search for a finite impulse-response length. Paths whose reflection point
// falls within about relative_ray_epsilon of a face's edge may be rejected
// (Embree's float answer there is ambiguous): a set of measure zero.
#include "sim/image_sources.h"

#include <cmath>

#include "core/check.h"
#include "sim/mesh_checks.h"

namespace rassl::sim {
namespace {

// A copy of the mesh with every normal toward the air.
TriangleMesh OrientedCopy(const TriangleMesh& mesh) {
  TriangleMesh oriented = mesh;
  OrientTowardAir(oriented);
  return oriented;
}

}  // namespace

// The image chain of the current DFS node: images[0] is the source, images[k]
// the mirror of images[k - 1] across faces[k].
struct ImageSourceSolver::Chain {
  std::vector<Eigen::Vector3d> images;
  std::vector<int> faces;
  int order = 0;
};

bool ImageSourceOptions::IsValid() const {
  const auto positive = [](double x) { return std::isfinite(x) && x > 0.0; };
  return !std::isnan(max_path_length) && max_path_length > 0.0 &&
         positive(relative_plane_epsilon) && positive(relative_ray_epsilon) &&
         positive(relative_hit_tolerance) && std::isfinite(barycentric_tolerance) &&
         barycentric_tolerance >= 0.0;
}

ImageSourceSolver::ImageSourceSolver(const TriangleMesh& mesh, const ImageSourceOptions& options)
    : mesh_(OrientedCopy(mesh)),
      options_(options),
      faces_(MergeCoplanarFaces(mesh_)),
      scene_(mesh_) {
  RASSL_CHECK(options_.IsValid());
  RASSL_CHECK_GT(faces_.size(), 0u);

  // Tolerances scale with the room, so a scaled room behaves the same.
  const double diagonal = mesh_.Bounds().diagonal().norm();
  RASSL_CHECK_MSG(std::isfinite(diagonal) && diagonal > 0.0, "mesh diagonal " << diagonal);
  plane_epsilon_ = options_.relative_plane_epsilon * diagonal;
  ray_epsilon_ = options_.relative_ray_epsilon * diagonal;
  hit_tolerance_ = options_.relative_hit_tolerance * diagonal;

  // Per face: its triangles prepared for barycentric tests, and the
  // triangle-to-face map that reads Embree's answers.
  triangle_face_.assign(mesh_.triangles.size(), -1);
  face_triangles_.resize(faces_.size());
  for (size_t f = 0; f < faces_.size(); ++f) {
    for (int t : faces_[f].triangles) {
      RASSL_CHECK_MSG(
          t >= 0 && t < static_cast<int>(mesh_.triangles.size()) && triangle_face_[t] == -1,
          "face " << f << " lists triangle " << t);
      triangle_face_[t] = static_cast<int>(f);
      const Eigen::Vector3i& tri = mesh_.triangles[t];
      FaceTriangle ft;
      ft.v0 = mesh_.vertices[tri[0]];
      ft.e1 = mesh_.vertices[tri[1]] - ft.v0;
      ft.e2 = mesh_.vertices[tri[2]] - ft.v0;
      ft.d00 = ft.e1.dot(ft.e1);
      ft.d01 = ft.e1.dot(ft.e2);
      ft.d11 = ft.e2.dot(ft.e2);
      const double denominator = ft.d00 * ft.d11 - ft.d01 * ft.d01;
      RASSL_CHECK_MSG(denominator > 0.0, "degenerate triangle " << t);
      ft.inverse_denominator = 1.0 / denominator;
      face_triangles_[f].push_back(ft);
    }
  }
  for (size_t t = 0; t < triangle_face_.size(); ++t) {
    RASSL_CHECK_MSG(triangle_face_[t] >= 0, "triangle " << t << " is in no face");
  }
}

double ImageSourceSolver::SignedDistance(int face, const Eigen::Vector3d& p) const {
  return faces_[face].normal.dot(p) - faces_[face].offset;
}

bool ImageSourceSolver::InsideFace(int face, const Eigen::Vector3d& p) const {
  // p is on the face's plane: solve p - v0 = b1 e1 + b2 e2 per triangle.
  const double slack = options_.barycentric_tolerance;
  for (const FaceTriangle& ft : face_triangles_[face]) {
    const Eigen::Vector3d w = p - ft.v0;
    const double d20 = w.dot(ft.e1);
    const double d21 = w.dot(ft.e2);
    const double b1 = (ft.d11 * d20 - ft.d01 * d21) * ft.inverse_denominator;
    const double b2 = (ft.d00 * d21 - ft.d01 * d20) * ft.inverse_denominator;
    if (b1 >= -slack && b2 >= -slack && b1 + b2 <= 1.0 + slack) return true;
  }
  return false;
}

std::vector<SpecularPath> ImageSourceSolver::FindPaths(const Eigen::Vector3d& source,
                                                       const Eigen::Vector3d& receiver,
                                                       int max_order,
                                                       ImageSourceStats* stats) const {
  RASSL_CHECK_MSG(source.allFinite(), "source " << source.transpose());
  RASSL_CHECK_MSG(receiver.allFinite(), "receiver " << receiver.transpose());
  RASSL_CHECK_GE(max_order, 0);

  // The DFS from the source itself (order 0, the direct path).
  ImageSourceStats local_stats;
  std::vector<SpecularPath> paths;
  Chain chain;
  chain.images.assign(max_order + 1, source);
  chain.faces.assign(max_order + 1, -1);
  SpecularPath scratch;  // reused by every candidate, copied out when valid
  if ((receiver - source).norm() <= options_.max_path_length) {
    Expand(chain, receiver, max_order, scratch, paths, local_stats);
  }
  if (stats != nullptr) *stats = local_stats;
  return paths;
}

void ImageSourceSolver::Expand(Chain& chain, const Eigen::Vector3d& receiver, int max_order,
                               SpecularPath& scratch, std::vector<SpecularPath>& paths,
                               ImageSourceStats& stats) const {
  // This image: is its path valid?
  ++stats.candidates;
  if (TraceBack(chain, receiver, scratch, stats)) {
    ++stats.valid;
    paths.push_back(scratch);
  }
  if (chain.order == max_order) return;

  // Its children: mirror images across every face that has it strictly on its air side.
  const Eigen::Vector3d parent = chain.images[chain.order];
  const int parent_face = chain.faces[chain.order];
  for (int f = 0; f < static_cast<int>(faces_.size()); ++f) {
    if (f == parent_face) continue;
    const double distance = SignedDistance(f, parent);
    if (distance <= plane_epsilon_) continue;
    const Eigen::Vector3d image = parent - 2.0 * distance * faces_[f].normal;
    if ((receiver - image).norm() > options_.max_path_length) continue;
    ++chain.order;
    chain.images[chain.order] = image;
    chain.faces[chain.order] = f;
    Expand(chain, receiver, max_order, scratch, paths, stats);
    --chain.order;
  }
}

bool ImageSourceSolver::TraceBack(const Chain& chain, const Eigen::Vector3d& receiver,
                                  SpecularPath& path, ImageSourceStats& stats) const {
  const int order = chain.order;
  const Eigen::Vector3d& source = chain.images[0];
  path.order = order;
  path.points.resize(order + 2);
  path.faces.resize(order);
  path.surfaces.resize(order);
  path.points[0] = receiver;
  path.points[order + 1] = source;

  // Cheap test in double: cut each leg with its face's plane, from the receiver back.
  Eigen::Vector3d p = receiver;
  for (int j = order; j >= 1; --j) {
    const int face = chain.faces[j];
    const double distance_p = SignedDistance(face, p);
    if (distance_p <= plane_epsilon_) return false;
    const Eigen::Vector3d& image = chain.images[j];
    const double distance_image = SignedDistance(face, image);  // < 0 by construction
    const double t = distance_p / (distance_p - distance_image);
    const Eigen::Vector3d q = p + t * (image - p);
    if (!InsideFace(face, q)) return false;
    const int slot = order - j;  // reflections listed from the receiver's end
    path.points[slot + 1] = q;
    path.faces[slot] = face;
    path.surfaces[slot] = faces_[face].surface;
    p = q;
  }

  // Embree: each leg's closest hit is its face at the reflection point. Legs
  // leaving a face start a ray epsilon off it, toward the air (float origin).
  for (int i = 0; i < order; ++i) {
    const int face = path.faces[i];
    Eigen::Vector3d from = path.points[i];
    if (i > 0) from += ray_epsilon_ * faces_[path.faces[i - 1]].normal;
    const Eigen::Vector3d delta = path.points[i + 1] - from;
    const double length = delta.norm();
    ++stats.embree_queries;
    const std::optional<EmbreeScene::Hit> hit =
        scene_.ClosestHit(from, delta / length, 0.0, length + hit_tolerance_);
    if (!hit || triangle_face_[hit->triangle] != face ||
        std::abs(hit->t - length) > hit_tolerance_) {
      return false;
    }
  }

  // Embree: the last leg, to the source, is unoccluded.
  Eigen::Vector3d from = path.points[order];
  if (order > 0) from += ray_epsilon_ * faces_[path.faces[order - 1]].normal;
  ++stats.embree_queries;
  if (scene_.Occluded(from, source, ray_epsilon_)) return false;
  path.length = (receiver - chain.images[order]).norm();
  return true;
}

}  // namespace rassl::sim
