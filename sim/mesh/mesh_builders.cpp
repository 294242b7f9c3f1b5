// Mesh builders: boxes, extruded polygons triangulated by ear clipping
// (Meisters' two-ears theorem; the O(n^3) textbook form, fine for the few
// vertices of a room outline), rigid motions, and an OBJ writer.
#include "sim/mesh/mesh_builders.h"

#include <charconv>
#include <cmath>
#include <map>
#include <ostream>
#include <utility>

#include "core/check.h"
#include "core/error.h"
#include "core/formats/atomic_file.h"
#include "sim/mesh/convex_hull.h"

namespace rassl::sim {
namespace {

// The index of `name` in mesh.surface_names, added if missing.
int SurfaceIndex(TriangleMesh& mesh, const std::string& name) {
  for (int i = 0; i < static_cast<int>(mesh.surface_names.size()); ++i) {
    if (mesh.surface_names[i] == name) return i;
  }
  mesh.surface_names.push_back(name);
  return static_cast<int>(mesh.surface_names.size()) - 1;
}

// Adds triangle (a, b, c), wound so its normal has a positive component along
// `outward` (flipped when facing inward).
void AddTriangle(TriangleMesh& mesh, int a, int b, int c, const Eigen::Vector3d& outward,
                 Facing facing, int surface) {
  const Eigen::Vector3d n =
      (mesh.vertices[b] - mesh.vertices[a]).cross(mesh.vertices[c] - mesh.vertices[a]);
  const bool points_out = n.dot(outward) > 0.0;
  const bool want_out = facing == Facing::kOutward;
  if (points_out == want_out) {
    mesh.triangles.emplace_back(a, b, c);
  } else {
    mesh.triangles.emplace_back(a, c, b);
  }
  mesh.triangle_surfaces.push_back(surface);
}

// Adds the planar convex quad a-b-c-d (in cyclic order) as two triangles.
void AddQuad(TriangleMesh& mesh, int a, int b, int c, int d, const Eigen::Vector3d& outward,
             Facing facing, int surface) {
  AddTriangle(mesh, a, b, c, outward, facing, surface);
  AddTriangle(mesh, a, c, d, outward, facing, surface);
}

double Cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
}

// Whether p lies inside or on the counter-clockwise triangle abc.
bool InTriangle(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                const Eigen::Vector2d& c) {
  return Cross2(a, b, p) >= 0.0 && Cross2(b, c, p) >= 0.0 && Cross2(c, a, p) >= 0.0;
}

// Ear clipping of a counter-clockwise simple polygon: index triples, each
// counter-clockwise.
std::vector<std::array<int, 3>> EarClip(const std::vector<Eigen::Vector2d>& polygon) {
  std::vector<int> remaining(polygon.size());
  for (size_t i = 0; i < polygon.size(); ++i) remaining[i] = static_cast<int>(i);
  std::vector<std::array<int, 3>> triangles;
  while (remaining.size() > 3) {
    // Find the first ear: a convex corner whose triangle holds no other vertex.
    const size_t n = remaining.size();
    bool clipped = false;
    for (size_t i = 0; i < n && !clipped; ++i) {
      const int a = remaining[(i + n - 1) % n];
      const int b = remaining[i];
      const int c = remaining[(i + 1) % n];
      if (Cross2(polygon[a], polygon[b], polygon[c]) <= 0.0) continue;
      bool empty = true;
      for (const int other : remaining) {
        if (other == a || other == b || other == c) continue;
        if (InTriangle(polygon[other], polygon[a], polygon[b], polygon[c])) empty = false;
      }
      if (!empty) continue;
      triangles.push_back({a, b, c});
      remaining.erase(remaining.begin() + static_cast<long>(i));
      clipped = true;
    }
    RASSL_CHECK_MSG(clipped, "no ear in a polygon of " << remaining.size()
                                                       << " vertices: not simple, or collinear");
  }
  triangles.push_back({remaining[0], remaining[1], remaining[2]});
  return triangles;
}

// The shortest decimal text that reads back as exactly x.
std::string ShortestDecimal(double x) {
  std::array<char, 64> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), x);
  RASSL_CHECK(result.ec == std::errc());
  return std::string(buffer.data(), result.ptr);
}

}  // namespace

TriangleMesh MakeBox(const Eigen::Vector3d& min, const Eigen::Vector3d& max,
                     const std::array<std::string, 6>& side_surfaces, Facing facing) {
  RASSL_CHECK_MSG((min.array() < max.array()).all(),
                  "box min " << min.transpose() << " max " << max.transpose());
  TriangleMesh mesh;
  // Corner i has x from bit 0, y from bit 1, z from bit 2 (0: min, 1: max).
  for (int i = 0; i < 8; ++i) {
    mesh.vertices.emplace_back((i & 1) ? max.x() : min.x(), (i & 2) ? max.y() : min.y(),
                               (i & 4) ? max.z() : min.z());
  }
  // Each side: its four corners in cyclic order and its outward normal.
  struct Side {
    std::array<int, 4> corners;
    Eigen::Vector3d outward;
  };
  const std::array<Side, 6> sides = {{
      {{0, 2, 6, 4}, -Eigen::Vector3d::UnitX()},
      {{1, 3, 7, 5}, Eigen::Vector3d::UnitX()},
      {{0, 1, 5, 4}, -Eigen::Vector3d::UnitY()},
      {{2, 3, 7, 6}, Eigen::Vector3d::UnitY()},
      {{0, 1, 3, 2}, -Eigen::Vector3d::UnitZ()},
      {{4, 5, 7, 6}, Eigen::Vector3d::UnitZ()},
  }};
  for (int s = 0; s < 6; ++s) {
    const int surface = SurfaceIndex(mesh, side_surfaces[s]);
    const Side& side = sides[s];
    AddQuad(mesh, side.corners[0], side.corners[1], side.corners[2], side.corners[3], side.outward,
            facing, surface);
  }
  return mesh;
}

TriangleMesh MakeBox(const Eigen::Vector3d& min, const Eigen::Vector3d& max,
                     const std::string& surface, Facing facing) {
  return MakeBox(min, max, {surface, surface, surface, surface, surface, surface}, facing);
}

void AppendMesh(TriangleMesh& mesh, const TriangleMesh& other) {
  // Map other's surfaces to mesh's, merging equal names.
  std::vector<int> surface_map(other.surface_names.size());
  for (size_t s = 0; s < other.surface_names.size(); ++s) {
    surface_map[s] = SurfaceIndex(mesh, other.surface_names[s]);
  }
  // Append vertices, then triangles with shifted indices.
  const int offset = static_cast<int>(mesh.vertices.size());
  mesh.vertices.insert(mesh.vertices.end(), other.vertices.begin(), other.vertices.end());
  for (size_t t = 0; t < other.triangles.size(); ++t) {
    mesh.triangles.push_back(other.triangles[t] + Eigen::Vector3i::Constant(offset));
    mesh.triangle_surfaces.push_back(surface_map[other.triangle_surfaces[t]]);
  }
}

TriangleMesh MakeExtrudedPolygon(const std::vector<Eigen::Vector2d>& polygon, double z0, double z1,
                                 const std::string& floor_surface,
                                 const std::string& ceiling_surface,
                                 const std::vector<std::string>& wall_surfaces, Facing facing) {
  const size_t n = polygon.size();
  RASSL_CHECK_GE(n, size_t{3});
  RASSL_CHECK_LT(z0, z1);
  RASSL_CHECK_MSG(wall_surfaces.size() == 1 || wall_surfaces.size() == n,
                  wall_surfaces.size() << " wall names for " << n << " edges");

  // Make the outline counter-clockwise; remember which input edge each edge is.
  std::vector<Eigen::Vector2d> ccw = polygon;
  std::vector<size_t> edge_name(n);
  for (size_t i = 0; i < n; ++i) edge_name[i] = wall_surfaces.size() == 1 ? 0 : i;
  const double twice_area = TwiceSignedArea(polygon);
  RASSL_CHECK_NE(twice_area, 0.0);
  if (twice_area < 0.0) {
    // Reversed edge (ccw[j], ccw[j+1]) is input edge n-2-j (mod n), walked backwards.
    for (size_t j = 0; j < n; ++j) {
      ccw[j] = polygon[n - 1 - j];
      edge_name[j] = wall_surfaces.size() == 1 ? 0 : (2 * n - 2 - j) % n;
    }
  }

  // Bottom ring is vertices 0..n-1, top ring n..2n-1.
  TriangleMesh mesh;
  for (const Eigen::Vector2d& p : ccw) mesh.vertices.emplace_back(p.x(), p.y(), z0);
  for (const Eigen::Vector2d& p : ccw) mesh.vertices.emplace_back(p.x(), p.y(), z1);

  // Floor and ceiling from one triangulation of the outline.
  const int floor = SurfaceIndex(mesh, floor_surface);
  const int ceiling = SurfaceIndex(mesh, ceiling_surface);
  const int top = static_cast<int>(n);
  for (const std::array<int, 3>& t : EarClip(ccw)) {
    AddTriangle(mesh, t[0], t[1], t[2], -Eigen::Vector3d::UnitZ(), facing, floor);
    AddTriangle(mesh, top + t[0], top + t[1], top + t[2], Eigen::Vector3d::UnitZ(), facing,
                ceiling);
  }

  // One wall per edge; the outward side of a counter-clockwise edge is its right.
  for (size_t i = 0; i < n; ++i) {
    const int a = static_cast<int>(i);
    const int b = static_cast<int>((i + 1) % n);
    const Eigen::Vector2d d = ccw[b] - ccw[a];
    const Eigen::Vector3d outward(d.y(), -d.x(), 0.0);
    const int wall = SurfaceIndex(mesh, wall_surfaces[edge_name[i]]);
    AddQuad(mesh, a, b, top + b, top + a, outward, facing, wall);
  }
  return mesh;
}

TriangleMesh Transform(const TriangleMesh& mesh, const Eigen::Isometry3d& world_T_mesh) {
  TriangleMesh moved = mesh;
  for (Eigen::Vector3d& v : moved.vertices) v = world_T_mesh * v;
  // A reflection turns the right-hand rule around: re-wind to keep the facing.
  if (world_T_mesh.linear().determinant() < 0.0) {
    for (Eigen::Vector3i& t : moved.triangles) std::swap(t[1], t[2]);
  }
  return moved;
}

TriangleMesh Scale(const TriangleMesh& mesh, double s) {
  RASSL_CHECK_GT(s, 0.0);
  TriangleMesh scaled = mesh;
  for (Eigen::Vector3d& v : scaled.vertices) v *= s;
  return scaled;
}

void WriteObj(const TriangleMesh& mesh, const std::filesystem::path& obj_path) {
  RASSL_CHECK_EQ(mesh.triangles.size(), mesh.triangle_surfaces.size());
  for (const std::string& name : mesh.surface_names) {
    RASSL_CHECK_MSG(!name.empty() && name.find_first_of(" \t\r\n") == std::string::npos,
                    "surface name '" << name << "' cannot be an OBJ material name");
  }
  std::filesystem::path mtl_path = obj_path;
  mtl_path.replace_extension(".mtl");

  // The material library: one grey diffuse material per surface.
  WriteFileAtomically(mtl_path, [&](std::ostream& out) {
    out << "# rassl surfaces; their absorption is given by the scenario\n";
    for (const std::string& name : mesh.surface_names) {
      out << "newmtl " << name << "\nKd 0.8 0.8 0.8\n";
    }
  });

  // The geometry: vertices, then the triangles grouped by surface.
  WriteFileAtomically(obj_path, [&](std::ostream& out) {
    out << "# rassl room mesh: metres, z up, normals toward the air\n";
    out << "mtllib " << mtl_path.filename().string() << "\n";
    for (const Eigen::Vector3d& v : mesh.vertices) {
      out << "v " << ShortestDecimal(v.x()) << " " << ShortestDecimal(v.y()) << " "
          << ShortestDecimal(v.z()) << "\n";
    }
    for (size_t s = 0; s < mesh.surface_names.size(); ++s) {
      bool any = false;
      for (size_t t = 0; t < mesh.triangles.size(); ++t) {
        if (mesh.triangle_surfaces[t] != static_cast<int>(s)) continue;
        if (!any)
          out << "g " << mesh.surface_names[s] << "\nusemtl " << mesh.surface_names[s] << "\n";
        any = true;
        const Eigen::Vector3i& tri = mesh.triangles[t];
        out << "f " << tri[0] + 1 << " " << tri[1] + 1 << " " << tri[2] + 1 << "\n";
      }
    }
  });
}

}  // namespace rassl::sim
