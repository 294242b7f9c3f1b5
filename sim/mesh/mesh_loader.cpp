// Room meshes through assimp, checked at rassl's boundary (shared/spec/bad-input.md,
// "mesh file"). The only file that includes assimp.
//
// Order matters, because assimp hides bad data: measured with assimp 5.2.5,
// aiProcess_JoinIdenticalVertices silently merges NaN vertices away (OFF, STL,
// PLY) and reads out-of-range PLY indices past the vertex array, and the OFF
// reader clamps out-of-range indices on its own. So:
//   1. the raw text of OBJ, OFF and ASCII PLY files is scanned for non-finite
//      coordinates and out-of-range face indices (naming line and element;
//      sim/mesh/mesh_prescan.h);
//   2. assimp reads the file with no post-processing at all;
//   3. every aiMesh is checked (finite vertices, indices in range) before any
//      post-processing step touches it, which covers binary formats;
//   4. only then aiProcess_Triangulate runs (ear clipping of polygons);
//   5. rassl joins identical vertices itself (exact positions, across meshes,
//      after node transforms), instead of aiProcess_JoinIdenticalVertices,
//      which also compares normals and texture coordinates and so would not
//      join the per-face vertices of OBJ exports;
//   6. degenerate triangles are dropped by a test relative to their own size,
//      and the size of the whole is checked.
// No aiProcess_GlobalScale, no aiProcess_MakeLeftHanded or axis conversion:
// coordinates are metres as written. Collada's up-axis rotation is switched
// off; assimp 5.2 has no switch for Collada's <unit> scale, which it applies.
#include "sim/mesh/mesh_loader.h"

#include <assimp/config.h>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <assimp/Importer.hpp>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "core/check.h"
#include "core/error.h"
#include "core/formats/input_file.h"
#include "sim/mesh/mesh_frame.h"
#include "sim/mesh/mesh_prescan.h"

namespace rassl::sim {
namespace {

// A triangle is degenerate when twice its area over its longest edge squared
// (its height over its longest edge, up to a factor) is below this: a needle
// 1e-10 times as thick as it is long. Relative, so small models keep their
// small triangles.
constexpr double kDegenerateRatio = 1e-10;
// Plausible room sizes: the diagonal of the bounding box, in metres. Below
// 5 cm it is a model in millimetres read as metres (a 7 mm room); above 1 km,
// a model in millimetres or a city (a 7 km room).
constexpr double kMinDiagonal = 0.05;
constexpr double kMaxDiagonal = 1000.0;

std::string ReadAll(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string(), 0, "cannot open the mesh file");
  std::error_code error;
  const uintmax_t size = std::filesystem::file_size(path, error);
  return ReadStreamBytes(in, error ? 0 : size);
}

// Step 3: every mesh's raw data, before any post-processing reads it.
void CheckRawMeshes(const std::string& file, const aiScene& scene) {
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[m];
    const std::string where =
        "mesh " + std::to_string(m) + " '" + Printable(mesh.mName.C_Str()) + "' ";
    if (mesh.mNumVertices > 0 && mesh.mVertices == nullptr) {
      throw Error(file, 0, where + "has vertices but no positions");
    }
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D& p = mesh.mVertices[v];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
        throw Error(file, 0,
                    where + "vertex " + std::to_string(v) + " " + FormatVector(p.x, p.y, p.z) +
                        " is not finite");
      }
    }
    if (mesh.mNumFaces > 0 && mesh.mFaces == nullptr) throw Error(file, 0, where + "has no faces");
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices == 0 || face.mIndices == nullptr) {
        throw Error(file, 0, where + "face " + std::to_string(f) + " has no indices");
      }
      for (unsigned k = 0; k < face.mNumIndices; ++k) {
        if (face.mIndices[k] >= mesh.mNumVertices) {
          throw Error(file, 0,
                      where + "face " + std::to_string(f) + ": vertex index " +
                          std::to_string(face.mIndices[k]) + " is out of range (" +
                          std::to_string(mesh.mNumVertices) + " vertices)");
        }
      }
    }
    if (mesh.mMaterialIndex >= scene.mNumMaterials && scene.mNumMaterials > 0) {
      throw Error(
          file, 0,
          where + "has material index " + std::to_string(mesh.mMaterialIndex) + " out of range");
    }
  }
}

// Whether a name was written by the file's author, not made up by assimp.
bool IsAuthoredName(const std::string& name) {
  if (name.empty() || name == AI_DEFAULT_MATERIAL_NAME || name == "defaultobject") return false;
  return !(name.front() == '<' && name.back() == '>');  // "<OFFRoot>", "<STL_BINARY>"...
}

// The surface name of a mesh: its material's name, else the node's, else
// the mesh's, else the file's stem.
std::string SurfaceName(const aiScene& scene, const aiMesh& mesh, const aiNode& node,
                        const std::filesystem::path& path) {
  if (mesh.mMaterialIndex < scene.mNumMaterials) {
    aiString material;
    if (scene.mMaterials[mesh.mMaterialIndex]->Get(AI_MATKEY_NAME, material) == AI_SUCCESS &&
        IsAuthoredName(material.C_Str())) {
      return material.C_Str();
    }
  }
  if (IsAuthoredName(node.mName.C_Str()) && &node != scene.mRootNode) return node.mName.C_Str();
  if (IsAuthoredName(mesh.mName.C_Str())) return mesh.mName.C_Str();
  return path.stem().string();
}

// Assembles the triangles of every mesh a node (and its children) places,
// with the accumulated node transform, joining exactly equal positions.
class Assembler {
 public:
  Assembler(const aiScene& scene, const std::filesystem::path& path)
      : scene_(scene), path_(path), file_(path.string()) {}

  void Visit(const aiNode& node, const aiMatrix4x4& parent_T_world, int depth) {
    // Deeper than any real scene graph: a cycle or a hostile file.
    if (depth > 1000) throw Error(file_, 0, "the scene graph is nested too deeply");
    const aiMatrix4x4 world_T_node = parent_T_world * node.mTransformation;
    for (unsigned k = 0; k < node.mNumMeshes; ++k) {
      if (node.mMeshes[k] >= scene_.mNumMeshes) {
        throw Error(file_, 0,
                    "node '" + Printable(node.mName.C_Str()) + "' names mesh " +
                        std::to_string(node.mMeshes[k]) + " of " +
                        std::to_string(scene_.mNumMeshes));
      }
      AddMesh(*scene_.mMeshes[node.mMeshes[k]], node, world_T_node);
    }
    for (unsigned c = 0; c < node.mNumChildren; ++c) {
      if (node.mChildren[c] != nullptr) Visit(*node.mChildren[c], world_T_node, depth + 1);
    }
  }

  TriangleMesh& mesh() { return mesh_; }
  long degenerate() const { return degenerate_; }
  long non_triangles() const { return non_triangles_; }

 private:
  int VertexId(const aiVector3D& p_node, const aiMatrix4x4& world_T_node, const aiMesh& mesh,
               unsigned v) {
    const aiVector3D p = world_T_node * p_node;
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      throw Error(file_, 0,
                  "mesh '" + Printable(mesh.mName.C_Str()) + "' vertex " + std::to_string(v) +
                      " is not finite after its node transform: " + FormatVector(p.x, p.y, p.z));
    }
    const std::array<double, 3> key = {p.x, p.y, p.z};
    const auto [it, added] = ids_.emplace(key, static_cast<int>(mesh_.vertices.size()));
    if (added) mesh_.vertices.emplace_back(key[0], key[1], key[2]);
    return it->second;
  }

  int SurfaceIndex(const std::string& name) {
    for (int s = 0; s < static_cast<int>(mesh_.surface_names.size()); ++s) {
      if (mesh_.surface_names[s] == name) return s;
    }
    mesh_.surface_names.push_back(name);
    return static_cast<int>(mesh_.surface_names.size()) - 1;
  }

  void AddMesh(const aiMesh& mesh, const aiNode& node, const aiMatrix4x4& world_T_node) {
    const int surface = SurfaceIndex(SurfaceName(scene_, mesh, node, path_));
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) {  // points and lines bound no room
        ++non_triangles_;
        continue;
      }
      Eigen::Vector3i tri;
      for (int k = 0; k < 3; ++k) {
        const unsigned v = face.mIndices[k];
        tri[k] = VertexId(mesh.mVertices[v], world_T_node, mesh, v);
      }
      if (IsDegenerate(tri)) {
        ++degenerate_;
        continue;
      }
      mesh_.triangles.push_back(tri);
      mesh_.triangle_surfaces.push_back(surface);
    }
  }

  // Relative degeneracy: |cross| / longest^2, so scale does not matter.
  bool IsDegenerate(const Eigen::Vector3i& tri) const {
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0]) return true;
    const Eigen::Vector3d& a = mesh_.vertices[tri[0]];
    const Eigen::Vector3d& b = mesh_.vertices[tri[1]];
    const Eigen::Vector3d& c = mesh_.vertices[tri[2]];
    const double longest2 =
        std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    const double twice_area = (b - a).cross(c - a).norm();
    return twice_area == 0.0 || twice_area < kDegenerateRatio * longest2;
  }

  const aiScene& scene_;
  const std::filesystem::path& path_;
  const std::string file_;
  TriangleMesh mesh_;
  std::map<std::array<double, 3>, int> ids_;
  long degenerate_ = 0;
  long non_triangles_ = 0;
};

// Drops vertices no kept triangle uses, keeping the order of the rest.
void CompactVertices(TriangleMesh& mesh) {
  std::vector<int> remap(mesh.vertices.size(), -1);
  std::vector<Eigen::Vector3d> kept;
  for (Eigen::Vector3i& tri : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      int& id = remap[tri[k]];
      if (id < 0) {
        id = static_cast<int>(kept.size());
        kept.push_back(mesh.vertices[tri[k]]);
      }
      tri[k] = id;
    }
  }
  mesh.vertices = std::move(kept);
}

}  // namespace

namespace {
// Turns each OBJ "mtllib" statement into a comment (its first letter '#');
// statements start their lines (the prescan refuses indented ones), and
// assimp's lines end at LF, CR or form feed.
void CommentOutMaterialLibraries(std::string* text) {
  constexpr std::string_view kKeyword = "mtllib";
  for (size_t at = 0; at < text->size(); ++at) {
    const bool line_start =
        at == 0 || (*text)[at - 1] == '\n' || (*text)[at - 1] == '\r' || (*text)[at - 1] == '\f';
    if (!line_start || text->compare(at, kKeyword.size(), kKeyword) != 0) continue;
    const size_t next = at + kKeyword.size();
    if (next == text->size() ||
        std::string_view(" \t\n\r\f").find((*text)[next]) != std::string_view::npos) {
      (*text)[at] = '#';
    }
  }
}

TriangleMesh ReadMesh(std::string_view bytes, const std::filesystem::path& path, bool from_memory,
                      double unit_scale = 1.0);
TriangleMesh LoadScaledMesh(const std::filesystem::path& path, double unit_scale);
}  // namespace

TriangleMesh LoadMesh(const std::filesystem::path& path, const MeshFrame& frame) {
  RASSL_CHECK_MSG(frame.IsValid(), "mesh frame up " << frame.up << " scale " << frame.unit_scale);
  return ToWorldFrame(LoadScaledMesh(path, frame.unit_scale), frame);
}

TriangleMesh LoadMesh(const std::filesystem::path& path) { return LoadScaledMesh(path, 1.0); }

std::vector<std::filesystem::path> MeshCompanionFiles(const std::filesystem::path& path) {
  std::vector<std::filesystem::path> files;
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  std::error_code error;
  if (extension != ".obj" || !std::filesystem::is_regular_file(path, error)) return files;
  std::ifstream in(path, std::ios::binary);
  std::string line;
  constexpr std::string_view kKeyword = "mtllib";
  constexpr std::string_view kSpace = " \t\r\f\v";
  auto add = [&](std::string_view name) {
    const std::filesystem::path file = path.parent_path() / std::string(name);
    if (!name.empty() && std::filesystem::is_regular_file(file, error) &&
        std::find(files.begin(), files.end(), file) == files.end()) {
      files.push_back(file);
    }
  };
  while (std::getline(in, line)) {
    if (line.compare(0, kKeyword.size(), kKeyword) != 0 || line.size() == kKeyword.size() ||
        kSpace.find(line[kKeyword.size()]) == std::string_view::npos) {
      continue;
    }
    std::string_view rest = std::string_view(line).substr(kKeyword.size());
    rest.remove_prefix(std::min(rest.size(), rest.find_first_not_of(kSpace)));
    rest = rest.substr(0, rest.find_last_not_of(kSpace) + 1);
    add(rest);
    for (size_t at = 0; at < rest.size();) {
      const size_t end = std::min(rest.size(), rest.find_first_of(kSpace, at));
      add(rest.substr(at, end - at));
      at = rest.find_first_not_of(kSpace, end);
      if (at == std::string_view::npos) break;
    }
  }
  return files;
}

namespace {
// LoadMesh with the size check in metres after unit_scale (the mesh itself unscaled).
TriangleMesh LoadScaledMesh(const std::filesystem::path& path, double unit_scale) {
  const std::string file = path.string();

  // The file itself: present, a regular file, not empty.
  std::error_code error;
  if (!std::filesystem::exists(path, error)) throw Error(file, 0, "mesh file not found");
  if (!std::filesystem::is_regular_file(path, error)) {
    throw Error(file, 0, "the mesh path is not a regular file");
  }
  const uintmax_t size = std::filesystem::file_size(path, error);
  if (!error && size > kMaxMeshFileBytes) {
    throw Error(file, 0,
                fmt::format("{} bytes: larger than a mesh file may be ({} bytes)", size,
                            kMaxMeshFileBytes));
  }
  return ReadMesh(ReadAll(path), path, /*from_memory=*/false, unit_scale);
}
}  // namespace

TriangleMesh ParseMesh(std::string_view bytes, const std::filesystem::path& name) {
  if (bytes.size() > kMaxMeshFileBytes) {
    throw Error(name.string(), 0,
                fmt::format("{} bytes: larger than a mesh file may be ({} bytes)", bytes.size(),
                            kMaxMeshFileBytes));
  }
  return ReadMesh(bytes, name, /*from_memory=*/true);
}

namespace {

// LoadMesh and ParseMesh once the bytes are in memory: assimp reads the file
// again by name (so an OBJ finds its .mtl) or, from_memory, these bytes
// (with the name's extension as the format hint).
TriangleMesh ReadMesh(std::string_view bytes, const std::filesystem::path& path, bool from_memory,
                      double unit_scale) {
  const std::string file = path.string();
  if (bytes.empty()) throw Error(file, 0, "the mesh file is empty");

  // 1. Raw text checks, before assimp can hide a bad value.
  const std::string extension = LowerCase(path.extension().string());
  PrescanMeshText(file, extension, bytes);

  // 2. Read with no post-processing, no scaling, no axis conversion.
  // One importer per thread, reused: making one registers every assimp
  // reader and post-processing step, which took most of a small file's read
  // time. Its scene is freed whenever this function returns.
  thread_local Assimp::Importer importer;
  struct FreeScene {
    Assimp::Importer& importer;
    ~FreeScene() { importer.FreeScene(); }
  } free_scene{importer};
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  importer.SetPropertyBool(AI_CONFIG_FBX_CONVERT_TO_M, false);
  importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, false);
  // From memory an OBJ has no folder to find its material library in, and
  // assimp then falls back to a name that its memory reader answers with
  // these same bytes, read as a library (it leaked on that: found by fuzzing,
  // tests/fuzz/corpus/mesh_loader/leak_obj_material_library_in_memory.obj).
  // Materials are known by their usemtl names, so each mtllib statement is
  // made a comment.
  std::string_view in_memory = bytes;
  std::string edited;
  if (from_memory && extension == ".obj") {
    edited.assign(bytes);
    CommentOutMaterialLibraries(&edited);
    in_memory = edited;
  }
  const aiScene* scene =
      from_memory ? importer.ReadFileFromMemory(in_memory.data(), in_memory.size(), 0,
                                                extension.empty() ? "" : extension.c_str() + 1)
                  : importer.ReadFile(file, 0);
  if (scene == nullptr) {
    throw Error(file, 0, std::string("not a mesh assimp can read: ") + importer.GetErrorString());
  }
  if ((scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0 || scene->mRootNode == nullptr ||
      scene->mNumMeshes == 0) {
    throw Error(file, 0, "not a mesh: the file holds no triangles");
  }

  // 3. Raw mesh data, then 4. triangulation of polygons (at most
  // kMaxMeshTriangles triangles, counted before they are made).
  uint64_t triangles = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh& mesh = *scene->mMeshes[m];
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const unsigned corners = mesh.mFaces[f].mNumIndices;
      triangles += corners >= 3 ? corners - 2 : 0;
    }
  }
  if (triangles > kMaxMeshTriangles) {
    throw Error(file, 0,
                fmt::format("{} triangles, more than the {} a mesh may have", triangles,
                            kMaxMeshTriangles));
  }
  CheckRawMeshes(file, *scene);
  // The primitive-type flags the readers set may disagree with the faces
  // (a binary PLY can make assimp 5.2's Triangulate assert and abort, found by
  // fuzzing); recompute them from the faces. The importer owns the scene and
  // hands it out const; these flags are the only thing rassl writes into it.
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    aiMesh& mesh = *const_cast<aiScene*>(scene)->mMeshes[m];
    unsigned types = 0;
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const unsigned n = mesh.mFaces[f].mNumIndices;
      types |= n == 1   ? aiPrimitiveType_POINT
               : n == 2 ? aiPrimitiveType_LINE
               : n == 3 ? aiPrimitiveType_TRIANGLE
                        : aiPrimitiveType_POLYGON;
    }
    mesh.mPrimitiveTypes = types;
  }
  scene = importer.ApplyPostProcessing(aiProcess_Triangulate);
  if (scene == nullptr) {
    throw Error(file, 0, std::string("assimp cannot triangulate: ") + importer.GetErrorString());
  }

  // 5. and 6. Assemble with node transforms, join vertices, drop degenerates.
  Assembler assembler(*scene, path);
  assembler.Visit(*scene->mRootNode, aiMatrix4x4(), 0);
  TriangleMesh mesh = std::move(assembler.mesh());
  if (mesh.triangles.empty()) {
    throw Error(
        file, 0,
        "no triangles" + (assembler.degenerate() > 0
                              ? " left after dropping " + std::to_string(assembler.degenerate()) +
                                    " degenerate one(s)"
                              : std::string(" in the mesh")));
  }
  CompactVertices(mesh);

  // The size of a room, not of a model in the wrong unit (in metres, after
  // the scenario's mesh_unit_scale).
  const Eigen::AlignedBox3d bounds = mesh.Bounds();
  const double diagonal = unit_scale * bounds.diagonal().norm();
  if (diagonal < kMinDiagonal || diagonal > kMaxDiagonal) {
    std::ostringstream message;
    message << "absurd size for a room: bounding box diagonal " << diagonal << " m (from "
            << FormatVector(bounds.min().x(), bounds.min().y(), bounds.min().z()) << " to "
            << FormatVector(bounds.max().x(), bounds.max().y(), bounds.max().z())
            << "); a room's diagonal must lie in [" << kMinDiagonal << ", " << kMaxDiagonal
            << "] m (is the file in millimetres or centimetres? set the scenario's "
            << "mesh_unit_scale = 0.001 or 0.01)";
    throw Error(file, 0, message.str());
  }
  return mesh;
}

}  // namespace
}  // namespace rassl::sim
