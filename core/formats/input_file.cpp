#include "core/formats/input_file.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <limits>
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

FileBytes ReadStreamBytes(std::istream& in, uintmax_t expected) {
  FileBytes bytes;
  size_t capacity = 0;
  // Makes room for at least `more` bytes past those held, doubling.
  const auto reserve = [&](size_t more) {
    if (bytes.size_ + more <= capacity) return;
    capacity = std::max(bytes.size_ + more, 2 * capacity);
    std::unique_ptr<char[]> grown(new char[capacity]);
    if (bytes.size_ > 0) std::memcpy(grown.get(), bytes.data_.get(), bytes.size_);
    bytes.data_ = std::move(grown);
  };
  // The expected size in one read (the file may have shrunk since its size
  // was taken: what came is what counts).
  if (expected > 0 && expected < std::numeric_limits<std::streamsize>::max() / 2) {
    reserve(static_cast<size_t>(expected));
    in.read(bytes.data_.get(), static_cast<std::streamsize>(expected));
    bytes.size_ = static_cast<size_t>(std::max<std::streamsize>(0, in.gcount()));
    if (!in) return bytes;  // the end (or an error, for the caller to see)
  }
  // Anything past it (or all of it, with no size known), block by block.
  constexpr size_t kBlock = size_t{1} << 16;
  for (;;) {
    reserve(kBlock);
    in.read(bytes.data_.get() + bytes.size_, static_cast<std::streamsize>(kBlock));
    bytes.size_ += static_cast<size_t>(std::max<std::streamsize>(0, in.gcount()));
    if (!in) return bytes;
  }
}

}  // namespace rassl
