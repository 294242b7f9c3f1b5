#include "core/formats/atomic_file.h"

#include <fstream>
#include <system_error>

#include "core/error.h"

namespace rassl {

void WriteFileAtomically(const std::filesystem::path& path,
                         const std::function<void(std::ostream&)>& write) {
  std::filesystem::path temporary = path;
  temporary += ".rassl-tmp";

  // Write everything to the temporary; remove it on any failure.
  try {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(path.string(), 0, "cannot open for writing");
    write(out);
    out.flush();
    if (!out) throw Error(path.string(), 0, "write failed");
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw;
  }

  // Rename over the target: atomic on one file system.
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::filesystem::remove(temporary, error);
    throw Error(path.string(), 0, "cannot rename the finished file into place");
  }
}

void CreateOutputFolder(const std::filesystem::path& folder) {
  std::error_code error;
  std::filesystem::create_directories(folder, error);
  if (error) {
    throw Error(folder.string(), 0, "cannot create the output folder: " + error.message());
  }
}

}  // namespace rassl
