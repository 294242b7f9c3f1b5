// `rassl voxelize` end to end: the map it writes is the voxelizer's, same
// seed same bytes, bad option values are usage errors (status 2) and bad
// input is status 1, with nothing written either way.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include "cli_test_support.h"
#include "core/formats/octomap_io.h"
#include "sim/models/voxelizer.h"

namespace rassl {
namespace {

using testing::MakeTempDir;
using testing::ReadAll;
using testing::RunRassl;

// The classroom box [0, 7] x [0, 7] x [0, 3], inward-facing, as OBJ; and
// the same mesh in memory.
sim::TriangleMesh Room() {
  sim::TriangleMesh mesh;
  for (int i = 0; i < 8; ++i)
    mesh.vertices.emplace_back(i & 1 ? 7 : 0, i & 2 ? 7 : 0, i & 4 ? 3 : 0);
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    mesh.triangles.emplace_back(q[0], q[1], q[2]);
    mesh.triangles.emplace_back(q[0], q[2], q[3]);
  }
  mesh.triangle_surfaces.assign(mesh.triangles.size(), 0);
  mesh.surface_names = {"wall"};
  return mesh;
}

std::filesystem::path WriteRoomObj(const std::filesystem::path& dir) {
  const sim::TriangleMesh mesh = Room();
  const auto path = dir / "room.obj";
  std::ofstream out(path);
  out << "o room\n";
  for (const Eigen::Vector3d& v : mesh.vertices)
    out << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
  for (const Eigen::Vector3i& t : mesh.triangles) {
    out << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
  }
  return path;
}

std::string Quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

TEST(Voxelize, WritesTheExactMapAndOneLine) {
  const auto dir = MakeTempDir("voxelize");
  const auto obj = WriteRoomObj(dir);
  const auto map_path = dir / "map.bt";
  const auto result =
      RunRassl("voxelize " + Quoted(obj) + " --resolution 0.1 --out " + Quoted(map_path), dir);
  ASSERT_EQ(result.status, 0) << result.err;
  EXPECT_EQ(std::count(result.out.begin(), result.out.end(), '\n'), 1) << result.out;
  EXPECT_NE(result.out.find("voxels"), std::string::npos) << result.out;

  // With no noise the file holds exactly the voxelizer's map.
  const VoxelMap read = ReadOccupancyMap(map_path);
  const VoxelMap expected = sim::Voxelize(Room(), 0.1);
  EXPECT_NEAR(read.resolution(), 0.1, 1e-12);
  EXPECT_EQ(read.size(), expected.size());
  for (const VoxelKey& key : expected.occupied()) {
    ASSERT_TRUE(read.Contains(key)) << key.x << " " << key.y << " " << key.z;
  }
  EXPECT_NE(result.out.find(std::to_string(expected.size())), std::string::npos) << result.out;
  std::filesystem::remove_all(dir);
}

TEST(Voxelize, YUpMillimetreMeshWithItsOptionsGivesTheMetreMap) {
  // The room written y-up in millimetres: refused as an absurd size, naming
  // the unit option's scenario key; with --mesh-up y --mesh-unit-scale 0.001
  // the same map as the z-up metre room.
  const auto dir = MakeTempDir("voxelize_frame");
  const auto obj = dir / "scan.obj";
  {
    std::ofstream out(obj);
    out << "o room\n";
    for (const Eigen::Vector3d& v : Room().vertices) {
      out << "v " << 1000 * v.x() << " " << 1000 * v.z() << " " << -1000 * v.y() << "\n";
    }
    for (const Eigen::Vector3i& t : Room().triangles) {
      out << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
    }
  }
  const auto map_path = dir / "map.bt";
  const auto refused =
      RunRassl("voxelize " + Quoted(obj) + " --resolution 0.1 --out " + Quoted(map_path), dir);
  EXPECT_EQ(refused.status, 1) << refused.err;
  EXPECT_NE(refused.err.find("mesh_unit_scale"), std::string::npos) << refused.err;
  EXPECT_FALSE(std::filesystem::exists(map_path));
  const auto result = RunRassl("voxelize " + Quoted(obj) +
                                   " --mesh-up y --mesh-unit-scale 0.001 --resolution 0.1 --out " +
                                   Quoted(map_path),
                               dir);
  ASSERT_EQ(result.status, 0) << result.err;
  const VoxelMap read = ReadOccupancyMap(map_path);
  const VoxelMap expected = sim::Voxelize(Room(), 0.1);
  EXPECT_EQ(read.size(), expected.size());
  for (const VoxelKey& key : expected.occupied()) {
    ASSERT_TRUE(read.Contains(key)) << key.x << " " << key.y << " " << key.z;
  }
  EXPECT_EQ(RunRassl("voxelize " + Quoted(obj) + " --mesh-up w --resolution 0.1 --out " +
                         Quoted(map_path),
                     dir)
                .status,
            2);
  std::filesystem::remove_all(dir);
}

TEST(Voxelize, SameSeedSameBytesWithTheSlamModel) {
  const auto dir = MakeTempDir("voxelize-determinism");
  const auto obj = WriteRoomObj(dir);
  for (const char* run : {"a", "b", "c"}) {
    const std::string seed = std::string(run) == "c" ? "8" : "7";
    const auto result = RunRassl("voxelize " + Quoted(obj) + " --resolution 0.1 --preset slam" +
                                     " --seed " + seed + " --out " + Quoted(dir / run) + ".bt",
                                 dir);
    ASSERT_EQ(result.status, 0) << result.err;
  }
  EXPECT_EQ(ReadAll(dir / "a.bt"), ReadAll(dir / "b.bt"));
  EXPECT_NE(ReadAll(dir / "a.bt"), ReadAll(dir / "c.bt")) << "another seed gave the same map";
  std::filesystem::remove_all(dir);
}

TEST(Voxelize, BadOptionValuesAreUsageErrorsAndWriteNothing) {
  // bad-input.md, options: resolution <= 0, probabilities outside [0, 1],
  // any NaN (and infinities).
  const auto dir = MakeTempDir("voxelize-options");
  const auto obj = WriteRoomObj(dir);
  const auto out = dir / "map.bt";
  for (const std::string bad :
       {"--resolution 0", "--resolution -0.1", "--resolution nan", "--resolution inf",
        "--resolution 0.1 --jitter 1.5", "--resolution 0.1 --jitter nan",
        "--resolution 0.1 --hole-rate -0.1", "--resolution 0.1 --outlier-rate 2",
        "--resolution 0.1 --pose-error-position -0.01",
        "--resolution 0.1 --pose-error-position nan", "--resolution 0.1 --pose-error-angle-deg inf",
        "--resolution 0.1 --preset perfect", "--resolution 0.1 --seed -1",
        // A hostile sweep: 1e6 m overflowed the voxel keys' conversion, and
        // the range matches what a map file may have.
        "--resolution 0.1 --pose-error-position 1e6",
        "--resolution 0.1 --pose-error-angle-deg 1e308", "--resolution 11",
        "--resolution 0.0005"}) {
    const auto result =
        RunRassl("voxelize " + Quoted(obj) + " " + bad + " --out " + Quoted(out), dir);
    EXPECT_EQ(result.status, 2) << bad << ": " << result.err;
    EXPECT_EQ(result.err.rfind("rassl: error:", 0), 0u) << bad << ": " << result.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << bad;
  }
  std::filesystem::remove_all(dir);
}

TEST(Voxelize, BadInputIsStatusOneAndWritesNothing) {
  const auto dir = MakeTempDir("voxelize-input");
  const auto obj = WriteRoomObj(dir);
  const auto out = dir / "map.bt";
  const std::string cases[] = {
      // A missing mesh file, named in the message.
      "voxelize " + Quoted(dir / "missing.obj") + " --resolution 0.1 --out " + Quoted(out),
      // A grid too fine for the cap on voxel columns.
      "voxelize " + Quoted(obj) + " --resolution 0.001 --out " + Quoted(out),
      // A map model that leaves nothing to write.
      "voxelize " + Quoted(obj) + " --resolution 0.1 --hole-rate 1 --out " + Quoted(out)};
  for (const std::string& command : cases) {
    const auto result = RunRassl(command, dir);
    EXPECT_EQ(result.status, 1) << command << ": " << result.err;
    EXPECT_EQ(result.err.rfind("rassl: error:", 0), 0u) << command << ": " << result.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << command;
  }
  EXPECT_NE(RunRassl(cases[0], dir).err.find("missing.obj"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rassl
