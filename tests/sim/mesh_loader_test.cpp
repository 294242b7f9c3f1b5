#include "sim/mesh/mesh_loader.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"
#include "sim/mesh/mesh_builders.h"
#include "sim/mesh/mesh_checks.h"

namespace rassl::sim {
namespace {

// assimp keeps coordinates as float: 1e-7 relative of a ~10 m room.
constexpr double kFloatTolerance = 2e-6;

class MeshLoaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("rassl_mesh_loader_test_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path Write(const std::string& name, const std::string& content) {
    const std::filesystem::path path = dir_ / name;
    std::ofstream out(path, std::ios::binary);
    out << content;
    return path;
  }

  // LoadMesh must throw rassl::Error whose message holds every one of `parts`.
  void ExpectRefused(const std::filesystem::path& path, const std::vector<std::string>& parts) {
    try {
      const TriangleMesh mesh = LoadMesh(path);
      ADD_FAILURE() << path << " loaded with " << mesh.triangles.size() << " triangles";
    } catch (const Error& error) {
      const std::string message = error.what();
      EXPECT_NE(message.find(path.string()), std::string::npos) << message;
      for (const std::string& part : parts) {
        EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
      }
    }
  }

  std::filesystem::path dir_;
};

// A one-triangle-per-line OBJ with the given vertex and face lines.
std::string Obj(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& line : lines) text += line + "\n";
  return text;
}

// The lines of an OBJ unit box room (1 x 1 x 1, eight vertices, twelve faces).
std::vector<std::string> ObjBoxLines(double size) {
  std::vector<std::string> lines;
  for (int i = 0; i < 8; ++i) {
    lines.push_back("v " + std::to_string((i & 1) * size) + " " +
                    std::to_string(((i >> 1) & 1) * size) + " " +
                    std::to_string(((i >> 2) & 1) * size));
  }
  for (const char* f : {"f 1 3 4", "f 1 4 2", "f 5 6 8", "f 5 8 7", "f 1 2 6", "f 1 6 5", "f 3 7 8",
                        "f 3 8 4", "f 1 5 7", "f 1 7 3", "f 2 4 8", "f 2 8 6"}) {
    lines.push_back(f);
  }
  return lines;
}

// A canonical, order-free form of a mesh's triangles: for each, its surface
// name and its corners rotated to start at the smallest (winding kept).
using CanonicalTriangle = std::pair<std::string, std::array<std::array<double, 3>, 3>>;
std::vector<CanonicalTriangle> Canonical(const TriangleMesh& mesh, double grid) {
  std::vector<CanonicalTriangle> out;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    std::array<std::array<double, 3>, 3> corners;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& v = mesh.vertices[mesh.triangles[t][k]];
      // Snapped to a grid so float and double versions of a point agree.
      corners[k] = {std::round(v.x() / grid) * grid, std::round(v.y() / grid) * grid,
                    std::round(v.z() / grid) * grid};
    }
    std::rotate(corners.begin(), std::min_element(corners.begin(), corners.end()), corners.end());
    out.emplace_back(mesh.surface_names[mesh.triangle_surfaces[t]], corners);
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST_F(MeshLoaderTest, CompanionFilesAreTheObjsMaterialLibrariesThatExist) {
  Write("a.mtl", "newmtl floor\n");
  Write("b c.mtl", "newmtl wall\n");
  Write("d.mtl", "newmtl ceiling\n");
  const auto obj = Write("room.obj",
                         "mtllib a.mtl missing.mtl\nv 0 0 0\nmtllib   b c.mtl \r\n"
                         "mtllibd.mtl\n# mtllib d.mtl\nmtllib a.mtl\n");
  EXPECT_EQ(MeshCompanionFiles(obj),
            (std::vector<std::filesystem::path>{dir_ / "a.mtl", dir_ / "b c.mtl"}));
  EXPECT_TRUE(MeshCompanionFiles(Write("room.off", "OFF\nmtllib a.mtl\n")).empty());
  EXPECT_TRUE(MeshCompanionFiles(dir_ / "nowhere.obj").empty());
}

TEST_F(MeshLoaderTest, MissingFileIsRefused) {
  ExpectRefused(dir_ / "no_such_room.obj", {"not found"});
}

TEST_F(MeshLoaderTest, DirectoryIsRefused) { ExpectRefused(dir_, {"not a regular file"}); }

TEST_F(MeshLoaderTest, EmptyFileIsRefused) { ExpectRefused(Write("empty.obj", ""), {"empty"}); }

TEST_F(MeshLoaderTest, ParseMeshReadsFromMemoryWhatLoadMeshReadsFromTheFile) {
  // The fuzzer's path: the same checks on bytes in memory. Formats without a
  // side file read the same; an OBJ's surfaces fall back to object names.
  const std::string off =
      "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  const TriangleMesh from_file = LoadMesh(Write("tetra.off", off));
  const TriangleMesh from_memory = ParseMesh(off, "tetra.off");
  EXPECT_EQ(from_memory.vertices, from_file.vertices);
  EXPECT_EQ(from_memory.triangles, from_file.triangles);
  // Bad bytes are refused as from a file, with the name given.
  try {
    ParseMesh("OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\nnan 0 1\n3 0 1 2\n", "bad.off");
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.off"), std::string::npos) << e.what();
  }
  // From memory an OBJ's material library is not read: there is no folder to
  // find it in, and assimp's fallback read these bytes as one and leaked
  // (found by fuzzing, leak_obj_material_library_in_memory.obj). The usemtl
  // names still name the surfaces.
  const std::string body =
      "o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nusemtl floor\nf 1 2 3\n"
      "usemtl wall\nf 1 2 4\n";
  const TriangleMesh with_library = ParseMesh("mtllib room.mtl\n" + body, "room.obj");
  const TriangleMesh without = ParseMesh(body, "room.obj");
  EXPECT_EQ(with_library.triangles, without.triangles);
  EXPECT_EQ(with_library.triangle_surfaces, without.triangle_surfaces);
  EXPECT_EQ(with_library.surface_names, (std::vector<std::string>{"floor", "wall"}));
  EXPECT_EQ(without.surface_names, with_library.surface_names);
}

TEST_F(MeshLoaderTest, ObjCoordinateThatIsNotADecimalNumberIsRefusedBeforeAssimp) {
  // assimp read "0x1p3" as 0 (a silently wrong room) and leaked 1.5 kB on
  // "abc" (found by fuzzing, issue 11).
  for (const std::string bad : {"abc", "0x1p3", "1.0.0", "1e", "--1", "1,5", ".5", "-.5"}) {
    const std::string obj = "o a\nv 0 0 0\nv 1 " + bad + " 0\nv 0 1 0\nf 1 2 3\n";
    ExpectRefused(Write("bad.obj", obj),
                  {"bad.obj:3: vertex 2 has a coordinate '" + bad + "' that is not a decimal"});
  }
  ExpectRefused(Write("short.obj", "v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n"),
                {"short.obj:2: vertex 2 has fewer than three coordinates"});
  // Five or seven values are no OBJ vertex (assimp leaked after one of five:
  // found by fuzzing); a weight or a colour may follow, each a decimal.
  for (const std::string extra : {" 2 0", " 1 1 1 1"}) {
    ExpectRefused(Write("count.obj", "v 0 0 0\nv 1 0 0" + extra + "\nv 0 1 0\nf 1 2 3\n"),
                  {"count.obj:2: vertex 2 has"});
  }
  ExpectRefused(Write("colour.obj", "v 0 0 0\nv 1 0 0 0.5 red 0\nv 0 1 0\nf 1 2 3\n"),
                {"colour.obj:2: vertex 2 has a coordinate 'red' that is not a decimal"});
  EXPECT_EQ(LoadMesh(Write("wrgb.obj", "o a\nv 0 0 0 1\nv 1 0 0 0.5 0.5 0.5\nv 0 1 0\nf 1 2 3\n"))
                .triangles.size(),
            1u);
  // Every plain decimal form is read.
  const TriangleMesh mesh = LoadMesh(Write(
      "ok.obj", "o a\nv 0 0 0\nv +1.5 0. -0.\nv 0 1E0 2.5e-1\nv 1 1e+0 1 1.0\nf 1 2 3\nf 1 2 4\n"));
  EXPECT_EQ(mesh.triangles.size(), 2u);
}

TEST_F(MeshLoaderTest, ObjControlCharacterIsRefusedBeforeAssimp) {
  // assimp took "f\x01\x00 6 8" for a face and leaked on it (found by
  // fuzzing, tests/fuzz/corpus/mesh_loader/leak_obj_control_character.obj).
  const std::string obj = std::string("v 0 0 0\nv 1 0 0\nv 0 1 0\nf\x01") + '\0' + " 2 3\n";
  ExpectRefused(Write("binary.obj", obj), {"binary.obj:4: control character 0x01"});
  // Tabs, CR line ends and form feeds are white space, not refused.
  const TriangleMesh mesh = LoadMesh(Write(
      "tabs.obj", "o a\r\nv\t0 0 0\r\nv 1 0 0\r\n\fv 0 1 0\r\nv 0 0 1\r\nf 1 2 3\r\nf 1 2 4\r\n"));
  EXPECT_EQ(mesh.triangles.size(), 2u);
}

TEST_F(MeshLoaderTest, ObjElementThatIsNotAWellFormedStatementIsRefusedBeforeAssimp) {
  // assimp takes any line starting with 'f', 'l' or 'p' for an element and
  // leaked on "lf1!2 6" (found by fuzzing,
  // tests/fuzz/corpus/mesh_loader/leak_obj_line_element.obj).
  const std::string head = "o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\n";
  ExpectRefused(Write("line.obj", head + "f 1 2 3\nlf1!2 6\n"),
                {"line.obj:6: 'lf1!2' is not an OBJ statement rassl reads"});
  ExpectRefused(Write("fa.obj", head + "fa 1 2 3\n"), {"fa.obj:5: 'fa' is not an OBJ statement"});
  for (const std::string bad : {"x", "1!2", "1/", "1/2/", "1///3", "/1", "1/-", "--1"}) {
    ExpectRefused(Write("ref.obj", head + "f 1 2 " + bad + "\n"),
                  {"ref.obj:5: '" + bad + "' is not a vertex reference"});
  }
  ExpectRefused(Write("range.obj", head + "f 1 2 3\nl 1 9\n"),
                {"range.obj:6: line: vertex index 9 is out of range (the file has 3 vertices)"});
  // An index beyond a long (assimp leaked on it: found by fuzzing,
  // tests/fuzz/corpus/mesh_loader/leak_obj_index_overflow.obj).
  ExpectRefused(Write("huge.obj", head + "f 99999999999999999999999 2 3\n"),
                {"huge.obj:5: face 1: vertex index 99999999999999999999999 is out of range"});
  // Every reference form, relative indices, lines and points are read.
  const TriangleMesh mesh = LoadMesh(Write("forms.obj",
                                           "o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
                                           "f 1/1/1 2//1 3/1\nf -3 -2 -1\nl 1 2\np 3\n"));
  EXPECT_EQ(mesh.triangles.size(), 2u);
}

TEST_F(MeshLoaderTest, ObjThatAssimpWouldReadOtherwiseIsRefusedBeforeAssimp) {
  // Each of these, measured on assimp 5.2.5, is read by assimp differently
  // from how it reads: an indented line is skipped (its vertex lost and every
  // index after it shifted), a byte-order mark hides the first statement, a
  // backslash joins two lines, "01" is two indices, a vertical tab is a space
  // only inside a face (a leak: found by fuzzing,
  // tests/fuzz/corpus/mesh_loader/leak_obj_form_feed_vertical_tab.obj).
  const std::string head = "o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\n";
  ExpectRefused(Write("indent.obj", "o a\nv 0 0 0\n  v 1 0 0\nv 0 1 0\nf 1 2 3\n"),
                {"indent.obj:3: 'v' is indented: assimp skips"});
  ExpectRefused(Write("tab.obj", head + "\tf 1 2 3\n"), {"tab.obj:5: 'f' is indented"});
  ExpectRefused(Write("bom.obj", "\xEF\xBB\xBF" + head + "f 1 2 3\n"),
                {"bom.obj:1: a UTF-8 byte-order mark"});
  ExpectRefused(Write("join.obj", head + "f 1 2 \\\n3\n"), {"join.obj:5: a backslash"});
  ExpectRefused(Write("vtab.obj", head + "usemtl floor\vf 1 2 3\n"),
                {"vtab.obj:5: control character 0x0b"});
  ExpectRefused(Write("zero.obj", head + "f 1 02 3\n"),
                {"zero.obj:5: '02' is not a vertex reference"});
  // Statements rassl does not read (free-form curves, which assimp skips to
  // their "end" whatever lies between) and the ones it reads in a wrong form.
  ExpectRefused(Write("curve.obj", head + "cstype bspline\nf 1 2 3\n"),
                {"curve.obj:5: 'cstype' is not an OBJ statement rassl reads"});
  ExpectRefused(Write("vt.obj", head + "vt 0.5\nf 1/1 2/1 3/1\n"),
                {"vt.obj:5: texture coordinate 1 has 1 values (assimp reads 2 to 3)"});
  ExpectRefused(Write("vn.obj", head + "vn 0 0 x\nf 1//1 2//1 3//1\n"),
                {"vn.obj:5: normal 1 has a value 'x' that is not a decimal number"});
  ExpectRefused(Write("uv.obj", head + "vt 0 0\nf 1/1 2/2 3/1\n"),
                {"uv.obj:6: face 1: texture coordinate index 2 is out of range (the file has 1 "
                 "texture coordinates)"});
  ExpectRefused(Write("normal.obj", head + "f 1//1 2//1 3//1\n"),
                {"normal.obj:5: face 1: normal index 1 is out of range (the file has 0 normals)"});
  ExpectRefused(Write("smooth.obj", head + "s\nf 1 2 3\n"), {"smooth.obj:5: a smoothing group"});
  // Elements with fewer vertices than corners (assimp leaked on "f 2" then
  // "l 2": found by fuzzing, leak_obj_face_of_one_vertex.obj).
  ExpectRefused(Write("one.obj", head + "f 2\n"),
                {"one.obj:5: face 1 has 1 vertices (a face has at least 3)"});
  ExpectRefused(Write("empty.obj", head + "f 1 2 3\nf\n"), {"empty.obj:6: face 2 has 0 vertices"});
  ExpectRefused(Write("line.obj", head + "f 1 2 3\nl 2\n"),
                {"line.obj:6: line has 1 vertices (a line at least 2)"});
  ExpectRefused(Write("point.obj", head + "f 1 2 3\np\n"), {"point.obj:6: point has 0 vertices"});
  ExpectRefused(Write("usemtl.obj", head + "usemtl\nf 1 2 3\n"),
                {"usemtl.obj:5: 'usemtl' without a name"});
  // Comments, blank and white-space lines, CR LF, a form feed (a line end to
  // both readers), groups and smoothing are read.
  const TriangleMesh mesh = LoadMesh(Write("ok.obj",
                                           "# a room\r\n\r\n   \r\no a\r\ng walls\r\ns off\r\n"
                                           "v 0 0 0\r\nv 1 0 0\fv 0 1 0\r\nvt 0 0 0\r\n"
                                           "vn 0 0 1\r\nusemtl floor # wood\r\n"
                                           "f 1/1/1 2/1/1 -1/-1/-1\r\n    # indented comment\r\n"));
  EXPECT_EQ(mesh.triangles.size(), 1u);
}

TEST_F(MeshLoaderTest, CapFileSizeIsRefusedBeforeReading) {
  // A sparse file a byte over the cap: refused from its size alone.
  const auto path = Write("huge.obj", "v 0 0 0\n");
  std::filesystem::resize_file(path, kMaxMeshFileBytes + 1);
  ExpectRefused(path, {"bytes: larger than a mesh file may be (134217728 bytes)"});
}

TEST_F(MeshLoaderTest, CapTrianglesCountsPolygonsAsTheirTriangles) {
  // One polygon of kMaxMeshTriangles + 3 corners is kMaxMeshTriangles + 1
  // triangles; refused before assimp triangulates it.
  const uint64_t corners = kMaxMeshTriangles + 3;
  std::string obj = "o fan\n";
  obj.reserve(static_cast<size_t>(corners) * 24);
  for (uint64_t i = 0; i < corners; ++i) {
    const double a = 6.283185307179586 * static_cast<double>(i) / static_cast<double>(corners);
    obj += fmt::format("v {:.9f} {:.9f} 0\n", std::cos(a), std::sin(a));
  }
  obj += "f";
  for (uint64_t i = 1; i <= corners; ++i) obj += fmt::format(" {}", i);
  obj += "\n";
  ExpectRefused(Write("fan.obj", obj),
                {"2097153 triangles, more than the 2097152 a mesh may have"});
}

TEST_F(MeshLoaderTest, GarbageIsRefused) {
  std::mt19937_64 rng(99);
  std::string bytes(4096, '\0');
  for (char& c : bytes) c = static_cast<char>(rng() & 0xff);
  ExpectRefused(Write("garbage.obj", bytes), {});
  ExpectRefused(Write("garbage.ply", "ply\nformat binary_little_endian 1.0\n" + bytes), {});
  ExpectRefused(Write("words.stl", "this is not a mesh at all, just words\n"), {});
}

TEST_F(MeshLoaderTest, NoTrianglesIsRefused) {
  ExpectRefused(Write("points.obj", Obj({"v 0 0 0", "v 1 0 0", "v 0 1 0"})), {"no triangles"});
  ExpectRefused(Write("lines.obj", Obj({"v 0 0 0", "v 1 0 0", "v 0 1 0", "l 1 2", "l 2 3"})),
                {"no triangles"});
}

TEST_F(MeshLoaderTest, OnlyDegenerateTrianglesIsRefused) {
  // Collinear corners and a repeated corner: all degenerate, none left.
  ExpectRefused(Write("flat.obj", Obj({"v 0 0 0", "v 1 0 0", "v 2 0 0", "v 3 3 3", "f 1 2 3",
                                       "f 1 1 4", "f 3 2 1"})),
                {"no triangles left after dropping 3 degenerate"});
}

TEST_F(MeshLoaderTest, NeedleIsDroppedButTheRoomIsKept) {
  std::vector<std::string> lines = ObjBoxLines(3.0);
  // A needle 3 m long and 1e-11 m thick (relative 3e-12): degenerate.
  lines.push_back("v 0 0 1e-11");
  lines.push_back("f 1 2 9");
  const TriangleMesh mesh = LoadMesh(Write("needle.obj", Obj(lines)));
  EXPECT_EQ(mesh.triangles.size(), 12u);
  EXPECT_EQ(mesh.vertices.size(), 8u);  // the needle's tip is dropped with it
  EXPECT_NO_THROW(CheckClosed(mesh, "needle.obj"));
}

TEST_F(MeshLoaderTest, NonFiniteVertexIsRefused) {
  ExpectRefused(Write("nan.obj", Obj({"v 0 0 0", "v 1 0 0", "v nan 1 0", "f 1 2 3"})),
                {":3:", "vertex 3", "nan"});
  ExpectRefused(Write("inf.obj", Obj({"v 0 0 0", "v 1 0 0", "v 0 1 -inf", "f 1 2 3"})),
                {"vertex 3", "-inf"});
  ExpectRefused(Write("huge.obj", Obj({"v 0 0 0", "v 1e999 0 0", "v 0 1 0", "f 1 2 3"})),
                {"vertex 2", "1e999"});
  ExpectRefused(Write("nan.off", "OFF\n3 1 0\n0 0 0\n1 0 nan\n0 1 0\n3 0 1 2\n"),
                {"vertex 1", "nan"});
  ExpectRefused(Write("nan.ply",
                      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                      "property float y\nproperty float z\nelement face 1\n"
                      "property list uchar int vertex_indices\nend_header\n"
                      "0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n"),
                {"vertex 1", "nan"});
  ExpectRefused(Write("nan.stl",
                      "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                      "vertex 1 nan 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n"),
                {":5:", "vertex 1", "nan"});
  // Binary STL has no text to scan: the check of assimp's raw mesh data finds it.
  std::string stl(80, ' ');
  const uint32_t one = 1;
  stl.append(reinterpret_cast<const char*>(&one), 4);
  const float facet[12] = {0, 0, 1, 0, 0, 0, 1, std::numeric_limits<float>::quiet_NaN(),
                           0, 0, 1, 0};
  stl.append(reinterpret_cast<const char*>(facet), sizeof(facet));
  stl.append(2, '\0');
  ExpectRefused(Write("nan_binary.stl", stl), {"vertex", "not finite"});
}

// A binary little-endian PLY: float xyz vertices, uchar/int face lists.
std::string BinaryPly(const std::vector<std::array<float, 3>>& vertices,
                      const std::vector<std::array<int32_t, 3>>& faces) {
  std::string out =
      "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(vertices.size()) +
      "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
      std::to_string(faces.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& v : vertices) out.append(reinterpret_cast<const char*>(v.data()), 12);
  for (const auto& f : faces) {
    out.push_back(3);
    out.append(reinterpret_cast<const char*>(f.data()), 12);
  }
  return out;
}

TEST_F(MeshLoaderTest, FaceIndexOutOfRangeIsRefused) {
  ExpectRefused(Write("oob.obj", Obj({"v 0 0 0", "v 1 0 0", "v 0 1 0", "f 1 2 3", "f 1 2 9"})),
                {":5:", "face 2", "index 9"});
  ExpectRefused(Write("zero.obj", Obj({"v 0 0 0", "v 1 0 0", "v 0 1 0", "f 1 2 0"})),
                {"face 1", "index 0"});
  ExpectRefused(Write("negative.obj", Obj({"v 0 0 0", "v 1 0 0", "v 0 1 0", "f -1 -2 -4"})),
                {"face 1", "index -4"});
  // assimp's OFF reader would clamp this index silently.
  ExpectRefused(Write("oob.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n"),
                {"face 0", "index 5"});
  ExpectRefused(Write("oob.ply",
                      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                      "property float y\nproperty float z\nelement face 1\n"
                      "property list uchar int vertex_indices\nend_header\n"
                      "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"),
                {"face 0", "index 7"});
  // Binary PLY: no text to scan; the raw aiMesh check finds it.
  ExpectRefused(Write("oob_binary.ply", BinaryPly({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 7}})),
                {"face 0", "index 7"});
}

// assimp 5.2.5's PLY reader never returns on these (found by the garbage
// test); rassl's own header and size check refuses them first.
TEST_F(MeshLoaderTest, PlyThatHangsAssimpIsRefused) {
  ExpectRefused(Write("unknown_line.ply", "ply\nformat binary_little_endian 1.0\nhello\n"),
                {"corrupt PLY", ":3:", "hello"});
  ExpectRefused(Write("unknown_ascii.ply", "ply\nformat ascii 1.0\nhello\n"), {"corrupt PLY"});
  ExpectRefused(Write("truncated.ply",
                      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
                      "property float y\nproperty float z\nelement face 1\n"
                      "property list uchar int vertex_indices\nend_header\n\x01\x02"),
                {"corrupt PLY", "ends in vertex 0"});
  ExpectRefused(Write("no_end.ply", "ply\nformat ascii 1.0\nelement vertex 3\n"), {"end_header"});
  ExpectRefused(Write("not_ply.ply", "solid x\n"), {"corrupt PLY"});
  // A header line that starts with a CR (found by fuzzing); CR LF is read.
  const std::string header =
      "element vertex 3\nproperty float x\nproperty float y\n"
      "property float z\n";
  ExpectRefused(
      Write("cr.ply", "ply\nformat ascii 1.0\n" + header + "\rend_header\n0 0 0\n1 0 0\n0 1 0\n"),
      {"cr.ply:7: corrupt PLY: control character 0x0d in the header"});
  EXPECT_NO_THROW(LoadMesh(Write("crlf.ply",
                                 "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\n"
                                 "property float x\r\nproperty float y\r\n"
                                 "property float z\r\nelement face 1\r\n"
                                 "property list uchar int vertex_indices\r\n"
                                 "end_header\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n"
                                 "3 0 1 2\r\n")));
}

// assimp 5.2.5's PLY reader took "element 6666666666vertex 4" for a vertex
// element of 6666666666 and asked for 57 GB (found by fuzzing,
// tests/fuzz/corpus/mesh_loader/oom_ply_element_name_of_digits.ply): names
// are words, and the version is 1.0.
TEST_F(MeshLoaderTest, PlyNameThatIsNotAWordOrAnotherVersionIsRefused) {
  const std::string vertex = "property float x\nproperty float y\nproperty float z\n";
  const std::string tail = "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const std::string face = "element face 1\nproperty list uchar int vertex_indices\n";
  ExpectRefused(Write("digits.ply",
                      "ply\nformat ascii 1.0\nelement 6666666666vertex 3\n" + vertex + face + tail),
                {"digits.ply:3: corrupt PLY: element name '6666666666vertex'"});
  ExpectRefused(Write("property.ply",
                      "ply\nformat ascii 1.0\nelement vertex 3\n"
                      "property float x\nproperty float y\nproperty float 9z\n" +
                          face + tail),
                {"property.ply:6: corrupt PLY: unexpected header line 'property float 9z'"});
  ExpectRefused(
      Write("version.ply", "ply\nformat ascii 1.1\nelement vertex 3\n" + vertex + face + tail),
      {"version.ply:2: corrupt PLY: format version '1.1' (PLY is 1.0)"});
  EXPECT_EQ(
      LoadMesh(Write("ok.ply", "ply\nformat ascii 1.0\nelement vertex 3\n" + vertex + face + tail))
          .triangles.size(),
      1u);
}

// assimp 5.2.5's OFF reader read out of bounds on a face line shorter than
// its count (found by the fuzzer); rassl's strict OFF check refuses it.
TEST_F(MeshLoaderTest, OffFaceLineShorterThanItsCountIsRefused) {
  ExpectRefused(
      Write("short_face.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3  1 0\n"),
      {"corrupt OFF", ":8:", "face 1"});
  // A lone CR ends assimp's line where the prescan read a space, and it read
  // out of bounds on the face cut short (found by fuzzing,
  // crash_off_lone_carriage_return.off); CR LF line ends are read.
  ExpectRefused(Write("cr.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2\r1\n"),
                {"cr.off:7: control character 0x0d: an OFF file is text"});
  EXPECT_EQ(LoadMesh(Write("crlf.off", "OFF\r\n3 1 0\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n3 0 1 2\r\n"))
                .triangles.size(),
            1u);
  ExpectRefused(Write("truncated.off", "OFF\n4 4 0\n0 0 0\n1 0 0\n"), {"corrupt OFF", "ends"});
  ExpectRefused(Write("words.off", "OFF\n3 1 0\n0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n"),
                {"corrupt OFF", "vertex 1"});
}

// assimp 5.2.5's STL reader leaked memory on a malformed vertex line (found
// by the fuzzer); rassl's strict ASCII STL check refuses it first.
TEST_F(MeshLoaderTest, MalformedAsciiStlIsRefused) {
  ExpectRefused(Write("bad_vertex.stl",
                      "solid tri\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                      "vertex\xff\xff 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n"
                      "endsolid tri\n"),
                {"corrupt ASCII STL", ":5:"});
  ExpectRefused(Write("no_end.stl", "solid tri\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"),
                {"corrupt ASCII STL"});
}

TEST_F(MeshLoaderTest, AbsurdSizesAreRefused) {
  const TriangleMesh room = MakeBox({0, 0, 0}, {7, 7, 3}, kRoomSideNames, Facing::kInward);
  WriteObj(Scale(room, 1000.0), dir_ / "seven_km.obj");  // a room in mm read as m
  ExpectRefused(dir_ / "seven_km.obj", {"absurd size"});
  WriteObj(Scale(room, 0.001), dir_ / "seven_mm.obj");  // a room in m read as km
  ExpectRefused(dir_ / "seven_mm.obj", {"absurd size"});
  // At the documented bounds' inner side: a 5 cm-diagonal box and a 500 m hall load.
  WriteObj(Scale(room, 0.06 / std::sqrt(107.0)), dir_ / "small.obj");
  EXPECT_NO_THROW(LoadMesh(dir_ / "small.obj"));
  WriteObj(Scale(room, 900.0 / std::sqrt(107.0)), dir_ / "hall.obj");
  EXPECT_NO_THROW(LoadMesh(dir_ / "hall.obj"));
}

TEST_F(MeshLoaderTest, TinyValidTrianglesOfAMetreScaleModelAreKept) {
  // A 1 m room holding a 1 mm cube: its triangles have an area of 5e-7 m^2,
  // below any absolute threshold one might pick, but they are well shaped.
  TriangleMesh mesh = MakeBox({0, 0, 0}, {1, 1, 1}, kRoomSideNames, Facing::kInward);
  AppendMesh(mesh, MakeBox({0.5, 0.5, 0.5}, {0.501, 0.501, 0.501}, "crumb", Facing::kOutward));
  // And a 0.1 mm sliver triangle pair, 1 m long: ratio 1e-4, not degenerate.
  WriteObj(mesh, dir_ / "crumb.obj");
  const TriangleMesh loaded = LoadMesh(dir_ / "crumb.obj");
  EXPECT_EQ(loaded.triangles.size(), 24u);
  EXPECT_NO_THROW(CheckClosed(loaded, "crumb.obj"));
}

TEST_F(MeshLoaderTest, SurfacesAreNamedByMaterialElseObject) {
  const std::filesystem::path path = Write(
      "named.obj", Obj({"v 0 0 0", "v 1 0 0", "v 0 1 0", "v 0 0 1", "o plain_object", "f 1 3 2",
                        "o painted_object", "usemtl red_paint", "f 1 2 4", "o other", "usemtl none",
                        "f 1 4 3", "g grouped", "usemtl DefaultMaterial", "f 2 3 4"}));
  const TriangleMesh mesh = LoadMesh(path);
  std::set<std::string> names(mesh.surface_names.begin(), mesh.surface_names.end());
  EXPECT_EQ(names, (std::set<std::string>{"plain_object", "red_paint", "none", "grouped"}));
  ASSERT_EQ(mesh.triangles.size(), 4u);
  EXPECT_EQ(mesh.vertices.size(), 4u);
  EXPECT_NO_THROW(CheckClosed(mesh, "named.obj"));
}

TEST_F(MeshLoaderTest, ObjRoundTripKeepsGeometryAndNames) {
  TriangleMesh mesh = MakeBox({0, 0, 0}, {7, 7, 3}, kRoomSideNames, Facing::kInward);
  AppendMesh(mesh, MakeBox({5.0, 5.6, 0.002}, {5.6, 6.1, 1.1}, "lectern", Facing::kOutward));
  WriteObj(mesh, dir_ / "classroom.obj");
  const TriangleMesh loaded = LoadMesh(dir_ / "classroom.obj");
  EXPECT_EQ(Canonical(loaded, 1e-5), Canonical(mesh, 1e-5));
  EXPECT_EQ(loaded.vertices.size(), 16u);
  for (size_t v = 0; v < loaded.vertices.size(); ++v) {
    const Eigen::Vector3d& p = loaded.vertices[v];
    const auto nearest = std::min_element(mesh.vertices.begin(), mesh.vertices.end(),
                                          [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
                                            return (a - p).norm() < (b - p).norm();
                                          });
    EXPECT_LT((*nearest - p).norm(), kFloatTolerance) << "vertex " << v;
  }
}

TEST_F(MeshLoaderTest, VerticesRepeatedPerFaceAreJoined) {
  // Each face with its own copies of its corners, and its own normals.
  std::vector<std::string> box = ObjBoxLines(2.0);
  std::vector<std::string> corners(box.begin(), box.begin() + 8);
  std::vector<std::string> lines = {"vn 0 0 1"};
  int next = 1;
  for (size_t f = 8; f < box.size(); ++f) {
    int a, b, c;
    std::sscanf(box[f].c_str(), "f %d %d %d", &a, &b, &c);
    for (const int i : {a, b, c}) lines.push_back(corners[i - 1]);
    lines.push_back("f " + std::to_string(next) + "//1 " + std::to_string(next + 1) + "//1 " +
                    std::to_string(next + 2) + "//1");
    next += 3;
  }
  const TriangleMesh mesh = LoadMesh(Write("soup.obj", Obj(lines)));
  EXPECT_EQ(mesh.vertices.size(), 8u);
  EXPECT_NO_THROW(CheckClosed(mesh, "soup.obj"));
}

TEST_F(MeshLoaderTest, PlyAndStlLoad) {
  // Binary PLY of a 2 m box.
  std::vector<std::array<float, 3>> vertices;
  for (int i = 0; i < 8; ++i) {
    vertices.push_back({2.0f * (i & 1), 2.0f * ((i >> 1) & 1), 2.0f * ((i >> 2) & 1)});
  }
  const std::vector<std::array<int32_t, 3>> faces = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6},
                                                     {0, 1, 5}, {0, 5, 4}, {2, 6, 7}, {2, 7, 3},
                                                     {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  const TriangleMesh ply = LoadMesh(Write("box.ply", BinaryPly(vertices, faces)));
  EXPECT_EQ(ply.triangles.size(), 12u);
  EXPECT_EQ(ply.vertices.size(), 8u);
  EXPECT_NO_THROW(CheckClosed(ply, "box.ply"));
  EXPECT_EQ(ply.surface_names, std::vector<std::string>{"box"});  // no names: the file's stem

  // ASCII STL of the same box: every facet repeats its corners; joined again.
  std::string stl = "solid shoebox\n";
  for (const auto& f : faces) {
    stl += "facet normal 0 0 0\nouter loop\n";
    for (const int i : f) {
      stl += "vertex " + std::to_string(vertices[i][0]) + " " + std::to_string(vertices[i][1]) +
             " " + std::to_string(vertices[i][2]) + "\n";
    }
    stl += "endloop\nendfacet\n";
  }
  stl += "endsolid shoebox\n";
  const TriangleMesh from_stl = LoadMesh(Write("box.stl", stl));
  EXPECT_EQ(from_stl.vertices.size(), 8u);
  EXPECT_NO_THROW(CheckClosed(from_stl, "box.stl"));
  EXPECT_EQ(from_stl.surface_names, std::vector<std::string>{"shoebox"});
  EXPECT_EQ(Canonical(from_stl, 1e-6).size(), Canonical(ply, 1e-6).size());
}

std::string Base64(const std::string& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t chunk = static_cast<uint32_t>(static_cast<unsigned char>(bytes[i])) << 16;
    if (i + 1 < bytes.size())
      chunk |= static_cast<uint32_t>(static_cast<unsigned char>(bytes[i + 1])) << 8;
    if (i + 2 < bytes.size())
      chunk |= static_cast<uint32_t>(static_cast<unsigned char>(bytes[i + 2]));
    out += kAlphabet[(chunk >> 18) & 63];
    out += kAlphabet[(chunk >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(chunk >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[chunk & 63] : '=';
  }
  return out;
}

TEST_F(MeshLoaderTest, NodeTransformsAreAppliedWithoutUnitOrAxisChange) {
  // A glTF 2.0 triangle (0,0,0), (1,0,0), (0,1,0) placed by a node that
  // scales by 2 and translates by (1, 2, 3): expect (1,2,3), (3,2,3), (1,4,3),
  // with no y-up to z-up rotation and no unit scale.
  const float positions[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const uint16_t indices[4] = {0, 1, 2, 0};  // the last is padding
  std::string buffer(reinterpret_cast<const char*>(positions), sizeof(positions));
  buffer.append(reinterpret_cast<const char*>(indices), sizeof(indices));
  const std::string gltf = R"({
 "asset": {"version": "2.0"},
 "scene": 0, "scenes": [{"nodes": [0]}],
 "nodes": [{"name": "placed", "mesh": 0, "translation": [1, 2, 3], "scale": [2, 2, 2]}],
 "meshes": [{"name": "tri", "primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
 "materials": [{"name": "paint"}],
 "buffers": [{"byteLength": 44, "uri": "data:application/octet-stream;base64,)" +
                           Base64(buffer) + R"("}],
 "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                 {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
 "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                "min": [0, 0, 0], "max": [1, 1, 0]},
               {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}]
})";
  const TriangleMesh mesh = LoadMesh(Write("placed.gltf", gltf));
  ASSERT_EQ(mesh.triangles.size(), 1u);
  std::vector<std::array<double, 3>> corners;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d& v = mesh.vertices[mesh.triangles[0][k]];
    corners.push_back({v.x(), v.y(), v.z()});
  }
  std::sort(corners.begin(), corners.end());
  const std::vector<std::array<double, 3>> expected = {{1, 2, 3}, {1, 4, 3}, {3, 2, 3}};
  EXPECT_EQ(corners, expected);
  EXPECT_EQ(mesh.surface_names, std::vector<std::string>{"paint"});
}

TEST_F(MeshLoaderTest, PolygonsAreTriangulated) {
  // The L room's floor as one concave hexagon: ear clipping, not a fan.
  std::vector<std::string> lines = {"v 0 0 0", "v 8 0 0", "v 8 4 0", "v 4 4 0",
                                    "v 4 8 0", "v 0 8 0", "v 0 0 3", "f 1 2 3 4 5 6"};
  const TriangleMesh mesh = LoadMesh(Write("hexagon.obj", Obj(lines)));
  ASSERT_EQ(mesh.triangles.size(), 4u);
  double area = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    area += 0.5 * (mesh.vertices[t[1]] - mesh.vertices[t[0]])
                      .cross(mesh.vertices[t[2]] - mesh.vertices[t[0]])
                      .z();
  }
  EXPECT_NEAR(area, 48.0, 1e-9);  // signed: no triangle folds outside the L
}

}  // namespace
}  // namespace rassl::sim
