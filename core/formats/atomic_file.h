// Writes an output file so that a failed run never leaves it half-written:
// the content goes to a temporary name beside it, which is renamed over the
// target only after everything was written and flushed.
#pragma once

#include <filesystem>
#include <functional>
#include <ostream>

namespace rassl {

// Calls write(stream) on a temporary file, then renames it to `path`.
// Throws rassl::Error if the file cannot be written; an exception thrown by
// `write` removes the temporary and propagates.
void WriteFileAtomically(const std::filesystem::path& path,
                         const std::function<void(std::ostream&)>& write);

// Creates the folder (and its parents) that outputs go into; throws
// rassl::Error naming it if that fails.
void CreateOutputFolder(const std::filesystem::path& folder);

}  // namespace rassl
