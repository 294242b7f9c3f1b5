// Where rassl writes, and how (shared/spec/interfaces.md, "no output file is
// left half-written"; shared/spec/bad-input.md, "outputs"): every output
// check and every write of an output file or folder goes through here.
//
// - An output file is written to a unique temporary name beside it and
//   renamed over it only after everything was written, flushed and synced,
//   so a failure or a kill leaves what was there before.
// - An output path that is anything but a regular file or a path that does
//   not exist yet (a device, a FIFO, a folder) is refused; a symlink is
//   written through: its target is replaced, the link stays.
// - An output that is the same file as one of the command's inputs (by file
//   identity, device and inode, so another name or a link is caught) is
//   refused before any work.
// - A folder of outputs (simulate, evaluate) is written as a set: the files
//   go into a temporary folder beside it, which then takes the folder's
//   place in one atomic exchange (renameat2 RENAME_EXCHANGE), so after a
//   failure or a kill at any moment the folder holds the whole old set or
//   the whole new set. A lock file beside the folder (flock) makes a second
//   writer of the same folder fail at once; temporaries of dead runs are
//   removed by the next writer.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace rassl {

// The name that stands for standard input or output in place of a JSON-lines
// file (shared/spec/interfaces.md, "Streams").
inline constexpr const char* kStandardStream = "-";
inline bool IsStandardStream(const std::filesystem::path& path) { return path == kStandardStream; }

// Refuses (throws rassl::Error naming it) an output file path that names
// something other than a regular file or a path that does not exist yet, or
// that is the same file as one of `inputs` (inputs that do not exist are
// skipped: their readers refuse them). "-" (standard output) passes.
void CheckOutputFile(const std::filesystem::path& out,
                     const std::vector<std::filesystem::path>& inputs);

// Calls write(stream) on a temporary file beside `path` (after following
// symlinks), then renames it over the target. Throws rassl::Error if `path`
// is not a regular file or a new path, or if the file cannot be written; an
// exception thrown by `write` removes the temporary and propagates.
void WriteFileAtomically(const std::filesystem::path& path,
                         const std::function<void(std::ostream&)>& write);

// A JSON-lines output: standard output when `path` is "-" (the writer
// flushes each line itself, as a stream needs), else the file, written
// atomically as WriteFileAtomically does. On standard output a failure after
// some lines leaves those lines, each of them complete.
void WriteLineOutput(const std::filesystem::path& path,
                     const std::function<void(std::ostream&)>& write);

// Refuses (throws rassl::Error) an output folder that exists and is not a
// folder (after following symlinks), or whose file `name` for one of `names`
// is the same file as one of `inputs`.
void CheckOutputFolder(const std::filesystem::path& folder, const std::vector<std::string>& names,
                       const std::vector<std::filesystem::path>& inputs);

// A folder of outputs written as one set (see the top of this file).
//
//   OutputFolder out(dir, {scenario, mesh});  // lock; fail now if taken
//   WriteFileAtomically(out.File("a.jsonl"), ...);
//   WriteOccupancyMap(map, out.File("map.bt"));
//   out.Commit();                             // the folder is now the new set
//
// Files of the old folder that rassl did not write there (not listed in its
// set's manifest, `.rassl-set`) are kept: they are hard-linked into the new
// set. A subfolder rassl did not write is refused (the folder is replaced as
// a whole). Destroying an OutputFolder that was not committed removes its
// temporary folder and leaves the old set as it was.
class OutputFolder {
 public:
  // Checks the folder (CheckOutputFolder with the names known so far, none),
  // creates its parents, takes the lock (rassl::Error "another rassl run is
  // writing FOLDER" if a live run holds it), removes the temporaries of dead
  // runs and creates this run's temporary folder.
  OutputFolder(const std::filesystem::path& folder, std::vector<std::filesystem::path> inputs);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  // The path to write the set's file `name` to (inside the temporary folder);
  // `name` is a plain file name.
  std::filesystem::path File(const std::string& name);

  // Replaces the folder by the set, atomically. Throws rassl::Error if a file
  // of the set is one of the inputs or the exchange fails (the old set stays).
  void Commit();

  // The folder as given (for messages).
  const std::filesystem::path& folder() const { return folder_; }

 private:
  std::filesystem::path folder_;     // as given, for messages
  std::filesystem::path target_;     // absolute, symlinks followed
  std::filesystem::path temporary_;  // this run's set until Commit
  std::vector<std::filesystem::path> inputs_;
  std::vector<std::string> names_;
  int lock_fd_ = -1;
  bool committed_ = false;
};

// The name of the set's manifest inside an output folder.
inline constexpr const char* kOutputSetManifest = ".rassl-set";

}  // namespace rassl
