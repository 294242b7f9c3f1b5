// The image-source method on a triangle mesh, after pyroomacoustics' libroom
// (libroom_src/room.cpp: image_sources_dfs, is_visible_dfs), which follows
// Allen & Berkley (1979) for boxes and Borish (1984) for general polyhedra.
//
// 1. Depth-first search over mirror images: the source is reflected across
//    every planar face (coplanar triangles merged whatever their material,
//    sim/mesh/planar_faces.h) whose air side holds the parent image strictly,
//    never twice in a row across the same face, up to the maximum order.
//    With ImageSearch::kBeam a face must also meet the parent's beam: the
//    pyramid from the parent image through the convex hull of the parent's
//    face, beyond that face (the beam pruning of beam tracing, Funkhouser et
//    al., "A beam tracing approach to acoustic modeling", SIGGRAPH 1998, used
//    here only as an exact filter on image candidates). A valid path through
//    image I_k (across face f_k) meets the next face on the ray from I_k
//    through its reflection point on f_k, so a face outside the beam can hold
//    no later reflection of any path through I_k: pruning its subtree loses
//    nothing, which the property tests check against kExhaustive.
// 2. Each image is validated by a back-trace from the receiver (with the
//    beam, only an image whose beam holds the receiver: a path ending at it
//    leaves its face toward the receiver inside the beam): each leg is
//    cut with its face's plane in double, the point is located on the face by
//    its 2D grid (sim/mesh/face_index.h: which triangle, so which material, and
//    whether it lies on the face's boundary), and each leg is checked clear:
//    its closest hit is that face at that point, and the final leg to the
//    source is unoccluded. Occluders are part of the mesh: they block legs
//    and are faces that reflect like walls. Where at most kMaxExactOccluders
//    faces can block a leg (those whose plane has some of the room behind
//    it: none in a convex room, the two walls of an L room's inside corner,
//    a box's six faces, the classroom's twelve), a leg is decided in double by where it crosses
//    their planes (ImageSourceSolver::ExactLeg), and Embree is asked only where that is not certain
//    (a crossing within the edge band of a face's boundary, an end on a face's plane, or a path
//    through an edge); else Embree answers every leg. On the shipped scenes and twelve of the
//    standard suite's worlds the outputs are the same files, byte for byte,
//    as with Embree alone (2026-12-23).
// 3. Edges. A reflection point within the edge band of an exterior (convex)
//    edge is dropped: that is diffraction. One on an interior edge or corner
//    (a room's inside corner) is a valid specular path: Embree may then hit
//    the neighbouring face there, consecutive reflections at one point (the
//    corner of two perpendicular walls) need no leg between them, and the same
//    path found again through another order of the corner's faces (A then B,
//    B then A) is dropped, so it counts once.
// Geometry (reflection points, lengths) is double throughout; Embree answers
// visibility only, and path lengths come from image positions.
//
// Limits. Exhaustively the DFS visits up to F (F - 1)^(K - 1) images at order
// K for F faces; the beam keeps those that the faces' layout allows (README:
// 20 boxes at order 4). ImageSourceOptions::max_path_length prunes exactly (a
// path through an image is at least as long as the image's distance to the
// receiver) and bounds the search for a finite impulse-response length.
#include "sim/acoustics/image_sources.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/check.h"
#include "core/error.h"
#include "sim/mesh/convex_hull.h"
#include "sim/mesh/mesh_checks.h"

namespace rassl::sim {
namespace {

// A beam keeps at most this many side planes (its own and its ancestors'
// mirrored): dropping a plane widens the beam, so pruning stays exact.
constexpr size_t kMaxBeamPlanes = 32;  // a bit per plane in BeamCandidates

// Up to this many faces, every face is a candidate for InBeam's own test:
// the hierarchy's box tests cost more than they save. Measured per frame
// (bench/image_sources_benchmark.cpp, 2026-12-23, one core): the scan is 10%
// faster with 8, 12 and 18 faces (L room, box room, classroom), 4% with 126
// (20 boxes), and even with 606 (100 boxes, order 3).
constexpr size_t kMaxScannedFaces = 128;

// The last reflection's faces are those whose mirrored receiver is in the
// parent's beam: up to this many faces tested one by one, each against the
// beam's planes; beyond, plane by plane over the faces still in (fewer
// branches). Measured per frame at order 4 (2026-12-23, one core): one by one
// 10-25% faster with 12-54 faces; plane by plane 15-30% faster with 78-126,
// and 2.6x with 606 (100 boxes, order 3: 17.1 -> 6.5 ms), where this loop was
// 65% of a frame.
constexpr size_t kMaxFacesTestedOneByOne = 64;

// Exact visibility is used where at most this many faces can block a leg:
// each leg is tested against all of them. Measured per frame at order 4
// (bench/image_sources_benchmark.cpp, 2026-12-23): with one box (6 faces)
// it is faster than Embree; with the classroom's lectern and obstacle (12)
// it was slower (233 against 223 us) until the plane and grid tests were
// inlined, then faster (137 against 155 us); with four boxes (24) slower
// (0.33 against 0.29 ms).
constexpr size_t kMaxExactOccluders = 16;

// A copy of the mesh with every normal toward the air.
TriangleMesh OrientedCopy(const TriangleMesh& mesh) {
  TriangleMesh oriented = mesh;
  OrientTowardAir(oriented);
  return oriented;
}

// The convex hull of points on a plane with unit normal n, counter-clockwise
// about n (in the plane's own frame u, v, with u x v = n).
std::vector<Eigen::Vector3d> ConvexHullOnPlane(const std::vector<Eigen::Vector3d>& points,
                                               const Eigen::Vector3d& n) {
  const Eigen::Vector3d u = n.unitOrthogonal();
  const Eigen::Vector3d v = n.cross(u);
  std::vector<Eigen::Vector2d> planar;
  for (const Eigen::Vector3d& p : points) planar.emplace_back(p.dot(u), p.dot(v));
  std::vector<Eigen::Vector3d> hull;
  for (int i : ConvexHull2(planar)) hull.push_back(points[i]);
  return hull;
}

}  // namespace

// The image chain of the current DFS node: images[0] is the source, images[k]
// the mirror of images[k - 1] across faces[k]; beams[k] the side planes
// (unit normal, offset; inside where n.x >= offset) of the pyramid from
// images[k] through faces[k]'s grown hull.
struct ImageSourceSolver::Chain {
  std::vector<Eigen::Vector3d> images;
  std::vector<int> faces;
  std::vector<std::vector<Eigen::Vector4d>> beams;
  std::vector<std::vector<int>> candidates;  // per order: the faces its beam may meet
  // Per face, the receiver mirrored across it, or NaN if the receiver is not
  // strictly on its air side (empty without a receiver); the faces with one.
  std::vector<Eigen::Vector3d> mirrored_receivers;
  std::vector<int> mirroring_faces;
  int order = 0;
};

bool ImageSourceOptions::IsValid() const {
  const auto positive = [](double x) { return std::isfinite(x) && x > 0.0; };
  return !std::isnan(max_path_length) && max_path_length > 0.0 &&
         positive(relative_plane_epsilon) && positive(relative_ray_epsilon) &&
         positive(relative_hit_tolerance) && std::isfinite(barycentric_tolerance) &&
         barycentric_tolerance >= 0.0 && positive(relative_edge_band) && max_candidates >= 1;
}

namespace {

[[noreturn]] void CandidateCapReached(int64_t cap, int max_order, size_t faces) {
  throw Error("image sources", 0,
              fmt::format("more than {} image candidates for one source (order {} on {} planar "
                          "faces), the most one search may try; lower max_order or simplify "
                          "the mesh",
                          cap, max_order, faces));
}

}  // namespace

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
  edge_band_ = options_.relative_edge_band * diagonal;

  // The triangle-to-face map that reads Embree's answers.
  triangle_face_.assign(mesh_.triangles.size(), -1);
  for (size_t f = 0; f < faces_.size(); ++f) {
    for (int t : faces_[f].triangles) {
      RASSL_CHECK_MSG(
          t >= 0 && t < static_cast<int>(mesh_.triangles.size()) && triangle_face_[t] == -1,
          "face " << f << " lists triangle " << t);
      triangle_face_[t] = static_cast<int>(f);
    }
  }
  for (size_t t = 0; t < triangle_face_.size(); ++t) {
    RASSL_CHECK_MSG(triangle_face_[t] >= 0, "triangle " << t << " is in no face");
  }
  face_index_ = BuildFaceIndices(mesh_, faces_, edge_band_, options_.barycentric_tolerance);

  // The faces a leg can cross: a face with every vertex of the room on its
  // air side (a wall of a convex room) cannot be crossed between two of the
  // room's points.
  for (size_t f = 0; f < faces_.size(); ++f) {
    for (const Eigen::Vector3d& v : mesh_.vertices) {
      if (SignedDistance(static_cast<int>(f), v) < -edge_band_) {
        occluders_.push_back(static_cast<int>(f));
        break;
      }
    }
  }
  exact_visibility_ = options_.exact_visibility && occluders_.size() <= kMaxExactOccluders;

  // Each face's outline for the beam: hull, the hull grown by the edge band
  // (so the beam holds every reflection point Locate accepts), bounding sphere.
  face_shapes_.resize(faces_.size());
  for (size_t f = 0; f < faces_.size(); ++f) {
    std::vector<Eigen::Vector3d> points;
    for (int t : faces_[f].triangles) {
      for (int k = 0; k < 3; ++k) points.push_back(mesh_.vertices[mesh_.triangles[t][k]]);
    }
    FaceShape& shape = face_shapes_[f];
    shape.hull = ConvexHullOnPlane(points, faces_[f].normal);
    RASSL_CHECK_GE(shape.hull.size(), 3u);
    Eigen::Vector3d area = Eigen::Vector3d::Zero();  // MakeBeam orients by this winding
    for (size_t i = 0; i < shape.hull.size(); ++i) {
      area += shape.hull[i].cross(shape.hull[(i + 1) % shape.hull.size()]);
    }
    RASSL_CHECK_MSG(area.dot(faces_[f].normal) > 0.0, "face " << f << "'s hull is clockwise");
    shape.centre = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : shape.hull) shape.centre += p;
    shape.centre /= static_cast<double>(shape.hull.size());
    for (const Eigen::Vector3d& p : shape.hull) {
      const Eigen::Vector3d out = (p - shape.centre).normalized();
      shape.grown_hull.push_back(p + 4.0 * edge_band_ * out);
      shape.radius = std::max(shape.radius, (p - shape.centre).norm() + 4.0 * edge_band_);
    }
  }

  // The hierarchy over the faces, for the beam search.
  bvh_faces_.resize(faces_.size());
  for (size_t f = 0; f < faces_.size(); ++f) bvh_faces_[f] = static_cast<int>(f);
  BuildBvh(0, static_cast<int>(faces_.size()));
}

int ImageSourceSolver::BuildBvh(int first, int count) {
  // This node's box, then a median split along the longest axis of the
  // faces' centres, down to leaves of a few faces.
  constexpr int kLeafSize = 4;
  const int node = static_cast<int>(bvh_.size());
  bvh_.emplace_back();
  Eigen::AlignedBox3d box, centres;
  for (int i = first; i < first + count; ++i) {
    for (const Eigen::Vector3d& p : face_shapes_[bvh_faces_[i]].grown_hull) box.extend(p);
    centres.extend(face_shapes_[bvh_faces_[i]].centre);
  }
  bvh_[node].box = box;
  if (count <= kLeafSize) {
    bvh_[node].first = first;
    bvh_[node].count = count;
    return node;
  }
  int axis = 0;
  centres.sizes().maxCoeff(&axis);
  const int half = count / 2;
  std::nth_element(bvh_faces_.begin() + first, bvh_faces_.begin() + first + half,
                   bvh_faces_.begin() + first + count, [&](int a, int b) {
                     return face_shapes_[a].centre[axis] < face_shapes_[b].centre[axis];
                   });
  const int left = BuildBvh(first, half);
  const int right = BuildBvh(first + half, count - half);
  bvh_[node].left = left;
  bvh_[node].right = right;
  return node;
}

void ImageSourceSolver::BeamCandidates(const Chain& chain, std::vector<int>& faces) const {
  // Boxes wholly behind the parent's face, or wholly outside a side plane of
  // its beam, hold no candidate. A box wholly inside a plane has children
  // wholly inside it too: each stack entry carries the planes still to test.
  // In a room of few faces, all of them (kMaxScannedFaces).
  faces.clear();
  if (faces_.size() <= kMaxScannedFaces) {
    for (size_t f = 0; f < faces_.size(); ++f) faces.push_back(static_cast<int>(f));
    return;
  }
  const PlanarFace& parent = faces_[chain.faces[chain.order]];
  const std::vector<Eigen::Vector4d>& planes = chain.beams[chain.order];
  const uint32_t all = planes.size() >= 32 ? ~0u : (1u << planes.size()) - 1u;
  std::pair<int, uint32_t> stack[64];
  int top = 0;
  stack[top++] = {0, all};
  while (top > 0) {
    const auto [index, active] = stack[--top];
    const BvhNode& node = bvh_[index];
    const Eigen::Vector3d centre = node.box.center();
    const Eigen::Vector3d half = 0.5 * node.box.sizes();
    const double reach =
        parent.normal.dot(centre) + parent.normal.cwiseAbs().dot(half) - parent.offset;
    if (reach <= -edge_band_) continue;
    uint32_t still = active;
    bool outside = false;
    for (uint32_t bits = active; bits != 0; bits &= bits - 1) {
      const int k = __builtin_ctz(bits);
      const Eigen::Vector4d& plane = planes[k];
      const double middle = plane.head<3>().dot(centre) - plane[3];
      const double extent = plane.head<3>().cwiseAbs().dot(half);
      if (middle + extent < -plane_epsilon_) {
        outside = true;
        break;
      }
      if (middle - extent >= 0.0) still &= ~(1u << k);
    }
    if (outside) continue;
    if (node.left < 0) {
      for (int i = node.first; i < node.first + node.count; ++i) faces.push_back(bvh_faces_[i]);
    } else {
      RASSL_CHECK_LT(top + 2, 64);
      stack[top++] = {node.left, still};
      stack[top++] = {node.right, still};
    }
  }
}

Eigen::Vector3d ImageSourceSolver::OffsetDirection(int face, const FaceLocation& location) const {
  // Off a face along its normal; off an interior edge or corner into the
  // wedge of air between its faces (the sum of their normals).
  Eigen::Vector3d direction = faces_[face].normal;
  if (location.kind == FaceLocation::Kind::kOnInteriorEdge) {
    for (int neighbour : location.neighbour_faces) {
      if (neighbour >= 0) direction += faces_[neighbour].normal;
    }
    direction.normalize();
  }
  return direction;
}

void ImageSourceSolver::MirrorAcrossFaces(const Eigen::Vector3d& p,
                                          std::vector<Eigen::Vector3d>& mirrored,
                                          std::vector<int>* mirroring) const {
  mirrored.resize(faces_.size());
  if (mirroring != nullptr) mirroring->clear();
  for (size_t f = 0; f < faces_.size(); ++f) {
    const double distance = SignedDistance(static_cast<int>(f), p);
    const bool air_side = distance > plane_epsilon_;
    mirrored[f] = air_side ? Eigen::Vector3d(p - 2.0 * distance * faces_[f].normal)
                           : Eigen::Vector3d::Constant(std::nan(""));
    if (air_side && mirroring != nullptr) mirroring->push_back(static_cast<int>(f));
  }
}

ImageSourceSolver::Leg ImageSourceSolver::ExactLeg(const Eigen::Vector3d& a,
                                                   const Eigen::Vector3d& b, int from,
                                                   int to) const {
  // A leg is blocked where it crosses a face's plane strictly between its
  // ends at a point on the face, farther than the edge band from its
  // boundary; clear where it crosses no face's plane on the face or near it.
  // Embree answers both the same (its float error is far below the band);
  // what lies between, a crossing near a boundary, an end on a face's plane
  // or a crossing within the hit tolerance of an end, is left to it.
  double length = -1.0;  // |b - a|, once a crossing needs it
  for (const int g : occluders_) {
    if (g == from || g == to) continue;
    const double sa = SignedDistance(g, a), sb = SignedDistance(g, b);
    if ((sa > plane_epsilon_ && sb > plane_epsilon_) ||
        (sa < -plane_epsilon_ && sb < -plane_epsilon_)) {
      continue;
    }
    if (std::abs(sa) <= plane_epsilon_ || std::abs(sb) <= plane_epsilon_) return Leg::kUnsure;
    const double t = sa / (sa - sb);
    if (length < 0.0) length = (b - a).norm();
    if (t * length <= hit_tolerance_ || (1.0 - t) * length <= hit_tolerance_) return Leg::kUnsure;
    switch (face_index_[g].ContactAt(a + t * (b - a))) {
      case FaceIndex::Contact::kOff:
        continue;
      case FaceIndex::Contact::kOn:
        return Leg::kBlocked;
      case FaceIndex::Contact::kNearBoundary:
        return Leg::kUnsure;
    }
  }
  return Leg::kClear;
}

void ImageSourceSolver::MakeBeam(Chain& chain) const {
  // Side planes through the image and each edge of its face's grown hull,
  // inside toward the hull: the hull runs counter-clockwise about the face's
  // normal and the image is behind the face, so (a - apex) x (b - apex) for
  // an edge a -> b points inward (its dot with x - apex, for x on the face
  // left of the edge, is twice that triangle's area times the image's depth).
  const Eigen::Vector3d& apex = chain.images[chain.order];
  const int face = chain.faces[chain.order];
  const FaceShape& shape = face_shapes_[face];
  std::vector<Eigen::Vector4d>& planes = chain.beams[chain.order];
  planes.clear();

  const size_t corners = shape.grown_hull.size();
  for (size_t i = 0; i < corners; ++i) {
    const Eigen::Vector3d a = shape.grown_hull[i] - apex;
    const Eigen::Vector3d b = shape.grown_hull[i + 1 < corners ? i + 1 : 0] - apex;
    Eigen::Vector3d m = a.cross(b);
    const double norm = m.norm();
    if (!(norm > 0.0)) continue;  // a degenerate edge bounds nothing
    m *= 1.0 / norm;
    planes.emplace_back(m.x(), m.y(), m.z(), m.dot(apex));
  }

  // The parent's beam mirrored across this face: the ray that reached this
  // face inside the parent's beam leaves it inside that beam's mirror image
  // (same apex, this image). A plane m.x >= c maps to m'.x >= c - 2 d (m.n)
  // with m' = m - 2 (m.n) n, for the face n.x = d.
  if (chain.order >= 2) {
    const Eigen::Vector3d& n = faces_[face].normal;
    const double d = faces_[face].offset;
    for (const Eigen::Vector4d& plane : chain.beams[chain.order - 1]) {
      if (planes.size() >= kMaxBeamPlanes) break;  // fewer planes: a wider beam, still exact
      const Eigen::Vector3d m = plane.head<3>();
      const double mn = m.dot(n);
      const Eigen::Vector3d mirrored = m - 2.0 * mn * n;
      planes.emplace_back(mirrored.x(), mirrored.y(), mirrored.z(), plane[3] - 2.0 * d * mn);
    }
  }
}

bool ImageSourceSolver::InBeam(const Chain& chain, int face) const {
  // The candidate must reach the air side of the parent's face...
  const int parent_face = chain.faces[chain.order];
  const FaceShape& shape = face_shapes_[face];
  if (SignedDistance(parent_face, shape.centre) + shape.radius <= -edge_band_) return false;
  double highest = -std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p : shape.hull)
    highest = std::max(highest, SignedDistance(parent_face, p));
  if (highest <= -edge_band_) return false;

  // ...and have a point inside every side plane of the beam (sphere first).
  for (const Eigen::Vector4d& plane : chain.beams[chain.order]) {
    const Eigen::Vector3d m = plane.head<3>();
    if (m.dot(shape.centre) - plane[3] >= shape.radius) continue;  // wholly inside
    if (m.dot(shape.centre) - plane[3] < -shape.radius - plane_epsilon_) return false;
    bool any = false;
    for (const Eigen::Vector3d& p : shape.grown_hull) {
      if (m.dot(p) - plane[3] >= -plane_epsilon_) {
        any = true;
        break;
      }
    }
    if (!any) return false;
  }
  return true;
}

bool ImageSourceSolver::ReceiverInBeam(const Chain& chain,
                                       const Eigen::Vector3d& mirrored_receiver) const {
  // A last reflection on a face at q sends the ray to the receiver; mirrored
  // across the face, the ray from the parent image through q goes on to the
  // mirrored receiver, so that point is inside the parent's beam (a cone from
  // the image). Else no path ends with this face.
  if (std::isnan(mirrored_receiver.x())) return false;
  const std::vector<Eigen::Vector4d>& planes = chain.beams[chain.order];
  return InPlanes(planes.data(), static_cast<int>(planes.size()), mirrored_receiver);
}

bool ImageSourceSolver::InPlanes(const Eigen::Vector4d* planes, int count,
                                 const Eigen::Vector3d& p) const {
  for (int k = 0; k < count; ++k) {
    if (planes[k].head<3>().dot(p) - planes[k][3] < -plane_epsilon_) return false;
  }
  return true;
}

// The DFS over images: visit(chain) for each image, children across every
// face the search allows. `receiver` (may be null) prunes by max_path_length.
template <typename Visit>
void ImageSourceSolver::Expand(Chain& chain, const Eigen::Vector3d* receiver, int max_order,
                               Visit& visit) const {
  const bool beam = options_.search == ImageSearch::kBeam && chain.order > 0;
  if (beam && chain.order < max_order) {
    // Its beam, which its children need: a path ending at this image reaches
    // the receiver through this face, so the receiver is in the beam (as the
    // mirrored one is for the last reflection, below), else the image is
    // visited without being traced back.
    MakeBeam(chain);
    const bool reachable = receiver == nullptr ||
                           (SignedDistance(chain.faces[chain.order], *receiver) > plane_epsilon_ &&
                            ReceiverInBeam(chain, *receiver));
    visit(chain, reachable);
  } else {
    visit(chain, true);
  }
  if (chain.order == max_order) return;

  // Its children: mirror images across every face that has it strictly on its
  // air side (and that its beam meets).
  std::vector<int>& candidates = chain.candidates[chain.order];
  const bool last = receiver != nullptr && chain.order + 1 == max_order;
  if (beam && last) {
    // The last reflection: faces whose mirrored receiver is in the beam (a
    // point test per face is cheaper here than the hierarchy's box tests,
    // which made 100 boxes 1.6x slower).
    if (faces_.size() <= kMaxFacesTestedOneByOne) {
      candidates.clear();
      for (int f = 0; f < static_cast<int>(faces_.size()); ++f) {
        if (ReceiverInBeam(chain, chain.mirrored_receivers[f])) candidates.push_back(f);
      }
    } else {
      // Plane by plane over the faces still in: ReceiverInBeam's tests in
      // fewer branches.
      candidates = chain.mirroring_faces;
      for (const Eigen::Vector4d& plane : chain.beams[chain.order]) {
        size_t kept = 0;
        for (const int f : candidates) {
          candidates[kept] = f;
          kept += plane.head<3>().dot(chain.mirrored_receivers[f]) - plane[3] >= -plane_epsilon_;
        }
        candidates.resize(kept);
        if (kept == 0) break;
      }
    }
  } else if (beam) {
    BeamCandidates(chain, candidates);
  } else {
    candidates.resize(faces_.size());
    for (size_t f = 0; f < faces_.size(); ++f) candidates[f] = static_cast<int>(f);
  }
  const Eigen::Vector3d parent = chain.images[chain.order];
  const int parent_face = chain.faces[chain.order];
  const bool limited_length = std::isfinite(options_.max_path_length);
  for (const int f : candidates) {
    if (f == parent_face) continue;
    const double distance = SignedDistance(f, parent);
    if (distance <= plane_epsilon_) continue;
    const Eigen::Vector3d image = parent - 2.0 * distance * faces_[f].normal;
    if (receiver != nullptr && limited_length &&
        (*receiver - image).norm() > options_.max_path_length) {
      continue;
    }
    if (beam && !InBeam(chain, f)) continue;
    ++chain.order;
    chain.images[chain.order] = image;
    chain.faces[chain.order] = f;
    Expand(chain, receiver, max_order, visit);
    --chain.order;
  }
}

std::vector<SpecularPath> ImageSourceSolver::FindPaths(const Eigen::Vector3d& source,
                                                       const Eigen::Vector3d& receiver,
                                                       int max_order,
                                                       ImageSourceStats* stats) const {
  RASSL_CHECK_MSG(source.allFinite(), "source " << source.transpose());
  RASSL_CHECK_MSG(receiver.allFinite(), "receiver " << receiver.transpose());
  RASSL_CHECK_GE(max_order, 0);

  // The DFS from the source itself (order 0, the direct path), each image
  // traced back as soon as it is made.
  ImageSourceStats local_stats;
  std::vector<SpecularPath> paths;
  std::vector<bool> on_edge;
  Chain chain;
  chain.images.assign(max_order + 1, source);
  chain.faces.assign(max_order + 1, -1);
  chain.beams.resize(max_order + 1);
  chain.candidates.resize(max_order + 1);
  MirrorAcrossFaces(receiver, chain.mirrored_receivers, &chain.mirroring_faces);
  // Each candidate is traced into the slot after the last valid path, so a
  // valid path is never copied and a failed one leaves its slot (and its
  // vectors' storage) to the next candidate.
  bool spare = false;  // paths.back() holds a failed candidate
  auto visit = [&](const Chain& c, bool reachable) {
    if (++local_stats.candidates > options_.max_candidates) {
      CandidateCapReached(options_.max_candidates, max_order, faces_.size());
    }
    if (!reachable) return;
    ++local_stats.traced;
    if (!spare) paths.emplace_back();
    bool edge = false;
    spare = !TraceBack(c, receiver, paths.back(), edge, local_stats);
    if (!spare) on_edge.push_back(edge);
  };
  if ((receiver - source).norm() <= options_.max_path_length) {
    Expand(chain, &receiver, max_order, visit);
  }
  if (spare) paths.pop_back();
  SortAndDropEdgeDuplicates(paths, on_edge, local_stats);
  if (stats != nullptr) *stats = local_stats;
  return paths;
}

ImageTree ImageSourceSolver::BuildImageTree(const Eigen::Vector3d& source, int max_order) const {
  RASSL_CHECK_MSG(source.allFinite(), "source " << source.transpose());
  RASSL_CHECK_GE(max_order, 0);
  ImageTree tree;
  tree.source_ = source;
  tree.max_order_ = max_order;

  // The same DFS, recording each image with its parent instead of tracing
  // it, and each inner image's beam (Expand made it before the visit), which
  // FindPaths(tree, ...) tests a receiver against as a fresh search does.
  Chain chain;
  chain.images.assign(max_order + 1, source);
  chain.faces.assign(max_order + 1, -1);
  chain.beams.resize(max_order + 1);
  chain.candidates.resize(max_order + 1);
  std::vector<int> parents(max_order + 2, -1);  // node index per order on the current branch
  const bool beam = options_.search == ImageSearch::kBeam;
  auto visit = [&](const Chain& c, bool /*reachable: no receiver here*/) {
    const int parent = c.order == 0 ? -1 : parents[c.order - 1];
    if (static_cast<int64_t>(tree.nodes_.size()) >= options_.max_candidates) {
      CandidateCapReached(options_.max_candidates, max_order, faces_.size());
    }
    ImageTree::Node node{c.images[c.order], c.faces[c.order], parent, c.order};
    if (beam && c.order > 0 && c.order < max_order) {
      const std::vector<Eigen::Vector4d>& planes = c.beams[c.order];
      node.beam_first = static_cast<int>(tree.beam_planes_.size());
      node.beam_count = static_cast<int>(planes.size());
      tree.beam_planes_.insert(tree.beam_planes_.end(), planes.begin(), planes.end());
    }
    tree.nodes_.push_back(node);
    parents[c.order] = static_cast<int>(tree.nodes_.size()) - 1;
  };
  Expand(chain, nullptr, max_order, visit);
  return tree;
}

std::vector<SpecularPath> ImageSourceSolver::FindPaths(const ImageTree& tree,
                                                       const Eigen::Vector3d& receiver,
                                                       ImageSourceStats* stats) const {
  RASSL_CHECK_MSG(receiver.allFinite(), "receiver " << receiver.transpose());
  return TreePaths(tree, receiver, /*turned=*/false, stats);
}

std::vector<SpecularPath> ImageSourceSolver::FindPathsToTreeSource(const Eigen::Vector3d& source,
                                                                   const ImageTree& tree,
                                                                   ImageSourceStats* stats) const {
  RASSL_CHECK_MSG(source.allFinite(), "source " << source.transpose());
  // A specular path is the same both ways (the same legs and faces): the
  // tree's source, standing still, is the receiver here, and its beams tell
  // which face sequences `source` may reach it by (exactly, as they tell a
  // fresh search). Each is traced from `source`'s own images across the
  // sequence turned round, as a fresh search from `source` traces it, so the
  // paths are the same to the last bit, ties at an edge decided alike.
  return TreePaths(tree, source, /*turned=*/true, stats);
}

std::vector<SpecularPath> ImageSourceSolver::TreePaths(const ImageTree& tree,
                                                       const Eigen::Vector3d& receiver, bool turned,
                                                       ImageSourceStats* stats) const {
  RASSL_CHECK_GT(tree.size(), 0);
  ImageSourceStats local_stats;
  std::vector<SpecularPath> paths;
  std::vector<bool> on_edge;
  TraceTree(tree, receiver, turned, paths, on_edge, local_stats);
  SortAndDropEdgeDuplicates(paths, on_edge, local_stats);
  if (stats != nullptr) *stats = local_stats;
  return paths;
}

void ImageSourceSolver::TraceTree(const ImageTree& tree, const Eigen::Vector3d& receiver,
                                  bool turned, std::vector<SpecularPath>& paths,
                                  std::vector<bool>& on_edge, ImageSourceStats& local_stats) const {
  Chain chain;
  chain.images.assign(tree.max_order_ + 1, tree.source_);
  chain.faces.assign(tree.max_order_ + 1, -1);
  bool spare = false;  // paths.back() holds a failed candidate, as in FindPaths above
  // Turned: `receiver` is the source, and each sequence is traced from its
  // images (across the faces in the other order) back to the tree's source.
  Chain from_source;
  if (turned) {
    // A fresh search from a source farther than max_path_length finds nothing.
    if ((tree.source_ - receiver).norm() > options_.max_path_length) return;
    from_source.images.assign(tree.max_order_ + 1, receiver);
    from_source.faces.assign(tree.max_order_ + 1, -1);
  }
  const auto source_chain = [&]() {
    // The images a fresh search from the source makes for this sequence, by
    // its arithmetic; false where it would not make them (an image not
    // strictly on a face's air side, or farther than max_path_length).
    from_source.order = chain.order;
    const Eigen::Vector3d& array = tree.source_;
    for (int m = 1; m <= chain.order; ++m) {
      const int f = chain.faces[chain.order + 1 - m];
      const Eigen::Vector3d& parent = from_source.images[m - 1];
      const double distance = SignedDistance(f, parent);
      if (distance <= plane_epsilon_) return false;
      from_source.images[m] = parent - 2.0 * distance * faces_[f].normal;
      from_source.faces[m] = f;
      if ((array - from_source.images[m]).norm() > options_.max_path_length) return false;
    }
    return true;
  };

  // The receiver's tests of a fresh beam search (Expand): an inner image is
  // traced if the receiver is on its face's air side and in its beam, one of
  // the last order if the receiver mirrored across its face is in its
  // parent's beam. Images without a kept beam (the exhaustive search's) are
  // all traced.
  std::vector<Eigen::Vector3d> mirrored_receivers;
  MirrorAcrossFaces(receiver, mirrored_receivers, nullptr);
  const auto reachable = [&](const ImageTree::Node& node) {
    if (node.beam_first >= 0) {
      return SignedDistance(node.face, receiver) > plane_epsilon_ &&
             InPlanes(tree.beam_planes_.data() + node.beam_first, node.beam_count, receiver);
    }
    if (node.parent < 0) return true;
    const ImageTree::Node& parent = tree.nodes_[node.parent];
    if (parent.beam_first < 0) return true;
    const Eigen::Vector3d& mirrored = mirrored_receivers[node.face];
    return !std::isnan(mirrored.x()) &&
           InPlanes(tree.beam_planes_.data() + parent.beam_first, parent.beam_count, mirrored);
  };

  // Each node's chain from its ancestors (depth-first order: a node's
  // ancestors are the last nodes seen at each lower order).
  for (const ImageTree::Node& node : tree.nodes_) {
    chain.order = node.order;
    chain.images[node.order] = node.image;
    chain.faces[node.order] = node.face;
    // (Turned, source_chain applies the limit as a fresh search would.)
    if (!turned && (receiver - node.image).norm() > options_.max_path_length) continue;
    ++local_stats.candidates;
    if (!reachable(node)) continue;
    if (turned && !source_chain()) continue;
    ++local_stats.traced;
    if (!spare) paths.emplace_back();
    bool edge = false;
    spare = turned ? !TraceBack(from_source, tree.source_, paths.back(), edge, local_stats)
                   : !TraceBack(chain, receiver, paths.back(), edge, local_stats);
    if (!spare) on_edge.push_back(edge);
  }
  if (spare) paths.pop_back();
}

void ImageSourceSolver::SortAndDropEdgeDuplicates(std::vector<SpecularPath>& paths,
                                                  std::vector<bool>& on_edge,
                                                  ImageSourceStats& stats) const {
  // The exhaustive search's depth-first order: by face sequence from the
  // source, a prefix first. In rooms of up to kMaxScannedFaces faces the
  // beam search visits faces in increasing order too, so this is a check;
  // the hierarchy's order needs the sort (sorting each image's candidates
  // instead cost 7% with 606 faces).
  const auto before = [](const SpecularPath& a, const SpecularPath& b) {
    return std::lexicographical_compare(a.faces.rbegin(), a.faces.rend(), b.faces.rbegin(),
                                        b.faces.rend());
  };
  if (!std::is_sorted(paths.begin(), paths.end(), before)) {
    std::vector<size_t> order(paths.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return before(paths[a], paths[b]); });
    std::vector<SpecularPath> sorted;
    std::vector<bool> sorted_on_edge;
    for (size_t i : order) {
      sorted.push_back(std::move(paths[i]));
      sorted_on_edge.push_back(on_edge[i]);
    }
    paths = std::move(sorted);
    on_edge = std::move(sorted_on_edge);
  }

  // A path through an interior edge or corner of perpendicular faces is
  // found once per order of those faces, with the same image (so length) and
  // the same points within the edge band: keep the first.
  std::vector<int> edge_paths;
  for (size_t i = 0; i < paths.size(); ++i) {
    if (on_edge[i]) edge_paths.push_back(static_cast<int>(i));
  }
  if (edge_paths.size() < 2) {
    stats.valid = static_cast<int64_t>(paths.size());
    return;
  }
  const auto same = [&](const SpecularPath& a, const SpecularPath& b) {
    if (a.order != b.order || std::abs(a.length - b.length) > 16.0 * plane_epsilon_) return false;
    for (size_t k = 0; k < a.points.size(); ++k) {
      if ((a.points[k] - b.points[k]).norm() > 4.0 * edge_band_) return false;
    }
    return true;
  };
  std::vector<bool> drop(paths.size(), false);
  for (size_t i = 0; i < edge_paths.size(); ++i) {
    if (drop[edge_paths[i]]) continue;
    for (size_t j = i + 1; j < edge_paths.size(); ++j) {
      if (!drop[edge_paths[j]] && same(paths[edge_paths[i]], paths[edge_paths[j]])) {
        drop[edge_paths[j]] = true;
        ++stats.edge_duplicates;
      }
    }
  }
  size_t kept = 0;
  for (size_t i = 0; i < paths.size(); ++i) {
    if (drop[i]) continue;
    if (kept != i) paths[kept] = std::move(paths[i]);
    ++kept;
  }
  paths.resize(kept);
  stats.valid = static_cast<int64_t>(paths.size());
}

bool ImageSourceSolver::TraceBack(const Chain& chain, const Eigen::Vector3d& receiver,
                                  SpecularPath& path, bool& on_edge,
                                  ImageSourceStats& stats) const {
  const int order = chain.order;
  const Eigen::Vector3d& source = chain.images[0];
  path.order = order;
  path.points.resize(order + 2);
  path.faces.resize(order);
  path.surfaces.resize(order);
  path.points[0] = receiver;
  path.points[order + 1] = source;
  on_edge = false;

  // Cheap test in double: cut each leg with its face's plane, from the
  // receiver back, and locate the point on its face.
  constexpr int kMaxLocations = 64;
  FaceLocation locations[kMaxLocations];
  RASSL_CHECK_LE(order, kMaxLocations);
  Eigen::Vector3d p = receiver;
  for (int j = order; j >= 1; --j) {
    const int face = chain.faces[j];
    const int slot = order - j;  // reflections listed from the receiver's end
    const double distance_p = SignedDistance(face, p);
    Eigen::Vector3d q = p;
    if (distance_p <= plane_epsilon_) {
      // Only a reflection at an interior edge of this face may be followed
      // by one on this face at the same point (a corner reflection).
      const bool corner = slot > 0 && distance_p >= -edge_band_ &&
                          locations[slot - 1].kind == FaceLocation::Kind::kOnInteriorEdge &&
                          std::find(locations[slot - 1].neighbour_faces.begin(),
                                    locations[slot - 1].neighbour_faces.end(),
                                    face) != locations[slot - 1].neighbour_faces.end();
      if (!corner) return false;
    } else {
      const Eigen::Vector3d& image = chain.images[j];
      const double distance_image = SignedDistance(face, image);  // < 0 by construction
      const double t = distance_p / (distance_p - distance_image);
      q = p + t * (image - p);
    }
    locations[slot] = face_index_[face].Locate(q);
    if (locations[slot].kind == FaceLocation::Kind::kOutside) return false;
    on_edge = on_edge || locations[slot].kind == FaceLocation::Kind::kOnInteriorEdge;
    path.points[slot + 1] = q;
    path.faces[slot] = face;
    path.surfaces[slot] = mesh_.triangle_surfaces[locations[slot].triangle];
    p = q;
  }

  // Embree: each leg's closest hit is its face at the reflection point (or,
  // at an interior edge, the face across it). Legs leaving a face start a ray
  // epsilon off it, toward the air (float origin); a leg between two
  // reflections at one corner point has no length to check.
  // Exact visibility first where the path meets no edge (an edge's legs are
  // Embree's, with the corner rules below).
  const bool exact = exact_visibility_ && !on_edge;
  for (int i = 0; i < order; ++i) {
    const int face = path.faces[i];
    if (exact) {
      const Leg leg =
          ExactLeg(path.points[i], path.points[i + 1], i > 0 ? path.faces[i - 1] : -1, face);
      if (leg == Leg::kBlocked) return false;
      if (leg == Leg::kClear) continue;
    }
    Eigen::Vector3d from = path.points[i];
    if (i > 0) from += ray_epsilon_ * OffsetDirection(path.faces[i - 1], locations[i - 1]);
    const Eigen::Vector3d delta = path.points[i + 1] - from;
    const double length = delta.norm();
    if (i > 0 && (path.points[i + 1] - path.points[i]).norm() <= edge_band_) continue;
    ++stats.embree_queries;
    const std::optional<EmbreeScene::Hit> hit =
        scene_.ClosestHit(from, delta / length, 0.0, length + hit_tolerance_);
    if (!hit || std::abs(hit->t - length) > hit_tolerance_) return false;
    const int hit_face = triangle_face_[hit->triangle];
    const FaceLocation& at = locations[i];
    const bool across_edge = at.kind == FaceLocation::Kind::kOnInteriorEdge &&
                             std::find(at.neighbour_faces.begin(), at.neighbour_faces.end(),
                                       hit_face) != at.neighbour_faces.end();
    if (hit_face != face && !across_edge) return false;
  }

  // The last leg, to the source, is unoccluded.
  path.length = (receiver - chain.images[order]).norm();
  if (exact) {
    const Leg leg =
        ExactLeg(path.points[order], source, order > 0 ? path.faces[order - 1] : -1, -1);
    if (leg == Leg::kBlocked) return false;
    if (leg == Leg::kClear) return true;
  }
  Eigen::Vector3d from = path.points[order];
  if (order > 0)
    from += ray_epsilon_ * OffsetDirection(path.faces[order - 1], locations[order - 1]);
  ++stats.embree_queries;
  return !scene_.Occluded(from, source, ray_epsilon_);
}

}  // namespace rassl::sim
