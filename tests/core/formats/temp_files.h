// Test helper: a fixture with a scratch directory per test, removed at its
// end, and whole files in it written and read as bytes. For the tests of the
// file readers, which build their bad inputs on disk (wav_io_test,
// octomap_io_test).
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>

namespace rassl::testing {

class TempFilesTest : public ::testing::Test {
 protected:
  // The directory is <temp>/<prefix><pid>_<test name>.
  explicit TempFilesTest(std::string prefix) : prefix_(std::move(prefix)) {}

  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           (prefix_ + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path Path(const std::string& name) const { return dir_ / name; }

  std::filesystem::path WriteBytes(const std::string& name, const std::string& bytes) const {
    const std::filesystem::path path = Path(name);
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return path;
  }

  static std::string ReadBytes(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }

  std::filesystem::path dir_;

 private:
  std::string prefix_;
};

}  // namespace rassl::testing
