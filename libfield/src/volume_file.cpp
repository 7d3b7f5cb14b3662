#include "field/volume_file.h"

#include "volume_bytes.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

namespace field {

namespace {

namespace fs = std::filesystem;
using namespace volumeio;

// "(1,0,0) (0,1,0) (0,0,1)" -> vectors; "none" entries are rejected for 3D volumes.
std::vector<std::array<double, 3>> parseVectors(const std::string& path, const std::string& key,
                                                const std::string& v) {
  std::vector<std::array<double, 3>> out;
  size_t i = 0;
  while (i < v.size()) {
    while (i < v.size() && std::isspace(static_cast<unsigned char>(v[i]))) ++i;
    if (i >= v.size()) break;
    if (v.compare(i, 4, "none") == 0) {  // a non-spatial axis (dropped by the caller)
      out.push_back({NAN, NAN, NAN});
      i += 4;
      continue;
    }
    if (v[i] != '(') fail(path, "'" + key + "': expected '(x,y,z)', found '" + v.substr(i) + "'");
    size_t close = v.find(')', i);
    if (close == std::string::npos) fail(path, "'" + key + "': missing ')'");
    std::string inner = v.substr(i + 1, close - i - 1);
    std::replace(inner.begin(), inner.end(), ',', ' ');
    std::istringstream ss(inner);
    std::array<double, 3> a{};
    if (!(ss >> a[0] >> a[1] >> a[2])) fail(path, "'" + key + "': expected three numbers in '(" + v.substr(i + 1, close - i - 1) + ")'");
    for (double c : a)
      if (!std::isfinite(c)) fail(path, "'" + key + "': non-finite component");
    out.push_back(a);
    i = close + 1;
  }
  return out;
}

}  // namespace

std::string canonicalSampleType(const std::string& type) {
  static const std::map<std::string, std::string> names = {
      {"signed char", "int8"}, {"int8", "int8"}, {"int8_t", "int8"},
      {"uchar", "uint8"}, {"unsigned char", "uint8"}, {"uint8", "uint8"}, {"uint8_t", "uint8"},
      {"short", "int16"}, {"short int", "int16"}, {"signed short", "int16"},
      {"signed short int", "int16"}, {"int16", "int16"}, {"int16_t", "int16"},
      {"ushort", "uint16"}, {"unsigned short", "uint16"}, {"unsigned short int", "uint16"},
      {"uint16", "uint16"}, {"uint16_t", "uint16"},
      {"int", "int32"}, {"signed int", "int32"}, {"int32", "int32"}, {"int32_t", "int32"},
      {"uint", "uint32"}, {"unsigned int", "uint32"}, {"uint32", "uint32"}, {"uint32_t", "uint32"},
      {"long long", "int64"}, {"long long int", "int64"}, {"signed long long", "int64"},
      {"signed long long int", "int64"}, {"longlong", "int64"}, {"int64", "int64"}, {"int64_t", "int64"},
      {"unsigned long long", "uint64"}, {"unsigned long long int", "uint64"}, {"ulonglong", "uint64"},
      {"uint64", "uint64"}, {"uint64_t", "uint64"},
      {"float", "float"}, {"float32", "float"}, {"double", "double"}, {"float64", "double"}};
  auto it = names.find(lower(trim(type)));
  return it == names.end() ? std::string() : it->second;
}

bool isNrrdPath(const std::string& path) {
  std::string ext = lower(fs::path(path).extension().string());
  return ext == ".nrrd" || ext == ".nhdr";
}

VolumeData readNrrd(const std::string& path) {
  const std::string bytes = readAll(path);
  if (bytes.compare(0, 4, "NRRD") != 0)
    fail(path, "not a NRRD file (expected the magic 'NRRD000x' on the first line)");
  // Header: lines up to the first empty line (or the end, for a detached .nhdr).
  std::map<std::string, std::string> fields;
  size_t pos = bytes.find('\n');
  if (pos == std::string::npos) fail(path, "truncated header");
  ++pos;
  size_t dataStart = std::string::npos;
  int lineNo = 1;
  while (pos < bytes.size()) {
    size_t eol = bytes.find('\n', pos);
    std::string line = bytes.substr(pos, eol == std::string::npos ? std::string::npos : eol - pos);
    ++lineNo;
    pos = eol == std::string::npos ? bytes.size() : eol + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) {
      dataStart = pos;
      break;
    }
    if (line[0] == '#') continue;
    size_t colon = line.find(':');
    if (colon == std::string::npos)
      fail(path, "header line " + std::to_string(lineNo) + ": expected 'field: value', found '" + line + "'");
    if (colon + 1 < line.size() && line[colon + 1] == '=') continue;  // key:=value pairs
    std::string key = lower(trim(line.substr(0, colon)));
    fields[key] = trim(line.substr(colon + 1));
  }
  auto need = [&](const char* key) -> const std::string& {
    auto it = fields.find(key);
    if (it == fields.end()) fail(path, std::string("the header has no '") + key + "' field");
    return it->second;
  };
  VolumeData out;
  out.path = path;
  std::string type = canonicalSampleType(need("type"));
  if (type.empty())
    fail(path, "unsupported sample type '" + need("type") +
                   "' (expected " + supportedTypesText() + ")");
  out.sampleType = type;
  int dim = std::atoi(need("dimension").c_str());
  std::vector<long> sizes;
  {
    std::istringstream ss(need("sizes"));
    long v;
    while (ss >> v) sizes.push_back(v);
  }
  if (int(sizes.size()) != dim) fail(path, "'sizes' has " + std::to_string(sizes.size()) + " entries for dimension " + std::to_string(dim));
  // A leading axis of size 1 (a scalar 'kind') is allowed.
  if (dim == 4 && sizes[0] == 1) sizes.erase(sizes.begin());
  else if (dim != 3)
    fail(path, "dimension " + std::to_string(dim) + ": only 3D scalar volumes are supported");
  const size_t count = sampleCount(path, {sizes[0], sizes[1], sizes[2]});
  for (int k = 0; k < 3; ++k) out.geometry.dims[k] = int(sizes[k]);
  // Geometry: space directions (+ space origin), else spacings.
  if (fields.count("space directions")) {
    auto v = parseVectors(path, "space directions", fields["space directions"]);
    if (v.size() == 4 && std::isnan(v[0][0])) v.erase(v.begin());  // the scalar axis
    for (const auto& a : v)
      if (std::isnan(a[0])) fail(path, "'space directions' has a 'none' spatial axis");
    if (v.size() != 3) fail(path, "'space directions' needs 3 vectors, found " + std::to_string(v.size()));
    for (int k = 0; k < 3; ++k) out.geometry.axis[k] = v[k];
    if (fields.count("space origin")) {
      auto o = parseVectors(path, "space origin", fields["space origin"]);
      if (o.size() != 1) fail(path, "'space origin' needs one vector");
      out.geometry.origin = o[0];
    }
  } else if (fields.count("spacings")) {
    std::istringstream ss(fields["spacings"]);
    double s[3];
    if (!(ss >> s[0] >> s[1] >> s[2])) fail(path, "'spacings' needs 3 numbers");
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(s[k]) || s[k] == 0) fail(path, "'spacings' must be finite and non-zero");
      out.geometry.axis[k] = {0, 0, 0};
      out.geometry.axis[k][k] = s[k];
    }
  }
  // The world frame is LPS: RAS and LAS sources are converted (docs/scene-language.md).
  if (fields.count("space")) {
    out.orientation = fields["space"];
    const std::string sp = lower(fields["space"]);
    if (sp == "right-anterior-superior" || sp == "ras" || sp == "right-anterior-superior-time" || sp == "rast")
      toLps(out.geometry, Frame::RAS);
    else if (sp == "left-anterior-superior" || sp == "las" || sp == "left-anterior-superior-time" || sp == "last")
      toLps(out.geometry, Frame::LAS);
  }
  std::string encoding = lower(fields.count("encoding") ? fields["encoding"] : std::string("raw"));
  bool big = false;
  const bool text = encoding == "ascii" || encoding == "text" || encoding == "txt";
  if (typeSize(type) > 1 && !text) {
    std::string e = lower(need("endian"));
    if (e != "little" && e != "big") fail(path, "'endian' must be little or big, found '" + e + "'");
    big = e == "big";
  }
  // The data: attached after the blank line, or in a detached file.
  std::string data;
  std::string dataPath = path;
  std::string df = fields.count("data file") ? fields["data file"] : (fields.count("datafile") ? fields["datafile"] : "");
  if (!df.empty()) {
    if (df.rfind("LIST", 0) == 0 || df.find('%') != std::string::npos || df.find(' ') != std::string::npos)
      fail(path, "multi-file 'data file' lists are not supported (found '" + df + "')");
    fs::path p = fs::path(df).is_absolute() ? fs::path(df) : fs::path(path).parent_path() / df;
    dataPath = p.string();
    data = readAll(dataPath);
  } else {
    if (dataStart == std::string::npos) fail(path, "no data after the header (and no 'data file' field)");
    data = bytes.substr(dataStart);
  }
  long lineSkip = fields.count("line skip") ? std::atol(fields["line skip"].c_str()) : 0;
  for (long i = 0; i < lineSkip; ++i) {
    size_t nl = data.find('\n');
    if (nl == std::string::npos) fail(dataPath, "'line skip' runs past the end of the data");
    data.erase(0, nl + 1);
  }
  long byteSkip = fields.count("byte skip") ? std::atol(fields["byte skip"].c_str()) : 0;
  const size_t need_ = count * typeSize(type);
  const std::string what = " (" + dims3(out.geometry.dims) + " " + type + ")";
  if (encoding == "raw") {
    if (byteSkip == -1) {
      if (data.size() < need_) fail(dataPath, std::to_string(data.size()) + " bytes of data, expected " + std::to_string(need_) + what);
      data.erase(0, data.size() - need_);
    } else if (byteSkip > 0) {
      if (size_t(byteSkip) > data.size()) fail(dataPath, "'byte skip' runs past the end of the data");
      data.erase(0, size_t(byteSkip));
    }
  } else if (encoding == "gzip" || encoding == "gz") {
    const size_t skip = byteSkip > 0 ? size_t(byteSkip) : 0;
    data = inflateExactly(dataPath, reinterpret_cast<const unsigned char*>(data.data()), data.size(),
                          need_ + skip, what, "gzip");
    data.erase(0, skip);
  } else if (encoding == "ascii" || encoding == "text" || encoding == "txt") {
    std::istringstream ss(data);
    out.values.reserve(std::min(count, data.size() / 2 + 1));  // a sample takes 2+ characters
    double v;
    while (out.values.size() < count && ss >> v) {
      if (!std::isfinite(v)) fail(dataPath, "non-finite sample in ascii data");
      out.values.push_back(float(v));
    }
    if (out.values.size() != count)
      fail(dataPath, std::to_string(out.values.size()) + " ascii samples, expected " + std::to_string(count) + what);
    return out;
  } else {
    fail(path, "unsupported encoding '" + encoding + "' (expected raw, gzip or ascii)");
  }
  if (data.size() != need_)
    fail(dataPath, std::to_string(data.size()) + " bytes of data, expected " + std::to_string(need_) + what);
  out.values = decodeSamples(dataPath, reinterpret_cast<const unsigned char*>(data.data()), count, type, big);
  return out;
}

VolumeData readRaw(const std::string& path, const RawLayout& layout) {
  std::string type = canonicalSampleType(layout.type);
  if (type.empty())
    fail(path, "unsupported sample type '" + layout.type +
                   "' (expected " + supportedTypesText() + ")");
  for (int k = 0; k < 3; ++k) {
    if (layout.dims[k] <= 0 || layout.dims[k] > (1 << 20))
      fail(path, "raw dimensions must be positive, got " + dims3(layout.dims));
    if (!std::isfinite(layout.spacing[k]) || layout.spacing[k] == 0)
      fail(path, "raw spacing must be finite and non-zero");
  }
  std::string data = readAll(path);
  const size_t count = size_t(layout.dims[0]) * layout.dims[1] * layout.dims[2];
  const size_t need = count * typeSize(type) + layout.headerBytes;
  if (data.size() != need)
    fail(path, std::to_string(data.size()) + " bytes, expected " + std::to_string(need) + " (" +
                   dims3(layout.dims) + " " + type +
                   (layout.headerBytes ? " after a " + std::to_string(layout.headerBytes) + "-byte header" : std::string()) + ")");
  VolumeData out;
  out.path = path;
  out.sampleType = type;
  out.geometry.dims = layout.dims;
  out.geometry.origin = layout.origin;
  for (int k = 0; k < 3; ++k) {
    out.geometry.axis[k] = {0, 0, 0};
    out.geometry.axis[k][k] = layout.spacing[k];
  }
  out.values = decodeSamples(path, reinterpret_cast<const unsigned char*>(data.data()) + layout.headerBytes,
                      count, type, layout.bigEndian);
  return out;
}

}  // namespace field
