#pragma once
// A fresh folder for a test's files (tests only).

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace skyrelay::testing {

/// An empty folder skyrelay_test_<name>_<pid> under the temp directory, private to this
/// process: ctest runs each test of a suite as its own process, in parallel, and each runs the
/// suite's set-up.
inline std::filesystem::path temp_dir(const std::string& name) {
  std::string leaf = "skyrelay_test_";
  leaf += name;
  leaf += '_';
  leaf += std::to_string(::getpid());
  const std::filesystem::path d = std::filesystem::temp_directory_path() / leaf;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// temp_dir(name), removed with everything in it when the object goes out of scope.
class TempDir {
 public:
  explicit TempDir(const std::string& name) : path_(temp_dir(name)) {}
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace skyrelay::testing
