// Test support: temporary files and directories, unique per test process, under the
// system's temporary directory, and whole-file reads and writes. No OpenVDB.
#pragma once
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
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

// tempDir(name), made once per process (for a test file's helpers).
inline const std::filesystem::path& sharedTempDir(const std::string& name) {
  static std::map<std::string, std::filesystem::path> dirs;
  auto it = dirs.find(name);
  if (it == dirs.end()) it = dirs.emplace(name, tempDir(name)).first;
  return it->second;
}

// A whole file's bytes, and a file made of bytes (tests write their inputs).
inline std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
inline void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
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
