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

// Bytes of one value of a tree type "Tree_<value>_5_4_3[_HalfFloat]"; 0 when unknown.
size_t valueBytes(const std::string& treeType) {
  static const struct { const char* name; size_t bytes; } kTypes[] = {
      {"float", 4}, {"double", 8}, {"int32", 4}, {"int64", 8}, {"bool", 1}, {"mask", 1},
      {"vec3s", 12}, {"vec3d", 24}, {"vec3i", 12}, {"ptdataidx32", 4}, {"ptdataidx64", 8},
      {"int8", 1}, {"int16", 2}, {"uint32", 4}, {"string", 0}};
  if (treeType.rfind("Tree_", 0) != 0) return 0;
  size_t end = treeType.find('_', 5);
  std::string v = treeType.substr(5, end == std::string::npos ? std::string::npos : end - 5);
  for (const auto& t : kTypes)
    if (v == t.name) return t.bytes;
  return 0;
}

// A grid's head, at gridPos (format 223 and later): its compression flags, its metadata,
// its transform, and the root node's tile and child counts, all before its data at
// blockPos. A corrupt length here makes OpenVDB read gigabytes into a string, and a
// corrupt count makes it loop for seconds reading past the end of the file.
void checkGridHead(Reader& r, const std::string& grid, const std::string& type,
                   bool instance, uint64_t gridPos, uint64_t blockPos) {
  r.seek(gridPos);
  auto within = [&](const char* what) {
    if (r.pos() > blockPos) r.fail("grid '" + grid + "': its " + what + " runs into its data");
  };
  r.get<uint32_t>("a grid's compression flags");
  int32_t count = r.get<int32_t>("a grid's metadata");
  if (count < 0 || count > 100000)
    r.fail("grid '" + grid + "': implausible metadata count " + std::to_string(count));
  for (int32_t i = 0; i < count; ++i) {
    r.string("grid metadata name");
    r.string("grid metadata type name");
    uint32_t n = r.get<uint32_t>("grid metadata");
    r.skip(n, "grid metadata");
    within("metadata");
  }
  std::string map = r.string("transform type");
  within("transform");
  // The bytes each map type writes (openvdb/math/Maps.h); the frustum map nests another
  // map and is not walked further.
  static const struct { const char* name; uint64_t bytes; } kMaps[] = {
      {"AffineMap", 128}, {"UnitaryMap", 128}, {"ScaleMap", 120}, {"UniformScaleMap", 120},
      {"TranslationMap", 24}, {"ScaleTranslateMap", 144}, {"UniformScaleTranslateMap", 144},
      {"NonlinearFrustumMap", 0}};
  uint64_t mapBytes = 0;
  bool known = false;
  for (const auto& m : kMaps)
    if (map == m.name) known = true, mapBytes = m.bytes;
  if (!known) {
    if (map.size() > 40) map = map.substr(0, 40) + "...";
    r.fail("grid '" + grid + "': unknown transform type '" + map + "'");
  }
  size_t vb = valueBytes(type);
  if (instance || mapBytes == 0 || vb == 0) return;
  r.skip(mapBytes, "a grid's transform");
  r.get<int32_t>("a grid's buffer count");
  r.skip(vb, "a grid's background value");
  uint32_t tiles = r.get<uint32_t>("the root node"), children = r.get<uint32_t>("the root node");
  within("root node");
  // each tile: origin, value, active flag; each child: origin and at least its two masks
  uint64_t need = uint64_t(tiles) * (12 + vb + 1) + uint64_t(children) * (12 + 2 * 4096);
  if (need > blockPos - r.pos())
    r.fail("grid '" + grid + "': its root node declares " + std::to_string(tiles) + " tiles and " +
           std::to_string(children) + " children, more than its " +
           std::to_string(blockPos - r.pos()) + " bytes of topology can hold");
}

}  // namespace

void checkVdbFile(const std::string& path) {
  Reader r(path);
  if (r.size() < 8) r.fail("shorter than the header");
  const int64_t kMagic = 0x56444220;
  const int64_t kNanoVdbMagic = 0x304244566f6e614eLL;  // "NanoVDB0": a .nvdb (nanovdb_write.h)
  const int64_t magic = r.get<int64_t>("the header");
  if (magic == kNanoVdbMagic)
    r.fail("it is a NanoVDB file; fieldvol writes .nvdb but reads only .vdb");
  if (magic != kMagic) r.fail("no VDB magic number");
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
    std::string type = r.string("grid type name");
    std::string parent = r.string("instance parent name");
    int64_t gridPos = r.get<int64_t>("a grid descriptor");
    int64_t blockPos = r.get<int64_t>("a grid descriptor");
    int64_t endPos = r.get<int64_t>("a grid descriptor");
    const int64_t size = static_cast<int64_t>(r.size());
    if (!(gridPos > 0 && gridPos <= blockPos && blockPos <= endPos))
      r.fail("grid '" + name + "' has inconsistent offsets");
    if (endPos > size)
      r.fail("grid '" + name + "' ends at byte " + std::to_string(endPos) + " but the file has " +
             std::to_string(size) + " bytes: truncated");
    if (version >= 223) checkGridHead(r, name, type, !parent.empty(), uint64_t(gridPos), uint64_t(blockPos));
    r.seek(static_cast<uint64_t>(endPos));  // the next descriptor follows this grid
  }
}

}  // namespace fileio
