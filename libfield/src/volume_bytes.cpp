// The volume readers' shared parts (volume_bytes.h): whole-file reads, size limits,
// bounded zlib inflation, sample decoding, header numbers and the LPS world frame.
#include "volume_bytes.h"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace field::volumeio {

namespace fs = std::filesystem;

void fail(const std::string& path, const std::string& what) {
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

std::string dims3(const std::array<int, 3>& d) {
  return std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]);
}

size_t typeSize(const std::string& t) {
  if (t == "int8" || t == "uint8") return 1;
  if (t == "int16" || t == "uint16") return 2;
  if (t == "int32" || t == "uint32" || t == "float") return 4;
  if (t == "int64" || t == "uint64" || t == "double") return 8;
  return 0;
}

const char* supportedTypesText() {
  return "int8, uint8, int16, uint16, int32, uint32, int64, uint64, float or double";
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

size_t sampleCount(const std::string& path, const std::array<long long, 3>& dims) {
  size_t n = 1;
  for (long long d : dims) {
    if (d <= 0 || d > (1 << 20))
      fail(path, "bad size " + std::to_string(d) + " (each dimension must be 1..1048576)");
    n *= size_t(d);
  }
  if (n > kMaxSamples)
    fail(path, std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" +
                   std::to_string(dims[2]) + " = " + std::to_string(n) +
                   " samples, more than the " + std::to_string(kMaxSamples) +
                   " a volume may have");
  return n;
}

std::string inflateExactly(const std::string& path, const unsigned char* src, size_t n,
                           size_t expected, const std::string& what, const std::string& kind) {
  // zlib's deflate never does better than about 1032:1.
  if (expected / 1032 > n + 64)
    fail(path, std::to_string(n) + " bytes of " + kind + " data cannot hold " +
                   std::to_string(expected) + " bytes" + what);
  z_stream zs{};
  if (inflateInit2(&zs, 15 + 32) != Z_OK) fail(path, "zlib initialisation failed");
  std::string out(expected, '\0');
  unsigned char spill[1];  // where a stream longer than `expected` shows itself
  size_t fed = 0, given = 0;
  while (true) {
    if (zs.avail_in == 0 && fed < n) {
      size_t more = std::min<size_t>(n - fed, 1u << 30);
      zs.next_in = const_cast<Bytef*>(src + fed);
      zs.avail_in = static_cast<uInt>(more);
      fed += more;
    }
    if (zs.avail_out == 0) {
      if (given < expected) {
        size_t more = std::min<size_t>(expected - given, 1u << 30);
        zs.next_out = reinterpret_cast<Bytef*>(out.data() + given);
        zs.avail_out = static_cast<uInt>(more);
        given += more;
      } else {
        zs.next_out = spill;
        zs.avail_out = 1;
      }
    }
    const int rc = inflate(&zs, Z_NO_FLUSH);
    const size_t produced = size_t(zs.total_out);
    if (produced > expected) {
      inflateEnd(&zs);
      fail(path, kind + " data inflates to more than the expected " + std::to_string(expected) +
                     " bytes" + what);
    }
    if (rc == Z_STREAM_END) break;
    if (rc == Z_OK) continue;
    std::string msg = zs.msg ? zs.msg : "";
    inflateEnd(&zs);
    if (rc == Z_BUF_ERROR && zs.avail_in == 0 && fed == n)
      fail(path, "truncated " + kind + " data: " + std::to_string(produced) + " bytes, expected " +
                     std::to_string(expected) + what);
    fail(path, "corrupt " + kind + " data (" + (msg.empty() ? std::string("inflate failed") : msg) +
                   ")" + what);
  }
  const size_t produced = size_t(zs.total_out);
  inflateEnd(&zs);
  if (produced != expected)
    fail(path, kind + " data inflates to " + std::to_string(produced) + " bytes, expected " +
                   std::to_string(expected) + what);
  return out;
}

bool hostBigEndian() {
  const uint16_t one = 1;
  unsigned char b;
  std::memcpy(&b, &one, 1);
  return b == 0;
}

namespace {
template <class T> float load(const unsigned char* p, bool swap) {
  unsigned char tmp[sizeof(T)];
  std::memcpy(tmp, p, sizeof(T));
  if (swap) std::reverse(tmp, tmp + sizeof(T));
  T v;
  std::memcpy(&v, tmp, sizeof(T));
  return static_cast<float>(v);
}

template <class T>
void decodeAs(const std::string& path, const unsigned char* p, size_t count, bool swap,
              float* out) {
  for (size_t i = 0; i < count; ++i, p += sizeof(T)) {
    float v = load<T>(p, swap);
    if (!std::isfinite(v)) {
      std::ostringstream m;
      m << "non-finite sample (" << v << ") at index " << i;
      fail(path, m.str());
    }
    out[i] = v;
  }
}
}  // namespace

std::vector<float> decodeSamples(const std::string& path, const unsigned char* p, size_t count,
                                 const std::string& type, bool bigEndian) {
  std::vector<float> out(count);
  const bool swap = bigEndian != hostBigEndian();
  if (type == "int8") decodeAs<int8_t>(path, p, count, swap, out.data());
  else if (type == "uint8") decodeAs<uint8_t>(path, p, count, swap, out.data());
  else if (type == "int16") decodeAs<int16_t>(path, p, count, swap, out.data());
  else if (type == "uint16") decodeAs<uint16_t>(path, p, count, swap, out.data());
  else if (type == "int32") decodeAs<int32_t>(path, p, count, swap, out.data());
  else if (type == "uint32") decodeAs<uint32_t>(path, p, count, swap, out.data());
  else if (type == "int64") decodeAs<int64_t>(path, p, count, swap, out.data());
  else if (type == "uint64") decodeAs<uint64_t>(path, p, count, swap, out.data());
  else if (type == "float") decodeAs<float>(path, p, count, swap, out.data());
  else if (type == "double") decodeAs<double>(path, p, count, swap, out.data());
  else fail(path, "unsupported sample type '" + type + "'");
  return out;
}

bool parseFinite(const std::string& text, double& out) {
  std::string t = trim(text);
  if (t.empty()) return false;
  char* end = nullptr;
  errno = 0;
  double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || !std::isfinite(v)) return false;
  out = v;
  return true;
}

std::vector<double> parseNumbers(const std::string& path, const std::string& key,
                                 const std::string& text, size_t n) {
  std::string t = text;
  std::replace(t.begin(), t.end(), ',', ' ');
  std::istringstream ss(t);
  std::vector<double> out;
  std::string word;
  bool ok = true;
  while (ss >> word) {
    double v;
    if (!parseFinite(word, v)) {
      ok = false;
      break;
    }
    out.push_back(v);
  }
  if (!ok || out.size() != n)
    fail(path, "'" + key + "': expected " + std::to_string(n) + " finite number" +
                   (n == 1 ? "" : "s") + ", found '" + trim(text) + "'");
  return out;
}

void checkAxes(const std::string& path, const VolumeGeometry& g, const std::string& what) {
  const auto& a = g.axis;
  const double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                     a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                     a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  if (!std::isfinite(det) || std::fabs(det) < 1e-300)
    fail(path, what + " gives singular sample axes (a zero spacing or parallel directions)");
  for (double o : g.origin)
    if (!std::isfinite(o)) fail(path, "non-finite origin");
}

void toLps(VolumeGeometry& g, Frame f) {
  if (f == Frame::LPS || f == Frame::AsIs) return;
  const bool flipX = f == Frame::RAS;
  for (auto& a : g.axis) {
    if (flipX) a[0] = -a[0];
    a[1] = -a[1];
  }
  if (flipX) g.origin[0] = -g.origin[0];
  g.origin[1] = -g.origin[1];
}

}  // namespace field::volumeio
