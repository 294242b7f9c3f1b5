// Embree 3 behind one wrapper, following the shape of Embree's
// tutorials/minimal/minimal.cpp (v3.13.5): one device with an error callback,
// a scene of one triangle geometry, explicit commits, and reference counts
// released in the destructor. Every Embree error is a broken invariant here
// (rassl checks meshes and rays before Embree sees them), so the callback
// aborts with Embree's message through RASSL_CHECK.
#include "sim/acoustics/embree_scene.h"

#include <embree3/rtcore.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "core/check.h"

namespace rassl::sim {
namespace {

// Embree's error callback: the one place its C errors enter rassl.
void OnEmbreeError(void* /*user*/, RTCError code, const char* message) {
  RASSL_CHECK_MSG(code == RTC_ERROR_NONE, "Embree error "
                                              << static_cast<int>(code) << ": "
                                              << (message != nullptr ? message : "(no message)"));
}

bool IsFinite(const Eigen::Vector3d& v) { return v.allFinite(); }

// Checks a ray before it reaches Embree, which aborts on NaN.
void CheckRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) {
  RASSL_CHECK_MSG(IsFinite(origin), "ray origin " << origin.transpose());
  RASSL_CHECK_MSG(IsFinite(direction), "ray direction " << direction.transpose());
  const Eigen::Vector3f direction_f = direction.cast<float>();
  RASSL_CHECK_MSG(direction_f.squaredNorm() > 0.0f,
                  "zero ray direction " << direction.transpose() << " from " << origin.transpose());
}

// An Embree ray from double inputs; float only from here on.
RTCRay MakeRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_near,
               double t_far) {
  RTCRay ray{};
  ray.org_x = static_cast<float>(origin.x());
  ray.org_y = static_cast<float>(origin.y());
  ray.org_z = static_cast<float>(origin.z());
  ray.dir_x = static_cast<float>(direction.x());
  ray.dir_y = static_cast<float>(direction.y());
  ray.dir_z = static_cast<float>(direction.z());
  ray.tnear = static_cast<float>(t_near);
  ray.tfar = static_cast<float>(t_far);
  ray.time = 0.0f;
  ray.mask = std::numeric_limits<unsigned>::max();
  ray.id = 0;
  ray.flags = 0;
  return ray;
}

}  // namespace

struct EmbreeScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  int triangle_count = 0;

  ~Impl() {
    // Release in reverse order of creation; the scene holds the geometry.
    if (scene != nullptr) rtcReleaseScene(scene);
    if (device != nullptr) rtcReleaseDevice(device);
  }
};

EmbreeScene::EmbreeScene(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
  // Check the mesh: Embree silently drops triangles with NaN or bad indices.
  const int vertex_count = static_cast<int>(mesh.vertices.size());
  RASSL_CHECK_GT(mesh.triangles.size(), 0u);
  for (int i = 0; i < vertex_count; ++i) {
    RASSL_CHECK_MSG(IsFinite(mesh.vertices[i]),
                    "vertex " << i << " is " << mesh.vertices[i].transpose());
  }
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector3i& tri = mesh.triangles[t];
    RASSL_CHECK_MSG(tri.minCoeff() >= 0 && tri.maxCoeff() < vertex_count,
                    "triangle " << t << " has indices " << tri.transpose() << " with "
                                << vertex_count << " vertices");
  }

  // One device, whose errors abort through OnEmbreeError.
  impl_->device = rtcNewDevice(nullptr);
  RASSL_CHECK_MSG(impl_->device != nullptr,
                  "cannot create an Embree device, error " << rtcGetDeviceError(nullptr));
  rtcSetDeviceErrorFunction(impl_->device, OnEmbreeError, nullptr);

  // The triangles as one geometry, copied into Embree-owned buffers in float.
  RTCGeometry geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                                                               RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                               mesh.vertices.size()));
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    for (int k = 0; k < 3; ++k) vertices[3 * i + k] = static_cast<float>(mesh.vertices[i][k]);
  }
  auto* indices = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                              3 * sizeof(unsigned), mesh.triangles.size()));
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) indices[3 * t + k] = static_cast<unsigned>(mesh.triangles[t][k]);
  }
  rtcCommitGeometry(geometry);

  // A robust scene (no precision-losing shortcuts: watertight edges), high build
  // quality since it is built once and queried millions of times.
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  const unsigned geometry_id = rtcAttachGeometry(impl_->scene, geometry);
  RASSL_CHECK_EQ(geometry_id, 0u);
  rtcReleaseGeometry(geometry);  // the scene keeps its own reference
  rtcCommitScene(impl_->scene);
  impl_->triangle_count = static_cast<int>(mesh.triangles.size());
}

EmbreeScene::~EmbreeScene() = default;
EmbreeScene::EmbreeScene(EmbreeScene&&) noexcept = default;
EmbreeScene& EmbreeScene::operator=(EmbreeScene&&) noexcept = default;

int EmbreeScene::triangle_count() const { return impl_->triangle_count; }

std::optional<EmbreeScene::Hit> EmbreeScene::ClosestHit(const Eigen::Vector3d& origin,
                                                        const Eigen::Vector3d& direction,
                                                        double t_near, double t_far) const {
  // Validate the query, then trace one ray with its own context (thread-safe).
  CheckRay(origin, direction);
  RASSL_CHECK_MSG(std::isfinite(t_near) && t_near >= 0.0 && !std::isnan(t_far) && t_far >= t_near,
                  "ray interval [" << t_near << ", " << t_far << "]");
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit ray_hit{};
  ray_hit.ray = MakeRay(origin, direction, t_near, t_far);
  ray_hit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  ray_hit.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &ray_hit);
  if (ray_hit.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  return Hit{static_cast<int>(ray_hit.hit.primID), static_cast<double>(ray_hit.ray.tfar)};
}

bool EmbreeScene::Occluded(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                           double epsilon) const {
  // The segment as a unit ray over [epsilon, length - epsilon].
  RASSL_CHECK_MSG(IsFinite(from) && IsFinite(to),
                  "segment " << from.transpose() << " to " << to.transpose());
  RASSL_CHECK_MSG(std::isfinite(epsilon) && epsilon >= 0.0, "epsilon " << epsilon);
  const Eigen::Vector3d delta = to - from;
  const double length = delta.norm();
  if (length <= 2.0 * epsilon) return false;
  const Eigen::Vector3d direction = delta / length;
  CheckRay(from, direction);

  // rtcOccluded1 sets tfar to -inf when anything is hit.
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray = MakeRay(from, direction, epsilon, length - epsilon);
  rtcOccluded1(impl_->scene, &context, &ray);
  return ray.tfar < 0.0f;
}

}  // namespace rassl::sim
