// Output files and folders (see core/formats/atomic_file.h). POSIX and Linux
// calls where the standard library has no equivalent: file identity (stat),
// O_EXCL creation, fsync, flock, and renameat2's atomic exchange.
#include "core/formats/atomic_file.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <stdio.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iostream>
#include <random>
#include <set>
#include <system_error>
#include <utility>

#include "core/error.h"

namespace rassl {
namespace {

namespace fs = std::filesystem;

// Symlinks followed at most this many times (Linux's own limit, ELOOP).
constexpr int kMaxSymlinkHops = 40;

// What a temporary name carries after the target's name: ".rassl-tmp.PID.RANDOM".
constexpr const char* kTemporaryTag = ".rassl-tmp.";

std::string Errno() { return std::strerror(errno); }

// The file `path` names, if it exists (stat follows symlinks).
std::optional<struct stat> Stat(const fs::path& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) return std::nullopt;
  return info;
}

bool SameFile(const struct stat& a, const struct stat& b) {
  return a.st_dev == b.st_dev && a.st_ino == b.st_ino;
}

// `path` with every symlink of its last component followed (a dangling link
// gives the path it points to), made absolute: what writing to `path` would
// actually replace.
fs::path FollowSymlinks(const fs::path& path) {
  fs::path current = fs::absolute(path);
  for (int hop = 0; hop < kMaxSymlinkHops; ++hop) {
    std::error_code error;
    if (!fs::is_symlink(fs::symlink_status(current, error))) return current;
    const fs::path link = fs::read_symlink(current, error);
    if (error) throw Error(path.string(), 0, "cannot read the symlink: " + error.message());
    current = link.is_absolute() ? link : current.parent_path() / link;
  }
  throw Error(path.string(), 0, "too many levels of symlinks");
}

// What a path that exists but is not a regular file is, for messages.
std::string KindOf(const struct stat& info) {
  if (S_ISREG(info.st_mode)) return "a regular file";
  if (S_ISDIR(info.st_mode)) return "a folder";
  if (S_ISFIFO(info.st_mode)) return "a FIFO";
  if (S_ISCHR(info.st_mode)) return "a character device";
  if (S_ISBLK(info.st_mode)) return "a block device";
  if (S_ISSOCK(info.st_mode)) return "a socket";
  return "not a regular file";
}

// "NAME.rassl-tmp.PID.RANDOM" beside `target`, unique to this process.
fs::path TemporaryName(const fs::path& target) {
  thread_local std::mt19937_64 rng(std::random_device{}() ^ static_cast<uint64_t>(::getpid()));
  return target.parent_path() / fmt::format(".{}{}{}.{:016x}", target.filename().string(),
                                            kTemporaryTag, ::getpid(), rng());
}

// True if `entry` names a temporary of `target` made by a process that is no
// longer running (its PID is in the name).
bool IsStaleTemporary(const std::string& entry, const std::string& target) {
  const std::string prefix = "." + target + kTemporaryTag;
  if (entry.rfind(prefix, 0) != 0) return false;
  const std::string rest = entry.substr(prefix.size());
  const size_t dot = rest.find('.');
  if (dot == std::string::npos || dot == 0) return false;
  long pid = 0;
  try {
    pid = std::stol(rest.substr(0, dot));
  } catch (const std::exception&) {
    return false;
  }
  if (pid <= 0) return false;
  return ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

// Removes the temporaries of `target` left by dead runs, and the
// "TARGET.rassl-tmp" of rassl versions before issue 11. Best effort.
void RemoveStaleTemporaries(const fs::path& target) {
  std::error_code error;
  const std::string name = target.filename().string();
  fs::remove(target.parent_path() / (name + ".rassl-tmp"), error);
  for (fs::directory_iterator it(target.parent_path(), error), end; !error && it != end;
       it.increment(error)) {
    if (IsStaleTemporary(it->path().filename().string(), name)) {
      std::error_code ignored;
      fs::remove_all(it->path(), ignored);
    }
  }
}

// Syncs a file or folder to disk; returns false on failure.
bool Sync(const fs::path& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

// The inputs that exist, with their identities.
std::vector<std::pair<fs::path, struct stat>> Identities(const std::vector<fs::path>& inputs) {
  std::vector<std::pair<fs::path, struct stat>> out;
  for (const fs::path& input : inputs) {
    if (const auto info = Stat(input)) out.emplace_back(input, *info);
  }
  return out;
}

void CheckNotAnInput(const fs::path& out, const std::string& shown,
                     const std::vector<fs::path>& inputs) {
  const auto info = Stat(out);
  if (!info) return;
  for (const auto& [input, identity] : Identities(inputs)) {
    if (SameFile(*info, identity)) {
      throw Error(shown, 0,
                  fmt::format("the output is the same file as the input {}; refusing to "
                              "overwrite an input",
                              input.string()));
    }
  }
}

// The names listed in a folder's manifest (none if it has none).
std::set<std::string> ReadManifest(const fs::path& folder) {
  std::set<std::string> names;
  std::ifstream in(folder / kOutputSetManifest);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) names.insert(line);
  }
  return names;
}

}  // namespace

void CheckOutputFile(const fs::path& out, const std::vector<fs::path>& inputs) {
  if (IsStandardStream(out)) return;  // standard output: nothing to replace
  const fs::path target = FollowSymlinks(out);
  if (const auto info = Stat(target); info && !S_ISREG(info->st_mode)) {
    throw Error(
        out.string(), 0,
        fmt::format("is {}, not a regular file; refusing to write an output there", KindOf(*info)));
  }
  CheckNotAnInput(target, out.string(), inputs);
}

void WriteLineOutput(const fs::path& path, const std::function<void(std::ostream&)>& write) {
  if (!IsStandardStream(path)) {
    WriteFileAtomically(path, write);
    return;
  }
  write(std::cout);
  std::cout.flush();
  if (!std::cout) throw Error("standard output", 0, "write failed");
}

void WriteFileAtomically(const fs::path& path, const std::function<void(std::ostream&)>& write) {
  // The file to replace: a symlink's target, never the link itself.
  const fs::path target = FollowSymlinks(path);
  const auto existing = Stat(target);
  if (existing && !S_ISREG(existing->st_mode)) {
    throw Error(path.string(), 0,
                fmt::format("is {}, not a regular file; refusing to write an output there",
                            KindOf(*existing)));
  }
  RemoveStaleTemporaries(target);

  // A fresh temporary beside it, with the replaced file's permissions.
  const fs::path temporary = TemporaryName(target);
  const mode_t mode = existing ? (existing->st_mode & 07777) : 0666;
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
  if (fd < 0) throw Error(path.string(), 0, "cannot open for writing: " + Errno());
  if (existing) ::fchmod(fd, mode);
  ::close(fd);

  // Write everything to the temporary; remove it on any failure.
  try {
    {
      std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
      if (!out) throw Error(path.string(), 0, "cannot open for writing");
      write(out);
      out.flush();
      if (!out) throw Error(path.string(), 0, "write failed");
    }
    if (!Sync(temporary, O_RDONLY)) throw Error(path.string(), 0, "cannot sync: " + Errno());
  } catch (...) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw;
  }

  // Rename over the target: atomic on one file system.
  if (::rename(temporary.c_str(), target.c_str()) != 0) {
    const std::string reason = Errno();
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw Error(path.string(), 0, "cannot rename the finished file into place: " + reason);
  }
}

void CheckOutputFolder(const fs::path& folder, const std::vector<std::string>& names,
                       const std::vector<fs::path>& inputs) {
  const fs::path target = FollowSymlinks(folder);
  const auto info = Stat(target);
  if (info && !S_ISDIR(info->st_mode)) {
    throw Error(
        folder.string(), 0,
        fmt::format("is {}, not a folder; refusing to write the outputs there", KindOf(*info)));
  }
  if (!info) return;
  for (const std::string& name : names) {
    CheckNotAnInput(target / name, (folder / name).string(), inputs);
  }
}

OutputFolder::OutputFolder(const fs::path& folder, std::vector<fs::path> inputs)
    : folder_(folder), inputs_(std::move(inputs)) {
  CheckOutputFolder(folder_, {}, inputs_);
  target_ = FollowSymlinks(folder_).lexically_normal();
  if (target_.filename().empty()) target_ = target_.parent_path();  // "out/" -> "out"
  const fs::path parent = target_.parent_path();
  if (target_ == parent || target_.filename() == "." || target_.filename() == "..") {
    throw Error(folder_.string(), 0, "cannot be replaced as an output folder (name it)");
  }
  std::error_code error;
  fs::create_directories(parent, error);
  if (error) {
    throw Error(folder_.string(), 0, "cannot create the output folder: " + error.message());
  }

  // A subfolder rassl did not write would be lost when the folder is replaced.
  if (fs::is_directory(target_, error)) {
    const std::set<std::string> ours = ReadManifest(target_);
    for (const auto& entry : fs::directory_iterator(target_, error)) {
      const std::string name = entry.path().filename().string();
      std::error_code kind_error;
      if (!ours.count(name) && !fs::is_regular_file(entry.symlink_status(kind_error)) &&
          !fs::is_symlink(entry.symlink_status(kind_error))) {
        throw Error((folder_ / name).string(), 0,
                    "is not a file rassl wrote, and the output folder is replaced as a whole "
                    "set; move it away or choose another --out");
      }
    }
  }

  // The lock: one writer per folder at a time.
  const fs::path lock = parent / ("." + target_.filename().string() + ".rassl-lock");
  lock_fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (lock_fd_ < 0) {
    throw Error(folder_.string(), 0,
                "cannot create the lock file " + lock.string() + ": " + Errno());
  }
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    const bool busy = errno == EWOULDBLOCK;
    char holder[32] = {};
    const ssize_t got = ::pread(lock_fd_, holder, sizeof(holder) - 1, 0);
    ::close(lock_fd_);
    lock_fd_ = -1;
    if (busy) {
      throw Error(
          folder_.string(), 0,
          fmt::format("another rassl run{} is writing this folder (lock {}); wait for it "
                      "or choose another --out",
                      got > 0 ? " (pid " + std::string(holder, static_cast<size_t>(got)) + ")"
                              : std::string(),
                      lock.string()));
    }
    throw Error(folder_.string(), 0, "cannot lock " + lock.string() + ": " + Errno());
  }
  const std::string pid = std::to_string(::getpid());
  if (::ftruncate(lock_fd_, 0) == 0) {
    [[maybe_unused]] const ssize_t wrote = ::pwrite(lock_fd_, pid.data(), pid.size(), 0);
  }

  // Under the lock, every temporary of this folder is a dead run's.
  const std::string prefix = "." + target_.filename().string() + kTemporaryTag;
  for (fs::directory_iterator it(parent, error), end; !error && it != end; it.increment(error)) {
    if (it->path().filename().string().rfind(prefix, 0) == 0) {
      std::error_code ignored;
      fs::remove_all(it->path(), ignored);
    }
  }

  // This run's temporary folder.
  temporary_ = TemporaryName(target_);
  if (::mkdir(temporary_.c_str(), 0777) != 0) {
    const std::string reason = Errno();
    ::close(lock_fd_);
    lock_fd_ = -1;
    throw Error(folder_.string(), 0, "cannot create a temporary folder beside it: " + reason);
  }
}

OutputFolder::~OutputFolder() {
  if (!committed_ && !temporary_.empty()) {
    std::error_code ignored;
    fs::remove_all(temporary_, ignored);
  }
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock
}

fs::path OutputFolder::File(const std::string& name) {
  if (name.empty() || name.find('/') != std::string::npos || name == "." || name == ".." ||
      name == kOutputSetManifest) {
    throw Error(folder_.string(), 0, "\"" + name + "\" is not a plain file name for an output");
  }
  if (std::find(names_.begin(), names_.end(), name) == names_.end()) names_.push_back(name);
  return temporary_ / name;
}

void OutputFolder::Commit() {
  if (committed_) return;
  CheckOutputFolder(folder_, names_, inputs_);

  // Keep the old folder's files that are not rassl's: hard links (or copies)
  // in the new set.
  std::error_code error;
  const bool existed = fs::is_directory(target_, error);
  if (existed) {
    const std::set<std::string> ours = ReadManifest(target_);
    for (const auto& entry : fs::directory_iterator(target_, error)) {
      const std::string name = entry.path().filename().string();
      if (name == kOutputSetManifest || ours.count(name) ||
          std::find(names_.begin(), names_.end(), name) != names_.end()) {
        continue;
      }
      std::error_code link_error;
      const fs::path kept = temporary_ / name;
      if (fs::is_symlink(entry.symlink_status(link_error))) {
        fs::copy_symlink(entry.path(), kept, link_error);
      } else {
        fs::create_hard_link(entry.path(), kept, link_error);
        if (link_error) fs::copy_file(entry.path(), kept, link_error);
      }
      if (link_error) {
        throw Error((folder_ / name).string(), 0,
                    "cannot keep this file in the new output set: " + link_error.message());
      }
    }
  }

  // The manifest: which files of the folder are this set's.
  {
    std::ofstream manifest(temporary_ / kOutputSetManifest, std::ios::trunc);
    for (const std::string& name : names_) manifest << name << '\n';
    manifest.flush();
    if (!manifest) throw Error(folder_.string(), 0, "cannot write the output set's manifest");
  }
  for (const std::string& name : names_) {
    if (!fs::exists(temporary_ / name)) {
      throw Error((folder_ / name).string(), 0, "was not written; the old set stays");
    }
  }
  Sync(temporary_ / kOutputSetManifest, O_RDONLY);
  Sync(temporary_, O_RDONLY | O_DIRECTORY);

  // The exchange: the folder becomes the new set in one step.
  if (existed) {
    if (::renameat2(AT_FDCWD, temporary_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) !=
        0) {
      if (errno != EINVAL && errno != ENOSYS) {
        throw Error(folder_.string(), 0,
                    "cannot exchange the new output set with the old one: " + Errno());
      }
      // A file system without the exchange (NFS, some FUSE): two renames,
      // with a moment between them when the folder is missing; the old set
      // is then under a temporary name that the next writer removes.
      const fs::path old = TemporaryName(target_);
      if (::rename(target_.c_str(), old.c_str()) != 0 ||
          ::rename(temporary_.c_str(), target_.c_str()) != 0) {
        throw Error(folder_.string(), 0, "cannot move the new output set into place: " + Errno());
      }
      committed_ = true;
      fs::remove_all(old, error);
      return;
    }
  } else if (::rename(temporary_.c_str(), target_.c_str()) != 0) {
    throw Error(folder_.string(), 0, "cannot move the new output set into place: " + Errno());
  }
  committed_ = true;
  Sync(target_.parent_path(), O_RDONLY | O_DIRECTORY);

  // The temporary name now holds the old set (or nothing).
  fs::remove_all(temporary_, error);
}

}  // namespace rassl
