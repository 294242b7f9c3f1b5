// OctoMap .bt/.ot files <-> rassl::VoxelMap. The one file of rassl that
// includes OctoMap (Hornung et al., "OctoMap: an efficient probabilistic 3D
// mapping framework based on octrees", Autonomous Robots 2013; file formats of
// OctoMap 1.9: AbstractOcTree::readHeader, OccupancyOcTreeBase::readBinaryNode,
// OcTreeBaseImpl::readNodesRecurs).
//
// OctoMap's readers do not bound themselves: they recurse on whatever child
// bits the data holds (no depth limit), read uninitialised bytes past the end
// of a truncated stream, and leave a half-filled tree behind on failure. So the
// whole file is read into memory and its header and node structure are checked
// here first (depth <= 16, node count equal to the declared size, data ending
// exactly at the end of the file, finite log-odds). Only a file that passes is
// handed to OctoMap, whose return value and stream state are checked again; a
// tree that fails any check is discarded. OctoMap may still print warnings to
// stderr on some inputs (for example a deprecated id "1"); that is OctoMap's
// behaviour and is accepted.
#include "core/formats/octomap_io.h"

#include <fmt/format.h>
#include <octomap/AbstractOcTree.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>

#include "core/error.h"
#include "core/formats/atomic_file.h"
#include "core/formats/input_file.h"

namespace rassl {
namespace {

// OctoMap reports progress on std::cerr and std::cout ("Reading binary
// octree type OcTree"); a library must not print, so its calls run with both
// streams muted, and its failures are detected from return values and stream
// states instead. (OcTree::writeBinary also prints with C stdio, which cannot
// be muted this way; WriteOccupancyMap therefore writes its header itself.)
class MutedStreams {
 public:
  MutedStreams() : cerr_(std::cerr.rdbuf(nullptr)), cout_(std::cout.rdbuf(nullptr)) {}
  ~MutedStreams() {
    std::cerr.rdbuf(cerr_);
    std::cout.rdbuf(cout_);
    std::cerr.clear();
    std::cout.clear();
  }
  MutedStreams(const MutedStreams&) = delete;
  MutedStreams& operator=(const MutedStreams&) = delete;

 private:
  std::streambuf* cerr_;
  std::streambuf* cout_;
};

// File headers written by OctoMap (AbstractOcTree::fileHeader and
// AbstractOccupancyOcTree::binaryFileHeader).
constexpr std::string_view kFullHeader = "# Octomap OcTree file";
constexpr std::string_view kBinaryHeader = "# Octomap OcTree binary file";

// OctoMap's trees have 16 levels below the root; keys are offset by 2^15.
constexpr int kTreeDepth = 16;
constexpr int32_t kKeyOffset = 32768;

// Pruned leaves are expanded into finest-resolution voxels; a corrupt or
// hostile file could ask for 8^16 of them. 2^23 voxels (about 0.4 GB as a
// hash set) is far more than the surfaces of any building at 1 cm.
constexpr uint64_t kMaxVoxels = uint64_t{1} << 23;

// "(accepted: 0.001 .. 10 m)", from the bounds themselves so the message
// follows them.
std::string AcceptedResolutions() {
  return fmt::format("(accepted: {} .. {} m)", kMinMapResolution, kMaxMapResolution);
}

enum class Format { kBinary, kFull };

struct Header {
  Format format = Format::kBinary;
  std::string id;
  uint64_t size = 0;
  double resolution = 0.0;
  size_t data_offset = 0;  // first byte of the node data
};

[[noreturn]] void Fail(const std::filesystem::path& path, const std::string& message) {
  throw Error(path.string(), 0, message);
}

// Reads the whole file; throws if it cannot be opened or read.
std::string ReadBytes(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) Fail(path, "no such map file");
  if (!std::filesystem::is_regular_file(path, ec)) Fail(path, "not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, "cannot open map file");
  const uintmax_t size = std::filesystem::file_size(path, ec);
  std::string bytes = ReadStreamBytes(in, ec ? 0 : size);
  if (in.bad()) Fail(path, "error while reading map file");
  return bytes;
}

// Parses the text header the way AbstractOcTree::readHeader does (tokens
// "id", "size", "res", comment lines, up to the line "data"), but strictly:
// every value must parse, and unknown keywords are errors.
Header ParseHeader(const std::filesystem::path& path, const std::string& bytes) {
  Header header;
  // First line: which of the two formats.
  const size_t first_end = bytes.find('\n');
  if (first_end == std::string::npos) Fail(path, "not an OctoMap file (no header line)");
  const std::string_view first(bytes.data(), first_end);
  if (first.substr(0, kBinaryHeader.size()) == kBinaryHeader) {
    header.format = Format::kBinary;
  } else if (first.substr(0, kFullHeader.size()) == kFullHeader) {
    header.format = Format::kFull;
  } else {
    Fail(path, "not an OctoMap file: first line does not start with \"" +
                   std::string(kBinaryHeader) + "\" or \"" + std::string(kFullHeader) + "\"");
  }

  // Header lines: keyword and value, up to "data".
  bool have_id = false, have_size = false, have_res = false, have_data = false;
  size_t pos = first_end + 1;
  long line_number = 1;
  while (pos < bytes.size() && !have_data) {
    const size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) break;  // a header line must end with a newline
    ++line_number;
    std::istringstream line(bytes.substr(pos, end - pos));
    pos = end + 1;
    std::string keyword;
    line >> keyword;
    if (keyword.empty() || keyword[0] == '#') continue;
    const std::string where = "header line " + std::to_string(line_number) + ": ";
    // A keyword and at most one value per line, so that OctoMap's token
    // reader finds the data where this parser does.
    {
      std::istringstream rest(line.str());
      std::string token;
      int tokens = 0;
      while (rest >> token) ++tokens;
      if (tokens > (keyword == "data" ? 1 : 2)) Fail(path, where + "unexpected extra tokens");
    }
    // One line per keyword: with two "res" lines the file means two things
    // (the last one won, silently: a hostile sweep).
    if ((keyword == "id" && have_id) || (keyword == "size" && have_size) ||
        (keyword == "res" && have_res)) {
      Fail(path, where + "a second \"" + keyword + "\" line");
    }
    if (keyword == "data") {
      have_data = true;
    } else if (keyword == "id") {
      have_id = static_cast<bool>(line >> header.id);
    } else if (keyword == "size") {
      std::string value;
      line >> value;
      size_t used = 0;
      try {
        if (!value.empty() && value[0] != '-') header.size = std::stoull(value, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != value.size()) Fail(path, where + "bad size \"" + value + "\"");
      have_size = true;
    } else if (keyword == "res") {
      std::string value;
      line >> value;
      size_t used = 0;
      try {
        header.resolution = std::stod(value, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != value.size() || !std::isfinite(header.resolution))
        Fail(path, where + "resolution \"" + value + "\" is not a finite number");
      have_res = true;
    } else {
      Fail(path, where + "unknown header keyword \"" + keyword + "\"");
    }
  }
  if (!have_data) Fail(path, "truncated or corrupt header: no \"data\" line");
  if (!have_id) Fail(path, "header has no tree id");
  if (!have_size) Fail(path, "header has no size");
  if (!have_res) Fail(path, "header has no resolution");
  // OctoMap maps the deprecated id "1" to "OcTree".
  if (header.id == "1") header.id = "OcTree";
  if (header.id != "OcTree") Fail(path, "not an OcTree: tree id is \"" + header.id + "\"");
  if (!(header.resolution >= kMinMapResolution && header.resolution <= kMaxMapResolution))
    Fail(path, "implausible resolution " + std::to_string(header.resolution) + " m " +
                   AcceptedResolutions());
  header.data_offset = pos;
  return header;
}

// Walks the node data as OctoMap would read it, without building a tree:
// counts nodes, bounds the depth, and reports where the data ends. Returns
// false (with a reason) on data that runs past the end or nests too deep.
struct DataCheck {
  const std::string& bytes;
  Format format;
  size_t pos;
  uint64_t nodes = 0;
  std::string reason;

  bool Node(int depth) {
    ++nodes;
    if (depth > kTreeDepth) return Bad("nodes nested deeper than 16 levels");
    if (format == Format::kFull) return FullNode(depth);
    return BinaryNode(depth);
  }

  // .bt: two bytes of 2-bit child codes (01 occupied leaf, 10 free leaf,
  // 11 inner node, recursed into after the eight codes).
  bool BinaryNode(int depth) {
    // Every node read here is an inner node; the finest level has none.
    if (depth >= kTreeDepth) return Bad("nodes nested deeper than 16 levels");
    if (bytes.size() - pos < 2) return Bad("data ends inside a node");
    const auto lo = static_cast<uint8_t>(bytes[pos]), hi = static_cast<uint8_t>(bytes[pos + 1]);
    pos += 2;
    const uint16_t codes = static_cast<uint16_t>(lo | (hi << 8));
    for (int child = 0; child < 8; ++child) {
      const int code = (codes >> (2 * child)) & 3;
      if (code == 1 || code == 2) ++nodes;  // a leaf child
    }
    for (int child = 0; child < 8; ++child) {
      if (((codes >> (2 * child)) & 3) == 3 && !Node(depth + 1)) return false;
    }
    return true;
  }

  // .ot of an OcTree: a float log-odds value, then a byte of child bits.
  bool FullNode(int depth) {
    if (bytes.size() - pos < sizeof(float) + 1) return Bad("data ends inside a node");
    float log_odds;
    std::memcpy(&log_odds, bytes.data() + pos, sizeof(float));
    if (!std::isfinite(log_odds)) return Bad("a node has a non-finite log-odds value");
    const auto children = static_cast<uint8_t>(bytes[pos + sizeof(float)]);
    pos += sizeof(float) + 1;
    for (int child = 0; child < 8; ++child) {
      if ((children >> child) & 1 && !Node(depth + 1)) return false;
    }
    return true;
  }

  bool Bad(const std::string& why) {
    reason = why;
    return false;
  }
};

// Checks the node data against the header before OctoMap sees it.
void CheckData(const std::filesystem::path& path, const std::string& bytes, const Header& header) {
  if (header.size == 0) Fail(path, "the tree is empty (size 0): no occupied voxel");
  DataCheck check{bytes, header.format, header.data_offset, 0, {}};
  if (!check.Node(0)) Fail(path, "corrupt or truncated node data: " + check.reason);
  if (check.nodes != header.size)
    Fail(path, "corrupt node data: " + std::to_string(check.nodes) +
                   " nodes where the header declares " + std::to_string(header.size));
  if (check.pos != bytes.size())
    Fail(path, "corrupt file: " + std::to_string(bytes.size() - check.pos) +
                   " bytes after the end of the tree");
}

// Lets OctoMap read the checked bytes; returns a tree or throws.
std::unique_ptr<octomap::OcTree> ReadTree(const std::filesystem::path& path,
                                          const std::string& bytes, const Header& header) {
  std::istringstream in(bytes, std::ios::binary);
  const MutedStreams muted;
  try {
    if (header.format == Format::kBinary) {
      auto tree = std::make_unique<octomap::OcTree>(header.resolution);
      const bool ok = tree->readBinary(in);
      if (!ok || in.fail() || tree->size() != header.size) Fail(path, "OctoMap failed to read it");
      return tree;
    }
    std::unique_ptr<octomap::AbstractOcTree> abstract(octomap::AbstractOcTree::read(in));
    if (!abstract || in.fail()) Fail(path, "OctoMap failed to read it");
    if (abstract->getTreeType() != "OcTree")
      Fail(path, "not an OcTree: tree type is \"" + abstract->getTreeType() + "\"");
    std::unique_ptr<octomap::OcTree> tree(dynamic_cast<octomap::OcTree*>(abstract.get()));
    if (!tree) Fail(path, "not an OcTree");
    abstract.release();
    if (tree->size() != header.size) Fail(path, "OctoMap read a different number of nodes");
    return tree;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    Fail(path, std::string("OctoMap failed to read it: ") + e.what());
  }
}

// The occupied leaves as finest-resolution keys, pruned leaves expanded.
VoxelMap ExtractVoxels(const std::filesystem::path& path, const octomap::OcTree& tree) {
  // Count first, so an absurd expansion is refused before it is allocated.
  uint64_t count = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const int level = kTreeDepth - static_cast<int>(it.getDepth());
    count += uint64_t{1} << (3 * level);
    if (count > kMaxVoxels)
      Fail(path, "the occupied leaves expand to more than " + std::to_string(kMaxVoxels) +
                     " voxels at the finest resolution");
  }
  if (count == 0) Fail(path, "the map has no occupied voxel");

  // Expand: a leaf at depth d covers 2^(16-d) keys per axis from its index key.
  VoxelMap map(tree.getResolution());
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const int span = 1 << (kTreeDepth - static_cast<int>(it.getDepth()));
    const octomap::OcTreeKey base = it.getIndexKey();
    for (int dz = 0; dz < span; ++dz)
      for (int dy = 0; dy < span; ++dy)
        for (int dx = 0; dx < span; ++dx)
          map.Insert({int32_t{base[0]} + dx - kKeyOffset, int32_t{base[1]} + dy - kKeyOffset,
                      int32_t{base[2]} + dz - kKeyOffset});
  }
  return map;
}

}  // namespace

VoxelMap ReadOccupancyMap(const std::filesystem::path& path) {
  const std::string bytes = ReadBytes(path);
  if (bytes.empty()) Fail(path, "empty map file");
  const Header header = ParseHeader(path, bytes);
  CheckData(path, bytes, header);
  const std::unique_ptr<octomap::OcTree> tree = ReadTree(path, bytes, header);
  return ExtractVoxels(path, *tree);
}

void WriteOccupancyMap(const VoxelMap& map, const std::filesystem::path& path) {
  // Refuse what ReadOccupancyMap would refuse, so every written map reads back.
  const double res = map.resolution();
  if (!(res >= kMinMapResolution && res <= kMaxMapResolution))
    Fail(path,
         "cannot write a map of resolution " + std::to_string(res) + " m " + AcceptedResolutions());
  if (map.empty()) Fail(path, "cannot write a map with no occupied voxel");

  // Build the tree: every occupied key at the maximum log-odds, then pruned.
  octomap::OcTree tree(res);
  const float occupied = tree.getClampingThresMaxLog();
  for (const VoxelKey& key : map.occupied()) {
    const auto in_range = [](int32_t k) { return k >= -kKeyOffset && k < kKeyOffset; };
    if (!in_range(key.x) || !in_range(key.y) || !in_range(key.z))
      Fail(path, "voxel key (" + std::to_string(key.x) + ", " + std::to_string(key.y) + ", " +
                     std::to_string(key.z) + ") is outside OctoMap's key range");
    const octomap::OcTreeKey octo_key(static_cast<uint16_t>(key.x + kKeyOffset),
                                      static_cast<uint16_t>(key.y + kKeyOffset),
                                      static_cast<uint16_t>(key.z + kKeyOffset));
    tree.updateNode(octo_key, occupied, /*lazy_eval=*/true);
  }
  tree.updateInnerOccupancy();
  tree.prune();

  // Serialise in memory, then write atomically.
  std::ostringstream out(std::ios::binary);
  const bool full = path.extension() == ".ot";
  const MutedStreams muted;
  bool ok = true;
  if (full) {
    ok = static_cast<bool>(tree.write(out));
  } else {
    // OcTree::writeBinary's header, then its node data; writeBinary itself
    // would also print " done." with C stdio, which cannot be muted here.
    out << kBinaryHeader
        << "\n# (feel free to add / change comments, but leave the first line as it is!)\n#\n"
        << "id " << tree.getTreeType() << "\n"
        << "size " << tree.size() << "\n"
        << "res " << tree.getResolution() << "\n"
        << "data\n";
    if (tree.getRoot() != nullptr) tree.writeBinaryNode(out, tree.getRoot());
  }
  if (!ok || !out) Fail(path, "OctoMap failed to serialise the map");
  const std::string bytes = out.str();
  WriteFileAtomically(path, [&bytes](std::ostream& file) {
    file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  });
}

}  // namespace rassl
