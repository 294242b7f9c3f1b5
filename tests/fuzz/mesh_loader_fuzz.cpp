// libFuzzer harness for the mesh reader (ParseMesh, LoadMesh's checks on
// bytes in memory, so no file is written per input) and the checks that
// follow it in a run: the bytes are read as .ply/.off/.stl when they start
// with that format's signature, else as .obj. Bad input must end in
// rassl::Error; any other exception, crash or check failure is a bug.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "core/error.h"
#include "sim/mesh/mesh_checks.h"
#include "sim/mesh/mesh_loader.h"
#include "sim/mesh/planar_faces.h"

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
  const std::string name = "fuzz" + ExtensionFor(bytes);
  try {
    rassl::sim::TriangleMesh mesh = rassl::sim::ParseMesh(bytes, name);
    // What a run does next with a loaded room.
    rassl::sim::CheckClosed(mesh, name);
    rassl::sim::OrientTowardAir(mesh);
    rassl::sim::MergeCoplanarFaces(mesh);
    rassl::sim::IsInAir(mesh, mesh.Bounds().center(), 0.0);
  } catch (const rassl::Error&) {
    // Refused, as bad input must be.
  }
  return 0;
}
