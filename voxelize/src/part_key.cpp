// The key of a voxelisation in parts (part_key.h).
#include "part_key.h"

#include <sys/stat.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

namespace voxel {

namespace {

struct Fnv {
  uint64_t h = 0xcbf29ce484222325ULL;
  void add(const std::string& s) {
    for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ULL;
    h = (h ^ 0xff) * 0x100000001b3ULL;  // a separator: "ab","c" != "a","bc"
  }
  void add(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    add(std::string(buf));
  }
};

std::string fileText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

std::string partKey(const field::Scene& scene, const Options& o) {
  Fnv f;
  f.add(scene.path);
  for (const std::string& file : scene.files) {
    f.add(file);
    f.add(fileText(file));
  }
  for (const std::string& data : scene.dataFiles) {
    struct stat st {};
    f.add(data);
    f.add(::stat(data.c_str(), &st) == 0 ? double(st.st_size) : -1.0);
  }
  for (const auto& [name, value] : scene.params) {
    f.add(name);
    f.add(value);
  }
  f.add(o.voxelSize > 0 ? o.voxelSize : -double(o.resolution));
  f.add(o.hasBounds ? 1.0 : 0.0);
  for (int d = 0; d < 3; ++d) f.add(o.boundsMin[d]), f.add(o.boundsMax[d]);
  for (const std::string& field : o.fields) f.add(field);
  for (const std::string& field : o.storedFields) f.add("stored " + field);
  f.add(o.half ? 1.0 : 0.0);
  f.add(o.sceneAxes ? 1.0 : 0.0);
  f.add(o.tileTolerance);
  f.add(o.allowNonFinite ? 1.0 : 0.0);
  f.add(double(o.partCount));
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", (unsigned long long)f.h);
  return buf;
}

}  // namespace voxel
