#include "core/formats/input_file.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <system_error>

#include "core/error.h"

namespace rassl {

void CheckInputFile(const std::filesystem::path& path, std::string_view what) {
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);
  if (path.empty()) throw Error(fmt::format("an empty path where {} was meant", what));
  if (!std::filesystem::exists(status)) {
    throw Error(path.string(), 0, fmt::format("no such file ({} was meant)", what));
  }
  if (std::filesystem::is_directory(status)) {
    throw Error(path.string(), 0, fmt::format("is a folder, not {}", what));
  }
  if (!std::filesystem::is_regular_file(status)) {
    throw Error(path.string(), 0,
                fmt::format("is not a regular file (a FIFO or a device?), not {}; a stream is "
                            "given as - where the command reads one",
                            what));
  }
}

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
