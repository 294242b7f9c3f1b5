// A room as triangles: the forward world's geometry, in metres, world frame
// (z up). Each triangle names its surface (material name, else object name),
// whose absorption the scenario gives.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace rassl::sim {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;  // indices into vertices
  std::vector<int> triangle_surfaces;      // one per triangle, index into surface_names
  std::vector<std::string> surface_names;

  // The axis-aligned box of all vertices.
  Eigen::AlignedBox3d Bounds() const;
};

}  // namespace rassl::sim
