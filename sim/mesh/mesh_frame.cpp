// Mesh up axis and unit scale (sim/mesh/mesh_frame.h). The hint's thresholds are
// loose on purpose: it only adds a suggestion to a refusal that happens
// anyway (a source or array outside the air), never refuses by itself, so a
// tall stairwell or a 300 m hangar is not turned away for its shape.
#include "sim/mesh/mesh_frame.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/check.h"

namespace rassl::sim {
namespace {

// A y-up room's height lies along z here when z is its longest side.
constexpr double kSideRatio = 2.0;
constexpr double kMillimetreDiagonal = 2000.0;  // m
constexpr double kCentimetreDiagonal = 200.0;   // m

}  // namespace

bool MeshFrame::IsValid() const {
  return (up == 'x' || up == 'y' || up == 'z') && std::isfinite(unit_scale) && unit_scale > 0.0;
}

TriangleMesh ToWorldFrame(const TriangleMesh& mesh, const MeshFrame& frame) {
  RASSL_CHECK_MSG(frame.IsValid(), "mesh frame up " << frame.up << " scale " << frame.unit_scale);
  TriangleMesh out = mesh;
  for (Eigen::Vector3d& v : out.vertices) {
    // Rotations (determinant +1), so windings and normals keep their sense.
    if (frame.up == 'y') v = Eigen::Vector3d(v.x(), -v.z(), v.y());
    if (frame.up == 'x') v = Eigen::Vector3d(v.y(), v.z(), v.x());
    v *= frame.unit_scale;
  }
  return out;
}

std::optional<std::string> MeshFrameHint(const TriangleMesh& mesh) {
  const Eigen::Vector3d size = mesh.Bounds().sizes();
  const double diagonal = size.norm();
  if (diagonal > kMillimetreDiagonal) {
    return fmt::format(
        "the mesh is {:g} x {:g} x {:g} units: if it is in millimetres, set "
        "mesh_unit_scale = 0.001",
        size.x(), size.y(), size.z());
  }
  if (diagonal > kCentimetreDiagonal) {
    return fmt::format(
        "the mesh is {:g} x {:g} x {:g} units: if it is in centimetres, set "
        "mesh_unit_scale = 0.01",
        size.x(), size.y(), size.z());
  }
  if (size.z() >= size.maxCoeff() && size.z() > kSideRatio * size.minCoeff()) {
    const char up = size.x() < size.y() ? 'x' : 'y';
    return fmt::format(
        "the mesh is {:g} x {:g} x {:g} m, its longest side along z: if it is "
        "{}-up, set mesh_up = \"{}\"",
        size.x(), size.y(), size.z(), up, up);
  }
  return std::nullopt;
}

}  // namespace rassl::sim
