// The tiles and statistics of a distributed render as bytes (tile_bytes.h).
#include "tile_bytes.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace render::detail {

namespace {

template <class T> void put(std::string& b, const T& v) {
  b.append(reinterpret_cast<const char*>(&v), sizeof v);
}
template <class T> T get(const std::string& b, size_t& at) {
  if (at + sizeof(T) > b.size()) throw std::runtime_error("distributed render: truncated tile data");
  T v;
  std::memcpy(&v, b.data() + at, sizeof v);
  at += sizeof v;
  return v;
}

// The pixel box of tile t.
void tileBox(const fileio::Image& img, long t, int& x0, int& y0, int& x1, int& y1) {
  const int tw = (img.width + kDealTile - 1) / kDealTile;
  y0 = int(t / tw) * kDealTile;
  x0 = int(t % tw) * kDealTile;
  x1 = std::min(img.width, x0 + kDealTile);
  y1 = std::min(img.height, y0 + kDealTile);
}

}  // namespace

std::string packTiles(const fileio::Image& img, const std::vector<long>& tiles) {
  std::string b;
  const bool depth = !img.depth.empty();
  put<uint64_t>(b, tiles.size());
  for (long t : tiles) {
    int x0, y0, x1, y1;
    tileBox(img, t, x0, y0, x1, y1);
    put<int64_t>(b, t);
    for (int y = y0; y < y1; ++y) {
      b.append(reinterpret_cast<const char*>(img.px(x0, y)), size_t(x1 - x0) * 4 * sizeof(float));
      if (depth)
        b.append(reinterpret_cast<const char*>(&img.depth[size_t(y) * img.width + x0]),
                 size_t(x1 - x0) * sizeof(float));
    }
  }
  return b;
}

size_t unpackTiles(fileio::Image& img, const std::string& b, size_t at) {
  const bool depth = !img.depth.empty();
  const uint64_t n = get<uint64_t>(b, at);
  for (uint64_t i = 0; i < n; ++i) {
    const long t = long(get<int64_t>(b, at));
    int x0, y0, x1, y1;
    tileBox(img, t, x0, y0, x1, y1);
    for (int y = y0; y < y1; ++y) {
      const size_t row = size_t(x1 - x0) * 4 * sizeof(float);
      if (at + row > b.size()) throw std::runtime_error("distributed render: truncated tile data");
      std::memcpy(img.px(x0, y), b.data() + at, row);
      at += row;
      if (depth) {
        const size_t drow = size_t(x1 - x0) * sizeof(float);
        if (at + drow > b.size()) throw std::runtime_error("distributed render: truncated tile data");
        std::memcpy(&img.depth[size_t(y) * img.width + x0], b.data() + at, drow);
        at += drow;
      }
    }
  }
  return at;
}

void packStats(const RenderStats& s, const std::vector<double>& sqErr, std::string& b) {
  for (uint64_t v : {s.rays, s.opacitySamples, s.shadingSamples, s.shadowSamples, s.secondaryRays,
                     s.bends, s.refinedPixels, s.cappedPixels})
    put<uint64_t>(b, v);
  put<int32_t>(b, s.maxLevel);
  put<uint64_t>(b, sqErr.size());
  for (double e : sqErr) put<double>(b, e);
}

void addStats(const std::string& b, size_t at, RenderStats& s, std::vector<double>& sqErr) {
  for (uint64_t* v : {&s.rays, &s.opacitySamples, &s.shadingSamples, &s.shadowSamples,
                      &s.secondaryRays, &s.bends, &s.refinedPixels, &s.cappedPixels})
    *v += get<uint64_t>(b, at);
  s.maxLevel = std::max(s.maxLevel, int(get<int32_t>(b, at)));
  const uint64_t n = get<uint64_t>(b, at);
  if (n != sqErr.size()) throw std::runtime_error("distributed render: rows differ between ranks");
  for (uint64_t i = 0; i < n; ++i) sqErr[i] += get<double>(b, at);
}

}  // namespace render::detail
