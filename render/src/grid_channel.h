// One grid as the samplers read it: a trilinear channel over a float grid (the dense
// block table first, then a small block cache over the tree), with the density-weighted
// interpolation weights and the gradient of the interpolant. Private to librender's
// grid_*.cpp files (OpenVDB types); header-only so the sample loops inline it.
#pragma once
#include "grid_block_table.h"
#include "render/geometry.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>

#include <algorithm>
#include <cmath>

namespace render {

using FloatSampler =
    openvdb::tools::GridSampler<openvdb::FloatGrid::ConstAccessor, openvdb::tools::BoxSampler>;
using VecSampler =
    openvdb::tools::GridSampler<openvdb::Vec3SGrid::ConstAccessor, openvdb::tools::BoxSampler>;

struct FloatChannel {
  using LeafT = openvdb::FloatTree::LeafNodeType;
  openvdb::FloatGrid::ConstAccessor acc;
  FloatSampler s;
  const openvdb::math::Transform& xf;
  openvdb::Vec3d origin;  // positions are relative to it (local frame)
  bool linear;
  const FloatTable* table;  // nullptr: the block cache and the accessor only
  double w2i[4][3];  // local -> index for linear transforms (row-vector convention)
  bool diagonal = false;  // w2i scales each axis on its own (the usual voxel transforms)
  FloatChannel(const openvdb::FloatGrid& g, const dvec3& o, const FloatTable* t)
      : acc(g.getConstAccessor()), s(acc, g.transform()), xf(g.transform()),
        origin(o.x, o.y, o.z), linear(g.transform().isLinear()),
        table(t && !t->empty() ? t : nullptr) {
    if (linear) {
      openvdb::Mat4d inv = xf.baseMap()->getAffineMap()->getMat4().inverse();
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 3; ++c) w2i[r][c] = inv(r, c);
      // fold the origin into the translation, in double
      for (int c = 0; c < 3; ++c)
        w2i[3][c] += origin.x() * w2i[0][c] + origin.y() * w2i[1][c] + origin.z() * w2i[2][c];
      diagonal = w2i[1][0] == 0 && w2i[2][0] == 0 && w2i[0][1] == 0 && w2i[2][1] == 0 &&
                 w2i[0][2] == 0 && w2i[1][2] == 0;
    }
  }
  // The leaves (or, where there is none, the constant tile or background value of the
  // 8^3 block) of the last blocks sampled: one per parity of the block coordinates, so
  // the up to 8 blocks a trilinear stencil straddles never evict each other and the
  // accessor is asked once per block, not once per voxel.
  struct Block {
    openvdb::Coord origin{openvdb::Coord::max()};
    const float* buf = nullptr;  // nullptr: constant `value`
    float value = 0.f;
  };
  mutable Block blocks_[8];
  __attribute__((always_inline)) const Block& block(const openvdb::Coord& c) const {
    const openvdb::Coord o(c.x() & ~7, c.y() & ~7, c.z() & ~7);
    Block& b = blocks_[((o.x() >> 3) & 1) | (((o.y() >> 3) & 1) << 1) | (((o.z() >> 3) & 1) << 2)];
    if (b.origin != o) {
      b.origin = o;
      const LeafT* leaf = acc.probeConstLeaf(o);
      b.buf = leaf ? leaf->buffer().data() : nullptr;
      b.value = leaf ? 0.f : acc.getValue(o);
    }
    return b;
  }
  float voxel(const openvdb::Coord& c) const {
    if (table)
      if (const float* t = table->block(c.x() >> 3, c.y() >> 3, c.z() >> 3))
        return t[((c.x() & 7) << 6) | ((c.y() & 7) << 3) | (c.z() & 7)];
    const Block& b = block(c);
    return b.buf ? b.buf[((c.x() & 7) << 6) | ((c.y() & 7) << 3) | (c.z() & 7)] : b.value;
  }
  openvdb::Vec3d world(float x, float y, float z) const {
    return openvdb::Vec3d(origin.x() + x, origin.y() + y, origin.z() + z);
  }
  // Trilinear sample at a world position: the same values as OpenVDB's BoxSampler
  // (which interpolates the raw values of the 8 voxels), read straight from the leaf
  // buffers through the block cache.
  __attribute__((always_inline)) float at(float x, float y, float z) const {
    if (!linear) return atNonLinear(x, y, z);
    double ix, iy, iz;
    if (diagonal) {  // (the same values: the other terms are exact zeros)
      ix = x * w2i[0][0] + w2i[3][0];
      iy = y * w2i[1][1] + w2i[3][1];
      iz = z * w2i[2][2] + w2i[3][2];
    } else {
      ix = x * w2i[0][0] + y * w2i[1][0] + z * w2i[2][0] + w2i[3][0];
      iy = x * w2i[0][1] + y * w2i[1][1] + z * w2i[2][1] + w2i[3][1];
      iz = x * w2i[0][2] + y * w2i[1][2] + z * w2i[2][2] + w2i[3][2];
    }
    const int cx = floorInt(ix), cy = floorInt(iy), cz = floorInt(iz);
    const float u = float(ix - cx), v = float(iy - cy), t = float(iz - cz);
    float d[8];
    corners(cx, cy, cz, d);
    return lerp8(d, u, v, t);
  }
  // The 8 voxels of the cell at c: d[(i<<2)|(j<<1)|k] = value at c + (i, j, k); from the
  // dense table (one load per block), else the block cache.
  __attribute__((always_inline)) void corners(int cx, int cy, int cz, float d[8]) const {
    const int ox = cx & 7, oy = cy & 7, oz = cz & 7;
    const float* P[8];
    if (table && table->stencil(cx >> 3, cy >> 3, cz >> 3, ox == 7, oy == 7, oz == 7, P)) {
      const int x0 = ox << 6, x1 = ((ox + 1) & 7) << 6, y0 = oy << 3, y1 = ((oy + 1) & 7) << 3,
                z0 = oz, z1 = (oz + 1) & 7;
      d[0] = P[0][x0 | y0 | z0];
      d[1] = P[1][x0 | y0 | z1];
      d[2] = P[2][x0 | y1 | z0];
      d[3] = P[3][x0 | y1 | z1];
      d[4] = P[4][x1 | y0 | z0];
      d[5] = P[5][x1 | y0 | z1];
      d[6] = P[6][x1 | y1 | z0];
      d[7] = P[7][x1 | y1 | z1];
      return;
    }
    cornersCached(openvdb::Coord(cx, cy, cz), d);
  }
  __attribute__((noinline)) float atNonLinear(float x, float y, float z) const {
    return s.wsSample(world(x, y, z));
  }
  // floor for the index range of a grid (|v| < 2^31): the same value as std::floor.
  static __attribute__((always_inline)) int floorInt(double v) {
    const int i = static_cast<int>(v);
    return i - (v < double(i));
  }
  // Outside the table (or without one): the block cache.
  __attribute__((noinline)) void cornersCached(const openvdb::Coord& c, float d[8]) const {
    const int ox = c.x() & 7, oy = c.y() & 7, oz = c.z() & 7;
    if (ox < 7 && oy < 7 && oz < 7) {
      const Block& bl = block(c);
      if (bl.buf) {
        const float* b = bl.buf;
        const int o = (ox << 6) | (oy << 3) | oz;
        d[0] = b[o];      d[1] = b[o + 1];      d[2] = b[o + 8];      d[3] = b[o + 9];
        d[4] = b[o + 64]; d[5] = b[o + 65];     d[6] = b[o + 72];     d[7] = b[o + 73];
      } else {
        std::fill(d, d + 8, bl.value);  // inside a tile: constant
      }
    } else {
      // The stencil straddles blocks: look each block up once (up to 8).
      const int cx = ox == 7, cy = oy == 7, cz = oz == 7;
      const Block* B[8];
      for (int q = 0; q < 8; ++q) {
        const int i = (q >> 2) & cx, j = ((q >> 1) & 1) & cy, k = q & 1 & cz;
        const int key = (i << 2) | (j << 1) | k;
        B[q] = key == q || q == 0 ? &block(c.offsetBy(i * (8 - ox), j * (8 - oy), k * (8 - oz)))
                                  : B[key];
      }
      for (int q = 0; q < 8; ++q) {
        const Block& bl = *B[q];
        const int vx = (ox + (q >> 2)) & 7, vy = (oy + ((q >> 1) & 1)) & 7, vz = (oz + (q & 1)) & 7;
        d[q] = bl.buf ? bl.buf[(vx << 6) | (vy << 3) | vz] : bl.value;
      }
    }
  }
  static __attribute__((always_inline)) float lerp8(const float* d, float u, float v, float t) {
    float a00 = d[0] + (d[1] - d[0]) * t, a01 = d[2] + (d[3] - d[2]) * t;
    float a10 = d[4] + (d[5] - d[4]) * t, a11 = d[6] + (d[7] - d[6]) * t;
    float b0 = a00 + (a01 - a00) * v, b1 = a10 + (a11 - a10) * v;
    return b0 + (b1 - b0) * u;
  }
  // Normalised weights trilinear(q) * max(value(q), 0) of the 8 voxels around p
  // (x fastest in q = (i << 2) | (j << 1) | k), and the cell's first voxel. False where
  // every weight is 0. All grids of our files share this grid's transform.
  bool weights(float x, float y, float z, openvdb::Coord& c, float w[8]) const {
    openvdb::Vec3d ip = xf.worldToIndex(world(x, y, z));
    openvdb::Vec3d f(std::floor(ip.x()), std::floor(ip.y()), std::floor(ip.z()));
    c = openvdb::Coord(static_cast<int>(f.x()), static_cast<int>(f.y()), static_cast<int>(f.z()));
    double u = ip.x() - f.x(), v = ip.y() - f.y(), t = ip.z() - f.z();
    float total = 0.f;
    for (int q = 0; q < 8; ++q) {
      int i = q >> 2, j = (q >> 1) & 1, k = q & 1;
      double tri = (i ? u : 1 - u) * (j ? v : 1 - v) * (k ? t : 1 - t);
      float d = voxel(c.offsetBy(i, j, k));
      w[q] = d > 0.f ? float(tri) * d : 0.f;
      total += w[q];
    }
    if (!(total > 0.f)) return false;
    for (int q = 0; q < 8; ++q) w[q] /= total;
    return true;
  }
  // Gradient of the trilinear interpolant in the cell that contains p, in world
  // space. It reads the same 8 voxels as the value (so the one-voxel apron voxelize
  // writes suffices, where central differences a voxel apart would read past it).
  openvdb::Vec3d gradient(float x, float y, float z) const {
    openvdb::Vec3d w = world(x, y, z), ip = xf.worldToIndex(w);
    openvdb::Coord c(int(std::floor(ip.x())), int(std::floor(ip.y())), int(std::floor(ip.z())));
    double u = ip.x() - c.x(), v = ip.y() - c.y(), t = ip.z() - c.z();
    double f[2][2][2];
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) f[i][j][k] = voxel(c.offsetBy(i, j, k));
    auto lerp = [](double a, double b, double s) { return a + (b - a) * s; };
    double gx = lerp(lerp(f[1][0][0] - f[0][0][0], f[1][1][0] - f[0][1][0], v),
                     lerp(f[1][0][1] - f[0][0][1], f[1][1][1] - f[0][1][1], v), t);
    double gy = lerp(lerp(f[0][1][0] - f[0][0][0], f[1][1][0] - f[1][0][0], u),
                     lerp(f[0][1][1] - f[0][0][1], f[1][1][1] - f[1][0][1], u), t);
    double gz = lerp(lerp(f[0][0][1] - f[0][0][0], f[1][0][1] - f[1][0][0], u),
                     lerp(f[0][1][1] - f[0][1][0], f[1][1][1] - f[1][1][0], u), v);
    // index-space gradient to world space: the inverse-transpose Jacobian
    return xf.baseMap()->applyIJT(openvdb::Vec3d(gx, gy, gz), w);
  }
};

}  // namespace render
