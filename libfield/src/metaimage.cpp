// MetaImage (ITK's .mha / .mhd) reader: `Key = Value` header lines up to
// ElementDataFile; the data LOCAL (after that line), in one external file (.raw,
// .zraw), or a LIST of files (one per slice or chunk). NDims 3 (or 2: one slice),
// DimSize, ElementType MET_CHAR ... MET_DOUBLE, one channel, byte order
// (BinaryDataByteOrderMSB / ElementByteOrderMSB), binary or ascii (BinaryData),
// CompressedData (zlib) with or without CompressedDataSize, HeaderSize (-1: the data
// are the file's last bytes), ElementSpacing (else ElementSize), Offset / Position /
// Origin, TransformMatrix / Rotation / Orientation. The matrix's row k is the direction
// of index axis k, as ITK reads it, in LPS (the world frame: no conversion);
// AnatomicalOrientation is recorded, not applied (the matrix defines the geometry).
#include "field/volume_file.h"

#include "volume_bytes.h"

#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

namespace field {

namespace {

namespace fs = std::filesystem;
using namespace volumeio;

std::string metTypeOf(const std::string& t) {
  static const std::map<std::string, std::string> types = {
      {"MET_CHAR", "int8"},     {"MET_UCHAR", "uint8"},       {"MET_SHORT", "int16"},
      {"MET_USHORT", "uint16"}, {"MET_INT", "int32"},         {"MET_UINT", "uint32"},
      {"MET_LONG", "int32"},    {"MET_ULONG", "uint32"},      {"MET_LONG_LONG", "int64"},
      {"MET_ULONG_LONG", "uint64"}, {"MET_FLOAT", "float"},   {"MET_DOUBLE", "double"}};
  auto it = types.find(t);
  return it == types.end() ? std::string() : it->second;
}

bool parseBool(const std::string& path, const std::string& key, const std::string& v) {
  const std::string l = lower(v);
  if (l == "true" || l == "1" || l == "yes") return true;
  if (l == "false" || l == "0" || l == "no") return false;
  fail(path, "'" + key + "': expected True or False, found '" + v + "'");
}

// A whole number (a size, a count) from header text.
long long parseWhole(const std::string& path, const std::string& key, const std::string& text) {
  double v = parseNumbers(path, key, text, 1)[0];
  if (std::floor(v) != v || std::fabs(v) > 9e15)
    fail(path, "'" + key + "': expected a whole number, found '" + trim(text) + "'");
  return (long long)v;
}

struct Header {
  std::map<std::string, std::pair<std::string, std::string>> fields;  // lower key -> (key, value)
  size_t dataStart = 0;                                                // after ElementDataFile
  const std::string* get(const std::string& key) const {
    auto it = fields.find(lower(key));
    return it == fields.end() ? nullptr : &it->second.second;
  }
  const std::string* first(std::initializer_list<const char*> keys, std::string* which) const {
    for (const char* k : keys)
      if (const std::string* v = get(k)) {
        if (which) *which = k;
        return v;
      }
    return nullptr;
  }
};

Header parseHeader(const std::string& path, const std::string& bytes) {
  Header h;
  size_t pos = 0;
  int lineNo = 0;
  while (pos < bytes.size()) {
    size_t eol = bytes.find('\n', pos);
    std::string line = bytes.substr(pos, eol == std::string::npos ? std::string::npos : eol - pos);
    pos = eol == std::string::npos ? bytes.size() : eol + 1;
    ++lineNo;
    if (line.size() > 4096) fail(path, "header line " + std::to_string(lineNo) + " is too long (not a MetaImage header?)");
    std::string t = trim(line);
    if (t.empty()) continue;
    size_t eq = t.find('=');
    if (eq == std::string::npos)
      fail(path, "header line " + std::to_string(lineNo) + ": expected 'Key = Value', found '" + t + "'");
    std::string key = trim(t.substr(0, eq)), value = trim(t.substr(eq + 1));
    h.fields[lower(key)] = {key, value};
    if (lower(key) == "elementdatafile") {
      h.dataStart = pos;
      return h;
    }
  }
  fail(path, "the header has no 'ElementDataFile' line (not a MetaImage file?)");
}

}  // namespace

VolumeData readMetaImage(const std::string& path) {
  const std::string bytes = readAll(path);
  const Header h = parseHeader(path, bytes);
  auto need = [&](const char* key) -> const std::string& {
    const std::string* v = h.get(key);
    if (!v) fail(path, std::string("the header has no '") + key + "' field");
    return *v;
  };
  if (const std::string* o = h.get("ObjectType"); o && lower(*o) != "image")
    fail(path, "ObjectType '" + *o + "': only images are volumes");
  const long long nd = parseWhole(path, "NDims", need("NDims"));
  if (nd != 3 && nd != 2)
    fail(path, "NDims " + std::to_string(nd) + ": only 3D volumes (or one 2D slice) are supported");
  const size_t n = size_t(nd);
  std::vector<double> ds = parseNumbers(path, "DimSize", need("DimSize"), n);
  std::array<long long, 3> dl{1, 1, 1};
  for (size_t k = 0; k < n; ++k) {
    if (std::floor(ds[k]) != ds[k]) fail(path, "'DimSize': expected whole numbers, found '" + need("DimSize") + "'");
    dl[k] = ds[k] > 9e15 ? (1LL << 62) : (long long)ds[k];
  }
  const size_t count = sampleCount(path, dl);
  VolumeData out;
  out.path = path;
  for (int k = 0; k < 3; ++k) out.geometry.dims[k] = int(dl[k]);
  const std::string metType = need("ElementType");
  out.sampleType = metTypeOf(metType);
  if (out.sampleType.empty())
    fail(path, "unsupported ElementType '" + metType +
                   "' (expected MET_CHAR, MET_UCHAR, MET_SHORT, MET_USHORT, MET_INT, MET_UINT, "
                   "MET_LONG, MET_ULONG, MET_LONG_LONG, MET_ULONG_LONG, MET_FLOAT or MET_DOUBLE)");
  if (const std::string* c = h.get("ElementNumberOfChannels")) {
    long long ch = parseWhole(path, "ElementNumberOfChannels", *c);
    if (ch != 1)
      fail(path, "ElementNumberOfChannels " + std::to_string(ch) +
                     ": only scalar volumes (one channel) are supported");
  }
  // Geometry.
  std::vector<double> spacing(n, 1.0), origin(n, 0.0), m(n * n, 0.0);
  for (size_t k = 0; k < n; ++k) m[k * n + k] = 1;
  std::string key;
  if (const std::string* v = h.first({"ElementSpacing", "ElementSize"}, &key))
    spacing = parseNumbers(path, key, *v, n);
  for (double s : spacing)
    if (s == 0) fail(path, "'" + key + "' must be non-zero");
  if (const std::string* v = h.first({"Offset", "Position", "Origin"}, &key))
    origin = parseNumbers(path, key, *v, n);
  if (const std::string* v = h.first({"TransformMatrix", "Rotation", "Orientation"}, &key))
    m = parseNumbers(path, key, *v, n * n);
  auto& g = out.geometry;
  g.origin = {0, 0, 0};
  for (size_t k = 0; k < n; ++k) {
    g.origin[k] = origin[k];
    g.axis[k] = {0, 0, 0};
    for (size_t c = 0; c < n; ++c) g.axis[k][c] = spacing[k] * m[k * n + c];
  }
  if (n == 2) {  // one slice: the third axis along the slice normal, unit length
    const auto &a = g.axis[0], &b = g.axis[1];
    std::array<double, 3> c{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    double len = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    if (len > 0) g.axis[2] = {c[0] / len, c[1] / len, c[2] / len};
  }
  checkAxes(path, g, key.empty() ? "the geometry" : "'" + key + "'");
  if (const std::string* v = h.get("AnatomicalOrientation")) out.orientation = *v;
  // Encoding.
  bool big = false;
  if (const std::string* v = h.first({"BinaryDataByteOrderMSB", "ElementByteOrderMSB"}, &key))
    big = parseBool(path, key, *v);
  const bool binary = h.get("BinaryData") ? parseBool(path, "BinaryData", *h.get("BinaryData")) : true;
  const bool compressed = h.get("CompressedData") ? parseBool(path, "CompressedData", *h.get("CompressedData")) : false;
  long long compressedSize = -1;
  if (const std::string* v = h.get("CompressedDataSize")) {
    compressedSize = parseWhole(path, "CompressedDataSize", *v);
    if (compressedSize < 0) fail(path, "'CompressedDataSize' must not be negative");
  }
  long long headerSize = 0;
  if (const std::string* v = h.get("HeaderSize")) {
    headerSize = parseWhole(path, "HeaderSize", *v);
    if (headerSize < -1) fail(path, "'HeaderSize' must be -1 (data at the end) or a byte count");
  }
  // The data bytes.
  const std::string& df = need("ElementDataFile");
  std::string data;
  std::string dataPath = path;
  const fs::path dir = fs::path(path).parent_path();
  auto resolve = [&](const std::string& name) {
    fs::path p(name);
    return (p.is_absolute() ? p : dir / p).string();
  };
  if (lower(df) == "local") {
    data = bytes.substr(h.dataStart);
  } else if (lower(df).rfind("list", 0) == 0) {
    // One file name per line after the header; their contents follow one another.
    std::istringstream names(bytes.substr(h.dataStart));
    std::string line;
    size_t files = 0;
    while (std::getline(names, line)) {
      std::string name = trim(line);
      if (name.empty()) continue;
      const std::string p = resolve(name);
      data += readAll(p);
      ++files;
      if (data.size() > count * typeSize(out.sampleType) + 1)
        fail(p, "the LIST of " + path + " holds more data than " + dims3(g.dims) + " " + out.sampleType);
    }
    if (files == 0) fail(path, "'ElementDataFile = LIST' names no files");
    if (compressed) fail(path, "compressed LIST data are not supported");
    dataPath = path + " (LIST)";
  } else {
    if (df.find('%') != std::string::npos)
      fail(path, "ElementDataFile patterns ('" + df + "') are not supported; use LIST or one file");
    dataPath = resolve(df);
    data = readAll(dataPath);
  }
  const size_t needBytes = count * typeSize(out.sampleType);
  const std::string what = " (" + dims3(g.dims) + " " + out.sampleType + ")";
  if (headerSize == -1 && !compressed) {
    if (data.size() < needBytes)
      fail(dataPath, std::to_string(data.size()) + " bytes of data, expected " + std::to_string(needBytes) + what);
    data.erase(0, data.size() - needBytes);
  } else if (headerSize > 0) {
    if (size_t(headerSize) > data.size()) fail(dataPath, "'HeaderSize' " + std::to_string(headerSize) + " runs past the end of the data");
    data.erase(0, size_t(headerSize));
  }
  if (!binary) {
    std::istringstream ss(data);
    out.values.reserve(std::min(count, data.size() / 2 + 1));
    std::string word;
    while (out.values.size() < count && ss >> word) {
      double v;
      if (!parseFinite(word, v)) fail(dataPath, "'" + word + "' is not a finite number (ascii data)");
      out.values.push_back(float(v));
    }
    if (out.values.size() != count)
      fail(dataPath, std::to_string(out.values.size()) + " ascii samples, expected " + std::to_string(count) + what);
    return out;
  }
  if (compressed) {
    size_t avail = data.size();
    if (compressedSize >= 0) {
      if (size_t(compressedSize) > avail)
        fail(dataPath, "truncated compressed data: " + std::to_string(avail) + " bytes, 'CompressedDataSize' says " +
                           std::to_string(compressedSize));
      avail = size_t(compressedSize);
    }
    data = inflateExactly(dataPath, reinterpret_cast<const unsigned char*>(data.data()), avail, needBytes, what);
  }
  if (data.size() != needBytes)
    fail(dataPath, std::to_string(data.size()) + " bytes of data, expected " + std::to_string(needBytes) + what);
  out.values = decodeSamples(dataPath, reinterpret_cast<const unsigned char*>(data.data()), count,
                             out.sampleType, big);
  return out;
}

}  // namespace field
