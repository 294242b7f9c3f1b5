// The raw-text checks of a mesh file, run before assimp reads it
// (sim/mesh/mesh_loader.cpp, step 1 of its order): OBJ, OFF and ASCII PLY text is
// scanned for non-finite coordinates and out-of-range face indices, OFF, PLY
// and ASCII STL strictly for their syntax, so that assimp never sees the
// files it would misread, hang on or read out of bounds on.
#pragma once

#include <string>
#include <string_view>

namespace rassl::sim {

// Chooses the check by the text's signature (and the extension, for OBJ, which
// has none) and throws rassl::Error naming `file`, the line and the element of
// the first fault. Binary STL and formats without a text check pass.
void PrescanMeshText(const std::string& file, const std::string& extension, std::string_view text);

// Text helpers the mesh reader's messages share.
std::string LowerCase(std::string_view s);
// Text from a file made safe for a one-line message: at most 80 characters,
// anything but printable ASCII shown as '?'.
std::string Printable(std::string_view text);
// "(x, y, z)" with 17 significant digits.
std::string FormatVector(double x, double y, double z);

}  // namespace rassl::sim
