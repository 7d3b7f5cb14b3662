// VTK XML ImageData (.vti) reader: <VTKFile type="ImageData"> with byte_order,
// header_type UInt32 | UInt64 and compressor vtkZLibDataCompressor (or none); one
// Piece; ImageData's WholeExtent (the Piece's Extent), Origin, Spacing and Direction
// (VTK >= 9, row-major: column k is index axis k's direction); the PointData array
// asked for by name, else the active one (PointData Scalars=), else the first. Formats
// ascii, binary (base64, a header block then the data, compressed or not) and appended
// (raw or base64 AppendedData, at the array's offset). Point (i, j, k) of the extent is
// at Origin + Direction (Spacing * (i, j, k)), taken as world coordinates as they are
// (VTK has no anatomical frame).
#include "field/volume_file.h"

#include "volume_bytes.h"
#include "xml_tokens.h"

#include <cmath>
#include <cstring>
#include <map>
#include <sstream>
#include <vector>

namespace field {

namespace {

using namespace volumeio;

std::string vtkType(const std::string& t) {
  static const std::map<std::string, std::string> types = {
      {"Int8", "int8"},     {"UInt8", "uint8"},     {"Int16", "int16"},   {"UInt16", "uint16"},
      {"Int32", "int32"},   {"UInt32", "uint32"},   {"Int64", "int64"},   {"UInt64", "uint64"},
      {"Float32", "float"}, {"Float64", "double"}, {"Char", "int8"},     {"UnsignedChar", "uint8"}};
  auto it = types.find(t);
  return it == types.end() ? std::string() : it->second;
}

int b64(unsigned char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  return -1;
}

// Base64 from s[pos, end) decoded quartet by quartet until `want` bytes (or the end),
// blanks skipped. Each quartet is decoded on its own, so VTK's two streams (the header
// block, then the data, each padded) and writers' one joint stream both decode.
std::string decodeBase64(const std::string& path, const std::string& s, size_t pos, size_t end,
                         size_t want) {
  std::string out;
  out.reserve(std::min(want, (end - pos) / 4 * 3 + 3));
  int q[4], nq = 0, pad = 0;
  for (size_t i = pos; i < end && out.size() < want; ++i) {
    unsigned char c = static_cast<unsigned char>(s[i]);
    if (c == ' ' || c == '\n' || c == '\r' || c == '\t') continue;
    if (c == '<') break;  // the end of the element: the data are short
    int v;
    if (c == '=') {
      if (nq < 2) fail(path, "bad base64 data (misplaced '=' at byte " + std::to_string(i) + ")");
      v = 0;
      ++pad;
    } else {
      v = b64(c);
      if (v < 0 || pad) fail(path, "bad base64 data (character '" + std::string(1, char(c)) + "' at byte " + std::to_string(i) + ")");
    }
    q[nq++] = v;
    if (nq == 4) {
      unsigned long w = (unsigned long)q[0] << 18 | (unsigned long)q[1] << 12 | (unsigned long)q[2] << 6 | q[3];
      out += char((w >> 16) & 0xff);
      if (pad < 2) out += char((w >> 8) & 0xff);
      if (pad < 1) out += char(w & 0xff);
      nq = 0;
      pad = 0;
    }
  }
  if (nq != 0) fail(path, "bad base64 data (its length is not a multiple of 4)");
  return out;
}

struct Array {
  std::string name, type, format;
  long long components = 1;
  long long offset = -1;
  size_t textBegin = 0, textEnd = 0;  // inline data
};

struct File {
  bool bigEndian = false;
  size_t headerWord = 4;
  bool zlib = false;
  std::array<long long, 6> extent{};
  bool haveExtent = false;
  std::array<double, 3> origin{0, 0, 0}, spacing{1, 1, 1};
  std::array<double, 9> direction{1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::vector<Array> pointArrays;
  std::string activeScalars;
  bool cellArrays = false;
  int pieces = 0;
  bool appended = false;
  bool appendedBase64 = false;
  size_t appendedStart = 0;  // the byte after '_'
};

std::array<long long, 6> parseExtent(const std::string& path, const std::string& key, const std::string& v) {
  std::vector<double> e = parseNumbers(path, key, v, 6);
  std::array<long long, 6> out{};
  for (int k = 0; k < 6; ++k) {
    if (std::floor(e[k]) != e[k] || std::fabs(e[k]) > 1e15)
      fail(path, "'" + key + "': expected 6 whole numbers, found '" + v + "'");
    out[k] = (long long)e[k];
  }
  for (int k = 0; k < 3; ++k)
    if (out[2 * k + 1] < out[2 * k])
      fail(path, "'" + key + "' is empty along axis " + std::to_string(k) + " ('" + v + "')");
  return out;
}

File parseStructure(const std::string& path, const std::string& s) {
  File f;
  xml::Tokenizer tok(s, path);
  std::vector<std::string> stack;
  Array* open = nullptr;  // the PointData DataArray being read
  bool sawFile = false;
  while (true) {
    xml::Token t = tok.next();
    if (t.kind == xml::Token::Eof) break;
    if (t.kind == xml::Token::Text) {
      if (open) {
        if (open->textEnd == 0) open->textBegin = t.begin;
        open->textEnd = t.end;
      }
      continue;
    }
    if (t.kind == xml::Token::End) {
      if (stack.empty() || stack.back() != t.name)
        fail(path, "XML: </" + t.name + "> does not close <" + (stack.empty() ? std::string() : stack.back()) +
                       "> at byte " + std::to_string(t.begin));
      stack.pop_back();
      if (t.name == "DataArray") open = nullptr;
      continue;
    }
    const std::string parent = stack.empty() ? std::string() : stack.back();
    if (stack.empty()) {
      if (t.name != "VTKFile") fail(path, "not a VTK XML file (the root element is <" + t.name + ">)");
      sawFile = true;
      const std::string* type = t.attr("type");
      if (!type || *type != "ImageData")
        fail(path, "VTK file of type '" + (type ? *type : std::string()) + "': only ImageData is a volume");
      if (const std::string* bo = t.attr("byte_order")) {
        if (*bo == "BigEndian") f.bigEndian = true;
        else if (*bo != "LittleEndian") fail(path, "byte_order '" + *bo + "' (expected LittleEndian or BigEndian)");
      }
      if (const std::string* ht = t.attr("header_type")) {
        if (*ht == "UInt64") f.headerWord = 8;
        else if (*ht != "UInt32") fail(path, "header_type '" + *ht + "' (expected UInt32 or UInt64)");
      }
      if (const std::string* c = t.attr("compressor"); c && !c->empty()) {
        if (*c != "vtkZLibDataCompressor")
          fail(path, "compressor '" + *c + "' is not supported (only vtkZLibDataCompressor)");
        f.zlib = true;
      }
    } else if (t.name == "ImageData" && parent == "VTKFile") {
      if (const std::string* v = t.attr("WholeExtent")) {
        f.extent = parseExtent(path, "WholeExtent", *v);
        f.haveExtent = true;
      }
      if (const std::string* v = t.attr("Origin")) {
        auto o = parseNumbers(path, "Origin", *v, 3);
        f.origin = {o[0], o[1], o[2]};
      }
      if (const std::string* v = t.attr("Spacing")) {
        auto o = parseNumbers(path, "Spacing", *v, 3);
        f.spacing = {o[0], o[1], o[2]};
      }
      if (const std::string* v = t.attr("Direction")) {
        auto o = parseNumbers(path, "Direction", *v, 9);
        for (int k = 0; k < 9; ++k) f.direction[k] = o[k];
      }
    } else if (t.name == "Piece" && parent == "ImageData") {
      if (++f.pieces > 1) fail(path, "more than one Piece: only single-piece ImageData is supported");
      if (const std::string* v = t.attr("Extent")) {
        f.extent = parseExtent(path, "Extent", *v);
        f.haveExtent = true;
      }
    } else if (t.name == "PointData" && parent == "Piece") {
      if (const std::string* v = t.attr("Scalars")) f.activeScalars = *v;
    } else if (t.name == "DataArray" && parent == "CellData") {
      f.cellArrays = true;
    } else if (t.name == "DataArray" && parent == "PointData") {
      Array a;
      if (const std::string* v = t.attr("Name")) a.name = *v;
      if (const std::string* v = t.attr("type")) a.type = *v;
      a.format = t.attr("format") ? *t.attr("format") : std::string("ascii");
      if (const std::string* v = t.attr("NumberOfComponents")) {
        double c;
        if (!parseFinite(*v, c) || c < 1 || std::floor(c) != c) fail(path, "DataArray '" + a.name + "': bad NumberOfComponents '" + *v + "'");
        a.components = (long long)c;
      }
      if (const std::string* v = t.attr("offset")) {
        double o;
        if (!parseFinite(*v, o) || o < 0 || std::floor(o) != o) fail(path, "DataArray '" + a.name + "': bad offset '" + *v + "'");
        a.offset = (long long)o;
      }
      f.pointArrays.push_back(a);
      if (t.kind == xml::Token::Start) open = &f.pointArrays.back();
    } else if (t.name == "AppendedData" && parent == "VTKFile") {
      const std::string enc = t.attr("encoding") ? *t.attr("encoding") : std::string("raw");
      if (enc != "raw" && enc != "base64") fail(path, "AppendedData encoding '" + enc + "' (expected raw or base64)");
      f.appended = true;
      f.appendedBase64 = enc == "base64";
      size_t u = s.find('_', t.end);
      if (u == std::string::npos) fail(path, "AppendedData has no '_' before its data");
      f.appendedStart = u + 1;
      return f;  // raw data follow: not XML
    }
    if (t.kind == xml::Token::Start) stack.push_back(t.name);
  }
  if (!sawFile) fail(path, "not a VTK XML file (no <VTKFile> element)");
  if (!stack.empty()) fail(path, "XML: <" + stack.back() + "> is never closed (truncated file?)");
  return f;
}

uint64_t word(const unsigned char* p, size_t size, bool big) {
  unsigned char b[8] = {0};
  std::memcpy(b, p, size);
  uint64_t v = 0;
  for (size_t i = 0; i < size; ++i) v |= uint64_t(big ? b[size - 1 - i] : b[i]) << (8 * i);
  return v;
}

// The array's bytes, header block included, from base64 text or raw bytes: `avail`
// reports how much is there. Reads the header words first, then exactly what they say.
class Source {
 public:
  Source(const std::string& path, const std::string& s, size_t begin, size_t end, bool base64)
      : path_(path), s_(s), begin_(begin), end_(end), base64_(base64) {}
  // The first n bytes (fewer when the data end first).
  std::string first(size_t n) const {
    if (base64_) return decodeBase64(path_, s_, begin_, end_, n);
    return s_.substr(begin_, std::min(n, end_ - begin_));
  }

 private:
  const std::string& path_;
  const std::string& s_;
  size_t begin_, end_;
  bool base64_;
};

}  // namespace

VolumeData readVtkImageData(const std::string& path, const std::string& arrayName) {
  const std::string s = readAll(path);
  const File f = parseStructure(path, s);
  if (!f.haveExtent) fail(path, "ImageData has no WholeExtent");
  if (f.pointArrays.empty())
    fail(path, f.cellArrays ? "only CellData arrays: a volume needs PointData (one value per point)"
                            : "no PointData DataArray");
  const Array* a = nullptr;
  const std::string want = !arrayName.empty() ? arrayName : f.activeScalars;
  for (const Array& c : f.pointArrays)
    if (!want.empty() && c.name == want) a = &c;
  if (!a && !arrayName.empty()) {
    std::string names;
    for (const Array& c : f.pointArrays) names += (names.empty() ? "'" : ", '") + c.name + "'";
    fail(path, "no PointData array '" + arrayName + "' (arrays: " + names + ")");
  }
  if (!a) a = &f.pointArrays.front();
  const std::string label = "DataArray '" + a->name + "'";
  VolumeData out;
  out.path = path;
  out.sampleType = vtkType(a->type);
  if (out.sampleType.empty())
    fail(path, label + ": unsupported type '" + a->type +
                   "' (expected Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32 or Float64)");
  if (a->components != 1)
    fail(path, label + " has " + std::to_string(a->components) +
                   " components: only scalar arrays (NumberOfComponents 1) are supported");
  // Geometry.
  const auto& e = f.extent;
  std::array<long long, 3> dl{e[1] - e[0] + 1, e[3] - e[2] + 1, e[5] - e[4] + 1};
  const size_t count = sampleCount(path, dl);
  auto& g = out.geometry;
  for (int k = 0; k < 3; ++k) g.dims[k] = int(dl[k]);
  for (int k = 0; k < 3; ++k)
    for (int r = 0; r < 3; ++r) g.axis[k][r] = f.spacing[k] * f.direction[3 * r + k];
  for (int r = 0; r < 3; ++r)
    g.origin[r] = f.origin[r] + e[0] * g.axis[0][r] + e[2] * g.axis[1][r] + e[4] * g.axis[2][r];
  checkAxes(path, g, "Spacing and Direction");
  const size_t ts = typeSize(out.sampleType);
  const size_t needBytes = count * ts;
  const std::string what = " (" + label + ", " + dims3(g.dims) + " " + out.sampleType + ")";
  if (a->format == "ascii") {
    out.values.reserve(std::min(count, (a->textEnd - a->textBegin) / 2 + 1));
    std::istringstream ss(s.substr(a->textBegin, a->textEnd - a->textBegin));
    std::string w;
    while (out.values.size() < count && ss >> w) {
      double v;
      if (!parseFinite(w, v)) fail(path, label + ": '" + w + "' is not a finite number");
      out.values.push_back(float(v));
    }
    if (out.values.size() != count)
      fail(path, label + ": " + std::to_string(out.values.size()) + " ascii values, expected " +
                     std::to_string(count) + what);
    if (ss >> w) fail(path, label + ": more than the " + std::to_string(count) + " ascii values expected" + what);
    return out;
  }
  bool base64;
  size_t begin, end;
  if (a->format == "binary") {
    base64 = true;
    begin = a->textBegin;
    end = a->textEnd;
  } else if (a->format == "appended") {
    if (!f.appended) fail(path, label + " is appended but the file has no AppendedData");
    if (a->offset < 0) fail(path, label + " is appended but has no offset");
    base64 = f.appendedBase64;
    begin = f.appendedStart + size_t(a->offset);
    end = s.size();
    if (begin > end) fail(path, label + ": offset " + std::to_string(a->offset) + " runs past the end of the file");
  } else {
    fail(path, label + ": format '" + a->format + "' (expected ascii, binary or appended)");
  }
  Source src(path, s, begin, end, base64);
  const size_t H = f.headerWord;
  std::string data;
  if (!f.zlib) {
    std::string hdr = src.first(H);
    if (hdr.size() < H) fail(path, label + ": truncated data (no header)");
    const uint64_t n = word(reinterpret_cast<const unsigned char*>(hdr.data()), H, f.bigEndian);
    if (n != needBytes)
      fail(path, label + ": its header says " + std::to_string(n) + " bytes, expected " +
                     std::to_string(needBytes) + what);
    std::string all = src.first(H + needBytes);
    if (all.size() < H + needBytes)
      fail(path, label + ": truncated data: " + std::to_string(all.size() - H) + " bytes, expected " +
                     std::to_string(needBytes) + what);
    data = all.substr(H, needBytes);
  } else {
    // [nblocks, block size, last block size (0: full), compressed size of each block]
    std::string hdr = src.first(3 * H);
    if (hdr.size() < 3 * H) fail(path, label + ": truncated compression header");
    auto w = [&](const std::string& b, size_t i) {
      return word(reinterpret_cast<const unsigned char*>(b.data()) + i * H, H, f.bigEndian);
    };
    const uint64_t nb = w(hdr, 0), bs = w(hdr, 1), last = w(hdr, 2);
    const uint64_t total = nb == 0 ? 0 : (nb - 1) * bs + (last ? last : bs);
    if (nb > needBytes + 1 || bs > (uint64_t(1) << 40) || last > bs || total != needBytes)
      fail(path, label + ": its compression header (" + std::to_string(nb) + " blocks of " + std::to_string(bs) +
                     ", last " + std::to_string(last) + ") does not give " + std::to_string(needBytes) + " bytes" + what);
    const size_t headerBytes = size_t(3 + nb) * H;
    hdr = src.first(headerBytes);
    if (hdr.size() < headerBytes) fail(path, label + ": truncated compression header");
    std::vector<uint64_t> cs(nb);
    uint64_t sum = 0;
    for (uint64_t b = 0; b < nb; ++b) {
      cs[b] = w(hdr, 3 + b);
      sum += cs[b];
      if (cs[b] > s.size()) fail(path, label + ": block " + std::to_string(b) + " is larger than the file");
    }
    std::string all = src.first(headerBytes + sum);
    if (all.size() < headerBytes + sum)
      fail(path, label + ": truncated compressed data: " + std::to_string(all.size() - headerBytes) +
                     " bytes, the header says " + std::to_string(sum));
    data.reserve(needBytes);
    size_t at = headerBytes;
    for (uint64_t b = 0; b < nb; ++b) {
      const size_t ub = size_t(b + 1 == nb && last ? last : bs);
      data += inflateExactly(path, reinterpret_cast<const unsigned char*>(all.data()) + at, size_t(cs[b]), ub,
                             " (" + label + ", block " + std::to_string(b) + ")");
      at += size_t(cs[b]);
    }
  }
  out.values = decodeSamples(path, reinterpret_cast<const unsigned char*>(data.data()), count,
                             out.sampleType, f.bigEndian);
  return out;
}

}  // namespace field
