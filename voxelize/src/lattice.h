// The voxeliser's lattice (private to voxelize/src; OpenVDB types): the index box and
// the local frame the fields are evaluated in (voxelizer.cpp, steps 1 and "The local
// frame"), and the VDB tiles that cover an aligned box.
#pragma once
#include "field/interval_eval.h"

#include <openvdb/openvdb.h>

#include <algorithm>

namespace voxel {

using openvdb::Coord;
using FloatTree = openvdb::FloatTree;
using FloatLeaf = FloatTree::LeafNodeType;
using Vec3Tree = openvdb::Vec3STree;
using MaskTree = openvdb::MaskTree;
using LeafMask = openvdb::util::NodeMask<3>;

constexpr int kLeafDim = 8;

struct Geometry {
  double h = 1;
  int imin[3] = {0, 0, 0}, imax[3] = {0, 0, 0};
  // The local frame the fields are compiled and evaluated in: its origin is voxel
  // `o` (world o * h); (0, 0, 0) keeps the world frame (voxelizeScene: "The local frame").
  int o[3] = {0, 0, 0};
  bool isLocal() const { return o[0] != 0 || o[1] != 0 || o[2] != 0; }
  double origin(int d) const { return double(o[d]) * h; }
  // The local coordinate of voxel centre index c along axis d (exact in double; with
  // o = 0 it is c * h, the world coordinate).
  double local(int c, int d) const { return (double(c) - double(o[d])) * h; }
  // The box of voxel centres of [lo, lo + size) clipped to the index box; false if empty.
  bool clip(const Coord& lo, int size, int a[3], int b[3]) const {
    for (int d = 0; d < 3; ++d) {
      a[d] = std::max(lo[d], imin[d]);
      b[d] = std::min(lo[d] + size - 1, imax[d]);
      if (a[d] > b[d]) return false;
    }
    return true;
  }
  bool inside(const Coord& lo, int size) const {
    for (int d = 0; d < 3; ++d)
      if (lo[d] < imin[d] || lo[d] + size - 1 > imax[d]) return false;
    return true;
  }
  // The box of voxel centres a..b in the local frame.
  field::Box box(const int a[3], const int b[3]) const {
    return field::Box{{local(a[0], 0), local(a[1], 1), local(a[2], 2)},
                      {local(b[0], 0), local(b[1], 1), local(b[2], 2)}};
  }
  field::Box box(const Coord& lo, int size) const {
    int a[3] = {lo[0], lo[1], lo[2]};
    int b[3] = {lo[0] + size - 1, lo[1] + size - 1, lo[2] + size - 1};
    return box(a, b);
  }
};

struct TileItem {
  int level;  // 1: 8^3, 2: 128^3, 3: 4096^3
  Coord origin;
};
template <class V> struct ValuedTile {
  TileItem tile;
  V value;
};

// Emits the VDB tiles that exactly cover the aligned box [lo, lo + size).
template <class F> void forEachTile(const Coord& lo, int size, F&& f) {
  int tileSize = size >= 4096 ? 4096 : size >= 128 ? 128 : 8;
  int level = tileSize == 4096 ? 3 : tileSize == 128 ? 2 : 1;
  for (int x = 0; x < size; x += tileSize)
    for (int y = 0; y < size; y += tileSize)
      for (int z = 0; z < size; z += tileSize) f(TileItem{level, lo.offsetBy(x, y, z)});
}

}  // namespace voxel
