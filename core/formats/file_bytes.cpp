#include "core/formats/file_bytes.h"

#include <algorithm>
#include <array>

namespace rassl {

std::string ReadStreamBytes(std::istream& in, uintmax_t expected) {
  std::string bytes;
  // The expected size in one read, shrunk to what came (the file may have
  // shrunk since its size was taken).
  if (expected > 0 && expected < bytes.max_size()) {
    bytes.resize(static_cast<size_t>(expected));
    in.read(bytes.data(), static_cast<std::streamsize>(expected));
    bytes.resize(static_cast<size_t>(std::max<std::streamsize>(0, in.gcount())));
    if (!in) return bytes;  // the end (or an error, for the caller to see)
  }
  // Anything past it (or all of it, with no size known), block by block.
  std::array<char, 1 << 16> block;
  while (in.read(block.data(), block.size()) || in.gcount() > 0) {
    bytes.append(block.data(), static_cast<size_t>(in.gcount()));
  }
  return bytes;
}

}  // namespace rassl
