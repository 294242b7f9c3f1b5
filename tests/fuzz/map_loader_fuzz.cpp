// libFuzzer harness for the OctoMap loader (core/formats/octomap_io.h): the bytes go
// to a temporary .ot file if they start with the full-format header, else to
// a .bt file, and ReadOccupancyMap must either return a map or throw
// rassl::Error; any other exception or a crash is a bug.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"
#include "core/formats/octomap_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // The extension follows the content, as a user's file would.
  static const char kFullHeader[] = "# Octomap OcTree file";
  const bool full = size >= sizeof(kFullHeader) - 1 &&
                    std::memcmp(data, kFullHeader, sizeof(kFullHeader) - 1) == 0;
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() /
      ("rassl_map_loader_fuzz_" + std::to_string(::getpid()) + (full ? ".ot" : ".bt"));
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const rassl::VoxelMap map = rassl::ReadOccupancyMap(path);
    // A map that was accepted is usable: non-empty, plausible resolution.
    if (map.empty() || !(map.resolution() > 0.0)) __builtin_trap();
  } catch (const rassl::Error&) {
    // Refused with a message: the expected outcome for bad bytes.
  }
  std::error_code ignored;
  std::filesystem::remove(path, ignored);
  return 0;
}
