// Tests of core/octomap_io: round trips, files written by OctoMap itself, and
// one test per "map file" row of shared/spec/bad-input.md. The bad files are
// built here with OctoMap directly (tests may include it; core may not).
#include "core/formats/octomap_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/voxel_map.h"
#include "tests/core/formats/temp_files.h"

namespace rassl {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A scratch directory per test (tests/core/formats/temp_files.h).
class OctomapIo : public testing::TempFilesTest {
 protected:
  OctomapIo() : TempFilesTest("rassl_octomap_io_test_") {}

  // Expects ReadOccupancyMap to throw rassl::Error naming the file and saying `what`.
  static void ExpectRefused(const fs::path& path, const std::string& what) {
    try {
      const VoxelMap map = ReadOccupancyMap(path);
      ADD_FAILURE() << path << " was accepted with " << map.size() << " voxels";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(path.string()));
      EXPECT_THAT(e.what(), HasSubstr(what)) << "for " << path;
    }
  }
};

// A small OcTree with occupied and free voxels around the origin, via OctoMap.
octomap::OcTree SmallTree(double resolution) {
  octomap::OcTree tree(resolution);
  for (int i = -3; i <= 3; ++i) {
    tree.updateNode(octomap::point3d(0.1f * i, 0.05f, -0.2f), true);
    tree.updateNode(octomap::point3d(0.05f, 0.1f * i, 0.3f), false);
  }
  return tree;
}

std::string BinaryBytes(octomap::OcTree& tree) {
  std::ostringstream out;
  EXPECT_TRUE(tree.writeBinary(out));
  return out.str();
}

std::string FullBytes(const octomap::OcTree& tree) {
  std::ostringstream out;
  EXPECT_TRUE(tree.write(out));
  return out.str();
}

// Occupied keys of an OctoMap tree in rassl's convention (key - 32768).
VoxelMap::KeySet OccupiedKeys(const octomap::OcTree& tree) {
  VoxelMap::KeySet keys;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const int span = 1 << (tree.getTreeDepth() - it.getDepth());
    const octomap::OcTreeKey base = it.getIndexKey();
    for (int dz = 0; dz < span; ++dz)
      for (int dy = 0; dy < span; ++dy)
        for (int dx = 0; dx < span; ++dx)
          keys.insert({base[0] + dx - 32768, base[1] + dy - 32768, base[2] + dz - 32768});
  }
  return keys;
}

TEST(OctomapKeys, RasslKeyIsOctomapKeyMinus32768) {
  // VoxelMap::KeyOf (floor(p / res)) must equal OctoMap's coordToKey - 2^15.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coord(-40.0, 40.0);
  for (const double res : {0.01, 0.05, 0.1, 0.25}) {
    const octomap::OcTree tree(res);
    const VoxelMap map(res);
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector3d p(coord(rng), coord(rng), coord(rng));
      const VoxelKey key = map.KeyOf(p);
      const octomap::OcTreeKey octo(tree.coordToKey(p.x()), tree.coordToKey(p.y()),
                                    tree.coordToKey(p.z()));
      ASSERT_EQ(key.x, octo[0] - 32768) << "res " << res << " p " << p.transpose();
      ASSERT_EQ(key.y, octo[1] - 32768) << "res " << res << " p " << p.transpose();
      ASSERT_EQ(key.z, octo[2] - 32768) << "res " << res << " p " << p.transpose();
    }
  }
}

TEST_F(OctomapIo, BinaryRoundTripKeepsKeySet) {
  // Random scattered keys plus a solid 8^3 block aligned to the octree (pruned on write).
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int32_t> key(-300, 300);
  for (int trial = 0; trial < 5; ++trial) {
    VoxelMap map(0.05 * (trial + 1));
    for (int i = 0; i < 500; ++i) map.Insert({key(rng), key(rng), key(rng)});
    for (int x = 0; x < 8; ++x)
      for (int y = 0; y < 8; ++y)
        for (int z = 0; z < 8; ++z) map.Insert({x - 64, y + 8, z});
    const fs::path path = Path("round_trip.bt");
    WriteOccupancyMap(map, path);
    const VoxelMap back = ReadOccupancyMap(path);
    EXPECT_DOUBLE_EQ(back.resolution(), map.resolution());
    EXPECT_EQ(back.occupied(), map.occupied()) << "trial " << trial;
  }
}

TEST_F(OctomapIo, FullFormatRoundTripKeepsKeySet) {
  VoxelMap map(0.1);
  for (int i = -20; i <= 20; ++i) map.Insert({i, -i, 3});
  const fs::path path = Path("round_trip.ot");
  WriteOccupancyMap(map, path);
  EXPECT_THAT(ReadBytes(path), ::testing::StartsWith("# Octomap OcTree file"));
  EXPECT_EQ(ReadOccupancyMap(path).occupied(), map.occupied());
}

TEST_F(OctomapIo, ReadsBinaryAndFullFilesWrittenByOctomap) {
  // Points at voxel centres plus jitter well inside the voxel (float coordinates in OctoMap).
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> key(-50, 50);
  std::uniform_real_distribution<double> jitter(-0.4, 0.4);
  const double res = 0.1;
  octomap::OcTree tree(res);
  VoxelMap expected(res);
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d p =
        (Eigen::Vector3d(key(rng), key(rng), key(rng)) +
         Eigen::Vector3d(0.5 + jitter(rng), 0.5 + jitter(rng), 0.5 + jitter(rng))) *
        res;
    tree.updateNode(octomap::point3d(p.x(), p.y(), p.z()), true);
    expected.Insert(expected.KeyOf(p));
  }
  // A few free voxels, which must not appear.
  tree.updateNode(octomap::point3d(10.05f, 10.05f, 10.05f), false);
  const fs::path bt = Path("octomap.bt"), ot = Path("octomap.ot");
  ASSERT_TRUE(tree.writeBinary(bt.string()));
  ASSERT_TRUE(tree.write(ot.string()));
  EXPECT_EQ(ReadOccupancyMap(bt).occupied(), expected.occupied());
  EXPECT_EQ(ReadOccupancyMap(ot).occupied(), expected.occupied());
}

TEST_F(OctomapIo, ExpandsPrunedLeavesToFinestVoxels) {
  // A solid 16^3 block aligned to the octree prunes to one leaf at depth 12.
  octomap::OcTree tree(0.05);
  const octomap::OcTreeKey base(32768 + 32, 32768 - 48, 32768 + 16);
  for (int x = 0; x < 16; ++x)
    for (int y = 0; y < 16; ++y)
      for (int z = 0; z < 16; ++z)
        tree.updateNode(octomap::OcTreeKey(base[0] + x, base[1] + y, base[2] + z), true);
  tree.prune();
  int coarse_leaves = 0;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it)
    coarse_leaves += tree.isNodeOccupied(*it) && it.getDepth() < tree.getTreeDepth();
  ASSERT_GT(coarse_leaves, 0) << "the block did not prune; the test proves nothing";
  const fs::path path = Path("pruned.bt");
  ASSERT_TRUE(tree.writeBinary(path.string()));
  const VoxelMap map = ReadOccupancyMap(path);
  EXPECT_EQ(map.size(), 16u * 16u * 16u);
  EXPECT_EQ(map.occupied(), OccupiedKeys(tree));
  EXPECT_TRUE(map.Contains({32, -48, 16}));
  EXPECT_TRUE(map.Contains({47, -33, 31}));
  EXPECT_FALSE(map.Contains({48, -33, 31}));
}

TEST_F(OctomapIo, RefusesMissingFile) { ExpectRefused(Path("missing.bt"), "no such map file"); }

TEST_F(OctomapIo, RefusesDirectory) { ExpectRefused(dir_, "not a regular file"); }

TEST_F(OctomapIo, RefusesEmptyFile) {
  ExpectRefused(WriteBytes("empty.bt", ""), "empty");
  ExpectRefused(WriteBytes("empty.ot", ""), "empty");
}

TEST_F(OctomapIo, RefusesCorruptFiles) {
  // Garbage, a mesh file, random bytes: no OctoMap header.
  ExpectRefused(WriteBytes("garbage.bt", "hello world\n"), "not an OctoMap file");
  ExpectRefused(WriteBytes("mesh.ot", "solid cube\nfacet normal 0 0 1\n"), "not an OctoMap file");
  std::mt19937_64 rng(3);
  std::string noise(4096, '\0');
  for (char& c : noise) c = static_cast<char>(rng() & 0xff);
  ExpectRefused(WriteBytes("noise.bt", noise), "not an OctoMap file");

  // A valid header followed by random node data.
  octomap::OcTree tree = SmallTree(0.1);
  const std::string good = BinaryBytes(tree);
  const size_t data = good.find("data\n") + 5;
  ExpectRefused(WriteBytes("random_data.bt", good.substr(0, data) + noise), "corrupt");
  // Trailing bytes after the tree, a wrong declared size, a header without data line.
  ExpectRefused(WriteBytes("trailing.bt", good + "xx"), "after the end of the tree");
  std::string wrong_size = good;
  const size_t size_at = wrong_size.find("size ");
  wrong_size.replace(size_at, wrong_size.find('\n', size_at) - size_at, "size 3");
  ExpectRefused(WriteBytes("wrong_size.bt", wrong_size), "declares 3");
  ExpectRefused(WriteBytes("no_data.bt", good.substr(0, data - 5)), "no \"data\" line");
  ExpectRefused(
      WriteBytes("unknown_key.bt", good.substr(0, data - 5) + "color 1\n" + good.substr(data - 5)),
      "unknown header keyword");
  // A keyword twice (two "res" lines: the last won, silently; a hostile sweep).
  ExpectRefused(
      WriteBytes("two_res.bt", good.substr(0, data - 5) + "res 5\n" + good.substr(data - 5)),
      "a second \"res\" line");
}

TEST_F(OctomapIo, RefusesDeeplyNestedData) {
  // Every child code "inner node" at every level: OctoMap would recurse past the 16 levels.
  octomap::OcTree tree = SmallTree(0.1);
  const std::string good = BinaryBytes(tree);
  const size_t data = good.find("data\n") + 5;
  ExpectRefused(WriteBytes("deep.bt", good.substr(0, data) + std::string(4000, '\xff')), "deeper");
}

TEST_F(OctomapIo, RefusesTruncatedFilesAtManyLengths) {
  // Prefixes of a valid .bt and .ot are refused, and never crash or hang.
  octomap::OcTree tree = SmallTree(0.1);
  for (const auto& [name, bytes] :
       {std::pair<std::string, std::string>{"cut.bt", BinaryBytes(tree)},
        std::pair<std::string, std::string>{"cut.ot", FullBytes(tree)}}) {
    ASSERT_FALSE(ReadOccupancyMap(WriteBytes(name, bytes)).empty());
    // Every length through the header and the first nodes, then a stride, then the
    // last bytes (each case writes a file: about 5 ms on this machine's disk).
    std::vector<size_t> lengths;
    for (size_t length = 1; length < bytes.size(); ++length) {
      if (length < 96 || length % 7 == 0 || length + 8 >= bytes.size()) lengths.push_back(length);
    }
    for (const size_t length : lengths) {
      const fs::path path = WriteBytes(name, bytes.substr(0, length));
      EXPECT_THROW(ReadOccupancyMap(path), Error)
          << name << " cut to " << length << " of " << bytes.size() << " bytes";
    }
  }
}

TEST_F(OctomapIo, BitFlippedFilesAreRefusedOrReadSafely) {
  // A flipped bit either gives rassl::Error or a valid-looking map; never a crash.
  // 150 seeded flips per format (each writes a file; some turn a leaf into a
  // coarse occupied block that expands to millions of voxels, which takes time).
  octomap::OcTree tree = SmallTree(0.1);
  std::mt19937_64 rng(17);
  int refused = 0, read = 0;
  for (const auto& [name, good] :
       {std::pair<std::string, std::string>{"flip.bt", BinaryBytes(tree)},
        std::pair<std::string, std::string>{"flip.ot", FullBytes(tree)}}) {
    for (int flip = 0; flip < 150; ++flip) {
      {
        const size_t byte = rng() % good.size();
        const int bit = static_cast<int>(rng() % 8);
        std::string bad = good;
        bad[byte] = static_cast<char>(bad[byte] ^ (1 << bit));
        try {
          const VoxelMap map = ReadOccupancyMap(WriteBytes(name, bad));
          EXPECT_FALSE(map.empty());
          EXPECT_TRUE(std::isfinite(map.resolution()));
          ++read;
        } catch (const Error&) {
          ++refused;
        }
      }
    }
  }
  EXPECT_GT(refused, 0);
  std::cout << "bit flips: " << refused << " refused, " << read << " read as a valid map\n";
}

TEST_F(OctomapIo, RefusesTreesThatAreNotOcTrees) {
  // A ColorOcTree .ot written by OctoMap, and headers naming other tree types.
  octomap::ColorOcTree color(0.1);
  color.updateNode(octomap::point3d(0.05f, 0.05f, 0.05f), true);
  const fs::path color_path = Path("color.ot");
  ASSERT_TRUE(color.write(color_path.string()));
  ExpectRefused(color_path, "not an OcTree");

  octomap::OcTree tree = SmallTree(0.1);
  for (std::string bytes : {BinaryBytes(tree), FullBytes(tree)}) {
    const size_t id_at = bytes.find("id OcTree");
    bytes.replace(id_at, 9, "id CountingOcTree");
    ExpectRefused(WriteBytes("counting.ot", bytes), "not an OcTree");
  }
}

TEST_F(OctomapIo, RefusesNonFiniteOrImplausibleResolution) {
  octomap::OcTree tree = SmallTree(0.1);
  const std::string good = BinaryBytes(tree);
  const size_t res_at = good.find("res ");
  const size_t res_end = good.find('\n', res_at);
  const auto with_res = [&](const std::string& value) {
    std::string bytes = good;
    bytes.replace(res_at, res_end - res_at, "res " + value);
    return bytes;
  };
  for (const std::string value : {"nan", "inf", "-inf", "1e400", "abc", ""})
    ExpectRefused(WriteBytes("res.bt", with_res(value)), "not a finite number");
  for (const std::string value : {"0", "-0.1", "1e-5", "0.0009", "10.5", "1e300"})
    ExpectRefused(WriteBytes("res.bt", with_res(value)), "implausible resolution");
  // The message states the range from the bounds themselves.
  ExpectRefused(WriteBytes("res.bt", with_res("20")), "(accepted: 0.001 .. 10 m)");
  // The limits themselves are accepted.
  for (const std::string value : {"0.001", "10"})
    EXPECT_FALSE(ReadOccupancyMap(WriteBytes("res.bt", with_res(value))).empty()) << value;
}

TEST_F(OctomapIo, RefusesMapsWithNoOccupiedVoxel) {
  // An empty tree (size 0) and a tree of free voxels only, both formats.
  octomap::OcTree empty(0.1);
  ExpectRefused(WriteBytes("empty_tree.bt", BinaryBytes(empty)), "no occupied voxel");
  ExpectRefused(WriteBytes("empty_tree.ot", FullBytes(empty)), "no occupied voxel");
  octomap::OcTree free_only(0.1);
  for (int i = 0; i < 10; ++i) free_only.updateNode(octomap::point3d(0.1f * i, 0, 0), false);
  ExpectRefused(WriteBytes("free.bt", BinaryBytes(free_only)), "no occupied voxel");
  ExpectRefused(WriteBytes("free.ot", FullBytes(free_only)), "no occupied voxel");
}

TEST_F(OctomapIo, RefusesAbsurdExpansionOfPrunedLeaves) {
  // A hand-made .bt whose root has eight occupied children at depth 1 (code bits
  // 01 read as bit 0 clear, bit 1 set): 8 x 8^15 voxels.
  const std::string bytes =
      "# Octomap OcTree binary file\nid OcTree\nsize 9\nres 0.1\ndata\n" + std::string(2, '\xaa');
  ExpectRefused(WriteBytes("absurd.bt", bytes), "expand to more than");
}

TEST_F(OctomapIo, WriteRefusesMapsItCouldNotReadBack) {
  EXPECT_THROW(WriteOccupancyMap(VoxelMap(0.1), Path("empty.bt")), Error);
  VoxelMap coarse(20.0);
  coarse.Insert({0, 0, 0});
  try {
    WriteOccupancyMap(coarse, Path("coarse.bt"));
    ADD_FAILURE() << "a map of 20 m voxels was written";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("resolution 20.0"));
    EXPECT_THAT(e.what(), HasSubstr("(accepted: 0.001 .. 10 m)"));
  }
  VoxelMap far(0.1);
  far.Insert({40000, 0, 0});
  EXPECT_THROW(WriteOccupancyMap(far, Path("far.bt")), Error);
  EXPECT_FALSE(fs::exists(Path("far.bt")));
}

}  // namespace
}  // namespace rassl
