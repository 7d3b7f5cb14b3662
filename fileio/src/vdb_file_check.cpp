// The structural check of a .vdb file before OpenVDB reads it (vdb_file_check.h).
#include "fileio/vdb_file_check.h"

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace fileio {

namespace {

class Reader {
 public:
  Reader(const std::string& path) : path_(path), in_(path, std::ios::binary) {
    if (!in_) throw std::runtime_error("cannot read '" + path + "': " + std::strerror(errno));
    in_.seekg(0, std::ios::end);
    size_ = static_cast<uint64_t>(in_.tellg());
    in_.seekg(0);
  }
  uint64_t size() const { return size_; }
  uint64_t pos() { return static_cast<uint64_t>(in_.tellg()); }
  [[noreturn]] void fail(const std::string& what) {
    throw std::runtime_error("'" + path_ + "': not a valid OpenVDB file (" + what + ")");
  }
  template <class T> T get(const char* what) {
    T v;
    if (pos() + sizeof(T) > size_) fail(std::string("truncated in ") + what);
    in_.read(reinterpret_cast<char*>(&v), sizeof(T));
    return v;
  }
  void skip(uint64_t n, const char* what) {
    if (n > size_ - pos()) fail(std::string("truncated in ") + what);
    in_.seekg(static_cast<std::streamoff>(n), std::ios::cur);
  }
  std::string string(const char* what) {
    uint32_t n = get<uint32_t>(what);
    if (n > (1u << 20) || n > size_ - pos())
      fail(std::string("a ") + what + " of " + std::to_string(n) + " bytes runs past the end");
    std::string s(n, '\0');
    in_.read(&s[0], n);
    return s;
  }
  void seek(uint64_t p) { in_.seekg(static_cast<std::streamoff>(p)); }

 private:
  std::string path_;
  std::ifstream in_;
  uint64_t size_ = 0;
};

}  // namespace

void checkVdbFile(const std::string& path) {
  Reader r(path);
  if (r.size() < 8) r.fail("shorter than the header");
  const int64_t kMagic = 0x56444220;
  if (r.get<int64_t>("the header") != kMagic) r.fail("no VDB magic number");
  uint32_t version = r.get<uint32_t>("the header");
  // Only the layout of current files (format 222 and later, every OpenVDB since 3.0)
  // is walked; older ones go to OpenVDB unchecked.
  if (version < 222) return;
  r.skip(8, "the header");  // library major, minor
  char hasOffsets = r.get<char>("the header");
  r.skip(36, "the header");  // UUID as ASCII
  int32_t metaCount = r.get<int32_t>("the file metadata");
  if (metaCount < 0 || metaCount > 100000) r.fail("implausible metadata count");
  for (int32_t i = 0; i < metaCount; ++i) {
    r.string("metadata name");
    r.string("metadata type name");
    uint32_t n = r.get<uint32_t>("metadata");
    r.skip(n, "metadata");
  }
  int32_t grids = r.get<int32_t>("the grid count");
  if (grids < 0 || grids > 100000) r.fail("implausible grid count " + std::to_string(grids));
  if (!hasOffsets) return;  // a stream without offsets: nothing more to walk cheaply
  for (int32_t g = 0; g < grids; ++g) {
    std::string name = r.string("grid name");
    r.string("grid type name");
    r.string("instance parent name");
    int64_t gridPos = r.get<int64_t>("a grid descriptor");
    int64_t blockPos = r.get<int64_t>("a grid descriptor");
    int64_t endPos = r.get<int64_t>("a grid descriptor");
    const int64_t size = static_cast<int64_t>(r.size());
    if (!(gridPos > 0 && gridPos <= blockPos && blockPos <= endPos))
      r.fail("grid '" + name + "' has inconsistent offsets");
    if (endPos > size)
      r.fail("grid '" + name + "' ends at byte " + std::to_string(endPos) + " but the file has " +
             std::to_string(size) + " bytes: truncated");
    r.seek(static_cast<uint64_t>(endPos));
  }
}

}  // namespace fileio
