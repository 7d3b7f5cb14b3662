#include "field/volume_file.h"

#include <zlib.h>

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

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw VolumeFileError(path + ": " + what);
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string& s) {
  size_t a = s.find_first_not_of(" \t\r\n"), b = s.find_last_not_of(" \t\r\n");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

size_t typeSize(const std::string& t) {
  if (t == "int8" || t == "uint8") return 1;
  if (t == "int16" || t == "uint16") return 2;
  if (t == "int32" || t == "uint32" || t == "float") return 4;
  if (t == "double") return 8;
  return 0;
}

bool hostBigEndian() {
  const uint16_t one = 1;
  unsigned char b;
  std::memcpy(&b, &one, 1);
  return b == 0;
}

template <class T> float load(const unsigned char* p, bool swap) {
  unsigned char tmp[sizeof(T)];
  std::memcpy(tmp, p, sizeof(T));
  if (swap) std::reverse(tmp, tmp + sizeof(T));
  T v;
  std::memcpy(&v, tmp, sizeof(T));
  return static_cast<float>(v);
}

std::vector<float> decode(const std::string& path, const unsigned char* p, size_t count,
                          const std::string& type, bool bigEndian) {
  std::vector<float> out(count);
  const bool swap = bigEndian != hostBigEndian();
  const size_t s = typeSize(type);
  for (size_t i = 0; i < count; ++i, p += s) {
    float v;
    if (type == "int8") v = float(static_cast<int8_t>(*p));
    else if (type == "uint8") v = float(*p);
    else if (type == "int16") v = load<int16_t>(p, swap);
    else if (type == "uint16") v = load<uint16_t>(p, swap);
    else if (type == "int32") v = load<int32_t>(p, swap);
    else if (type == "uint32") v = load<uint32_t>(p, swap);
    else if (type == "float") v = load<float>(p, swap);
    else v = load<double>(p, swap);
    if (!std::isfinite(v)) {
      std::ostringstream m;
      m << "non-finite sample (" << v << ") at index " << i;
      fail(path, m.str());
    }
    out[i] = v;
  }
  return out;
}

std::string readAll(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) fail(path, "no such file");
  // A FIFO would block and a device (/dev/zero) never end: regular files only.
  if (fs::is_directory(path, ec)) fail(path, "is a directory, expected a volume file");
  if (!fs::is_regular_file(path, ec))
    fail(path, "is not a regular file (a FIFO, a socket or a device node), expected a volume file");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) fail(path, "read error");
  return ss.str();
}

std::string gunzip(const std::string& path, const std::string& src) {
  z_stream zs{};
  if (inflateInit2(&zs, 15 + 32) != Z_OK) fail(path, "zlib initialisation failed");
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(src.data()));
  zs.avail_in = static_cast<uInt>(src.size());
  std::string out;
  char buf[1 << 16];
  int rc;
  do {
    zs.next_out = reinterpret_cast<Bytef*>(buf);
    zs.avail_out = sizeof buf;
    rc = inflate(&zs, Z_NO_FLUSH);
    if (rc != Z_OK && rc != Z_STREAM_END) {
      inflateEnd(&zs);
      fail(path, "corrupt gzip data (" + std::string(zs.msg ? zs.msg : "inflate failed") + ")");
    }
    out.append(buf, sizeof buf - zs.avail_out);
    if (rc == Z_OK && zs.avail_in == 0 && zs.avail_out != 0) {
      inflateEnd(&zs);
      fail(path, "truncated gzip data");
    }
  } while (rc != Z_STREAM_END);
  inflateEnd(&zs);
  return out;
}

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

std::string dims3(const std::array<int, 3>& d) {
  return std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]);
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
                   "' (expected int8, uint8, int16, uint16, int32, uint32, float or double)");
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
  for (int k = 0; k < 3; ++k) {
    if (sizes[k] <= 0 || sizes[k] > (1 << 20)) fail(path, "bad size " + std::to_string(sizes[k]));
    out.geometry.dims[k] = int(sizes[k]);
  }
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
  const size_t count = size_t(out.geometry.dims[0]) * out.geometry.dims[1] * out.geometry.dims[2];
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
    data = gunzip(dataPath, data);
    if (byteSkip > 0) data.erase(0, std::min(data.size(), size_t(byteSkip)));
  } else if (encoding == "ascii" || encoding == "text" || encoding == "txt") {
    std::istringstream ss(data);
    out.values.reserve(count);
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
  out.values = decode(dataPath, reinterpret_cast<const unsigned char*>(data.data()), count, type, big);
  return out;
}

VolumeData readRaw(const std::string& path, const RawLayout& layout) {
  std::string type = canonicalSampleType(layout.type);
  if (type.empty())
    fail(path, "unsupported sample type '" + layout.type +
                   "' (expected int8, uint8, int16, uint16, int32, uint32, float or double)");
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
  out.values = decode(path, reinterpret_cast<const unsigned char*>(data.data()) + layout.headerBytes,
                      count, type, layout.bigEndian);
  return out;
}

}  // namespace field
