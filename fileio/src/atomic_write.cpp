// The atomic write of a file (atomic_write.h): mkstemp beside the output, the stream
// checked after writing, fsync, rename; the temporary file removed on any failure.
#include "fileio/atomic_write.h"

#include "fileio/output_path.h"
#include "fileio/temp_file_guard.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace fileio {

namespace {

namespace fs = std::filesystem;

std::string tempTemplate(const std::string& outPath) {
  fs::path p(outPath);
  fs::path dir = p.parent_path();
  if (dir.empty()) dir = ".";
  return (dir / ("." + p.filename().string() + ".tmp.XXXXXX")).string();
}

[[noreturn]] void fail(const std::string& outPath, const std::string& why) {
  throw std::runtime_error("cannot write '" + outPath + "': " + why);
}

// Creates the temporary file beside `outPath` (mkstemp); returns its descriptor and
// sets `tmp` to its path. Throws (fail) for an empty path, a directory, or when the
// file cannot be created.
int createTemp(const std::string& outPath, std::string& tmp) {
  if (outPath.empty()) throw std::runtime_error("no output path given");
  std::error_code ec;
  if (fs::is_directory(outPath, ec)) fail(outPath, "it is a directory");
  checkReplaceable(outPath);
  std::string t = tempTemplate(outPath);
  std::vector<char> buf(t.begin(), t.end());
  buf.push_back('\0');
  int fd = ::mkstemp(buf.data());
  if (fd < 0) fail(outPath, std::strerror(errno));
  tmp = buf.data();
  return fd;
}

}  // namespace

void checkWritable(const std::string& outPath) {
  std::string tmp;
  ::close(createTemp(outPath, tmp));
  ::unlink(tmp.c_str());
}

void writeAtomically(const std::string& outPath, const std::function<void(std::ostream&)>& write) {
  std::string tmp;
  int fd = createTemp(outPath, tmp);
  TempFileGuard guard(tmp);
  // mkstemp creates the file 0600; give the result the usual 0666 & ~umask, as any
  // file the user writes (Blender on another account must be able to read it).
  mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  ::close(fd);

  std::string error;
  try {
    std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
    if (!os) {
      error = std::strerror(errno);
    } else {
      errno = 0;
      write(os);
      os.flush();
      int err = errno;
      if (!os) error = std::string("write failed (") + (err ? std::strerror(err) : "I/O error") + ")";
      os.close();
      if (error.empty() && os.fail()) error = "write failed (closing the file)";
    }
  } catch (const std::exception& e) {
    error = e.what();
  }
  if (error.empty()) {
    // On disk before the rename, so a crash cannot leave a renamed, empty file.
    int rfd = ::open(tmp.c_str(), O_RDONLY);
    if (rfd < 0 || ::fsync(rfd) != 0) error = std::string("sync failed (") + std::strerror(errno) + ")";
    if (rfd >= 0) ::close(rfd);
  }
  if (!error.empty()) {
    ::unlink(tmp.c_str());
    fail(outPath, error);
  }
  if (std::rename(tmp.c_str(), outPath.c_str()) != 0) {
    int err = errno;
    ::unlink(tmp.c_str());
    fail(outPath, std::strerror(err));
  }
}

}  // namespace fileio
