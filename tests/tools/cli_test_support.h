// Runs the real `rassl` program for the tools tests and captures its exit
// status, standard output and standard error.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>

namespace rassl::testing {

struct RunResult {
  int status = -1;
  std::string out;
  std::string err;
};

inline std::string ReadAll(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every regular file under `dir` (relative path -> bytes), but the lock
// files beside output folders (they hold the writer's process id): what two
// runs that must agree byte for byte are compared by.
inline std::map<std::string, std::string> FilesUnder(const std::filesystem::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().filename().string();
    if (name.find(".rassl-lock") != std::string::npos) continue;
    files[std::filesystem::relative(entry.path(), dir).string()] = ReadAll(entry.path());
  }
  return files;
}

// A fresh folder under the system temp folder, removed by the caller.
inline std::filesystem::path MakeTempDir(const std::string& tag) {
  std::random_device device;
  const auto dir =
      std::filesystem::temp_directory_path() / ("rassl-" + tag + "-" + std::to_string(device()));
  std::filesystem::create_directories(dir);
  return dir;
}

// `arguments` is appended to the program path as shell words (quote them).
inline RunResult RunRassl(const std::string& arguments, const std::filesystem::path& scratch) {
  const auto out = scratch / "stdout.txt";
  const auto err = scratch / "stderr.txt";
  const std::string command = std::string("'") + RASSL_BINARY + "' " + arguments + " >'" +
                              out.string() + "' 2>'" + err.string() + "' </dev/null";
  const int raw = std::system(command.c_str());
  RunResult result;
  result.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  result.out = ReadAll(out);
  result.err = ReadAll(err);
  return result;
}

}  // namespace rassl::testing
