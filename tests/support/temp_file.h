// Test support: temporary files and directories, unique per test process, under the
// system's temporary directory. No OpenVDB.
#pragma once
#include <cstdio>
#include <filesystem>
#include <string>

#include <unistd.h>

namespace testsupport {

// $TMPDIR/fieldvol_test_PID_NAME (not created).
inline std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("fieldvol_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

// The directory $TMPDIR/fieldvol_test_PID_NAME, created.
inline std::filesystem::path tempDir(const std::string& name) {
  std::filesystem::path d = tempPath(name);
  std::filesystem::create_directories(d);
  return d;
}

// A temporary file path, removed when it goes out of scope.
struct TempFile {
  std::string path;
  explicit TempFile(const std::string& name) : path(tempPath(name)) {}
  ~TempFile() { std::remove(path.c_str()); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
};

}  // namespace testsupport
