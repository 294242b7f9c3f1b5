// libFuzzer harness for LoadMesh and the checks that follow it in a run:
// the bytes go to a temporary file (assimp reads files, and the OBJ reader
// picks by extension), named .ply/.off/.stl when the bytes start with that
// format's signature, else .obj. Bad input must end in rassl::Error; any
// other exception, crash or check failure is a bug.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "core/error.h"
#include "sim/mesh_checks.h"
#include "sim/mesh_loader.h"
#include "sim/planar_faces.h"

namespace {

// The extension assimp should see for these bytes.
std::string ExtensionFor(std::string_view bytes) {
  if (bytes.substr(0, 3) == "ply") return ".ply";
  if (bytes.substr(0, 3) == "OFF") return ".off";
  if (bytes.substr(0, 5) == "solid") return ".stl";
  return ".obj";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() /
      ("rassl_mesh_loader_fuzz_" + std::to_string(getpid()) + ExtensionFor(bytes));
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  try {
    rassl::sim::TriangleMesh mesh = rassl::sim::LoadMesh(path);
    // What a run does next with a loaded room.
    rassl::sim::CheckClosed(mesh, path.string());
    rassl::sim::OrientTowardAir(mesh);
    rassl::sim::MergeCoplanarFaces(mesh);
    rassl::sim::IsInAir(mesh, mesh.Bounds().center(), 0.0);
  } catch (const rassl::Error&) {
    // Refused, as bad input must be.
  }
  std::error_code ignored;
  std::filesystem::remove(path, ignored);
  return 0;
}
