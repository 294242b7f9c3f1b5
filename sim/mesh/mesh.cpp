#include "sim/mesh/mesh.h"

namespace rassl::sim {

Eigen::AlignedBox3d TriangleMesh::Bounds() const {
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& v : vertices) box.extend(v);
  return box;
}

}  // namespace rassl::sim
