// The apron of an attribute grid, extrapolated from matter (attribute_apron.h): step 4b
// of the voxeliser.
#include "attribute_apron.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <vector>

namespace voxel {

namespace {

using DensityAccessor = openvdb::tree::ValueAccessor<const FloatTree>;

// The side of a tile at VDB tree level 1, 2, 3 (8^3, 128^3, 4096^3).
constexpr int kTileDim[4] = {1, 8, 128, 4096};

// Whether the density is > 0 throughout the aligned box of `level` at o: a density tile
// of that level or above, or (level 1) a density leaf with every voxel > 0.
bool allMatter(const DensityAccessor& d, const Coord& o, int level) {
  const int depth = d.getValueDepth(o);
  if (depth < 0) return false;  // background
  const int valueLevel = int(FloatTree::DEPTH) - 1 - depth;
  if (valueLevel >= level) {
    float v = 0.f;
    return d.probeValue(o, v) && v > 0.f;
  }
  if (level > 1) return false;  // finer structure: the caller looks closer
  const FloatLeaf* leaf = d.probeConstLeaf(o);
  if (!leaf || !leaf->isDense()) return false;
  for (const float* v = leaf->buffer().data(), *e = v + FloatLeaf::SIZE; v != e; ++v)
    if (!(*v > 0.f)) return false;
  return true;
}

// Leaves for the 8^3 blocks of the tile of `level` at o that are not all matter (the
// rest stay tiles, of the same value); their origins are appended to `split`.
template <class TreeT>
void splitOffApron(TreeT& attr, const DensityAccessor& d, const Coord& o, int level,
                   std::vector<Coord>& split) {
  if (allMatter(d, o, level)) return;
  if (level == 1) {
    attr.touchLeaf(o);  // the tile's value, active throughout
    split.push_back(o);
    return;
  }
  const int dim = kTileDim[level], sub = kTileDim[level - 1];
  for (int x = 0; x < dim; x += sub)
    for (int y = 0; y < dim; y += sub)
      for (int z = 0; z < dim; z += sub)
        splitOffApron(attr, d, o.offsetBy(x, y, z), level - 1, split);
}

// The values of the 10^3 voxels [o - 1, o + 8]^3 around the leaf at o, x slowest
// (index (x + 1) * 100 + (y + 1) * 10 + z + 1): one look-up per 8^3 block of the 27 it
// meets, then copies from its leaf buffer (or its tile's or the background's value).
// With `where`, only the voxels where it is > 0 (matter: other threads write the rest
// of their leaves meanwhile); the others are left as they are.
constexpr int kPad = 10;
inline int padIndex(int x, int y, int z) { return ((x + 1) * kPad + (y + 1)) * kPad + z + 1; }

template <class TreeT>
void gather(const openvdb::tree::ValueAccessor<const TreeT>& acc, const Coord& o,
            typename TreeT::ValueType* out, const float* where = nullptr) {
  using LeafT = typename TreeT::LeafNodeType;
  using V = typename TreeT::ValueType;
  for (int bx = -1; bx <= 1; ++bx)
    for (int by = -1; by <= 1; ++by)
      for (int bz = -1; bz <= 1; ++bz) {
        const Coord b = o.offsetBy(8 * bx, 8 * by, 8 * bz);
        const LeafT* leaf = acc.probeConstLeaf(b);
        const V tile = leaf ? openvdb::zeroVal<V>() : acc.getValue(b);
        // The part of block b inside the padded box, in b's local coordinates.
        const int x0 = bx < 0 ? 7 : 0, x1 = bx > 0 ? 0 : 7, y0 = by < 0 ? 7 : 0,
                  y1 = by > 0 ? 0 : 7, z0 = bz < 0 ? 7 : 0, z1 = bz > 0 ? 0 : 7;
        for (int x = x0; x <= x1; ++x)
          for (int y = y0; y <= y1; ++y)
            for (int z = z0; z <= z1; ++z) {
              const int i = padIndex(8 * bx + x, 8 * by + y, 8 * bz + z);
              if (!where || where[i] > 0.f)
                out[i] = leaf ? leaf->getValue((x << 6) | (y << 3) | z) : tile;
            }
      }
}

// A value's components as floats (1 for a float, 3 for a Vec3s, contiguous).
template <class V> constexpr int kComponents = 1;
template <> constexpr int kComponents<openvdb::Vec3s> = 3;
inline float* components(float& v) { return &v; }
inline float* components(openvdb::Vec3s& v) { return v.asPointer(); }
inline const float* components(const float& v) { return &v; }
inline const float* components(const openvdb::Vec3s& v) { return v.asPointer(); }

// The weight of a neighbour at offset (dx, dy, dz) is kSide^(|dx| + |dy| + |dz|): 1/2,
// 1/4, 1/8 for face, edge and corner neighbours. A product of one weight per axis, so the
// 26-neighbour sums of a leaf are three passes of the 1-D filter (kSide, 1, kSide) over
// its padded box (the centre's own term is 0: an apron voxel has no matter).
constexpr double kSide = 0.5;

// The 26-neighbour sums of channel `in` (10^3, padded index) at the leaf's 8^3 voxels
// (out: leaf offset, x slowest), through two 10x10x8 and 10x8x8 temporaries.
inline void neighbourSums(const double* in, double* out, double* t1, double* t2) {
  // z: in (x, y, z) 10^3 -> t1 (x, y, z') 10 x 10 x 8, index (x * 10 + y) * 8 + z'.
  for (int l = 0; l < 100; ++l)
    for (int z = 1; z <= 8; ++z) {
      const double* a = in + l * kPad;
      t1[l * 8 + z - 1] = a[z] + kSide * (a[z - 1] + a[z + 1]);
    }
  // y: t1 -> t2 (x, y', z') 10 x 8 x 8, index (x * 8 + y') * 8 + z'.
  for (int x = 0; x < kPad; ++x)
    for (int y = 1; y <= 8; ++y)
      for (int z = 0; z < 8; ++z) {
        const double* a = t1 + x * 80 + z;
        t2[(x * 8 + y - 1) * 8 + z] = a[y * 8] + kSide * (a[(y - 1) * 8] + a[(y + 1) * 8]);
      }
  // x: t2 -> out (x', y', z') 8^3, the leaf's offset (x' << 6 | y' << 3 | z').
  for (int x = 1; x <= 8; ++x)
    for (int yz = 0; yz < 64; ++yz) {
      const double* a = t2 + yz;
      out[(x - 1) * 64 + yz] = a[x * 64] + kSide * (a[(x - 1) * 64] + a[(x + 1) * 64]);
    }
}

template <class TreeT>
uint64_t extrapolate(TreeT& attr, const FloatTree& density) {
  using LeafT = typename TreeT::LeafNodeType;
  using V = typename TreeT::ValueType;
  constexpr int kC = kComponents<V>;

  // Tiles over anything but matter become leaves (serial: it changes the tree).
  std::vector<Coord> split;
  {
    std::vector<std::pair<Coord, int>> tiles;
    auto it = attr.cbeginValueOn();
    it.setMaxDepth(TreeT::ValueOnCIter::LEAF_DEPTH - 1);
    for (; it; ++it) tiles.emplace_back(it.getCoord(), int(it.getLevel()));
    DensityAccessor d(density);
    for (auto& t : tiles) {
      const int mask = ~(kTileDim[t.second] - 1);
      splitOffApron(attr, d, Coord(t.first[0] & mask, t.first[1] & mask, t.first[2] & mask),
                    t.second, split);
    }
  }

  std::vector<LeafT*> leaves;
  leaves.reserve(attr.leafCount());
  attr.getNodes(leaves);
  std::vector<uint64_t> written(leaves.size(), 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, leaves.size(), 16),
                    [&](const tbb::blocked_range<size_t>& rg) {
    DensityAccessor d(density);
    openvdb::tree::ValueAccessor<const TreeT> a(attr);  // reads matter voxels only
    constexpr int kBox = kPad * kPad * kPad;
    float dp[kBox];
    V ap[kBox];
    double ch[kC + 1][kBox];          // density (matter only, else 0), then density * value
    double sums[kC + 1][512];         // their 26-neighbour sums at the leaf's voxels
    double t1[kPad * kPad * 8], t2[kPad * 8 * 8];
    for (size_t i = rg.begin(); i != rg.end(); ++i) {
      LeafT& leaf = *leaves[i];
      if (allMatter(d, leaf.origin(), 1)) continue;
      gather(d, leaf.origin(), dp);
      std::fill(ap, ap + kBox, openvdb::zeroVal<V>());
      gather(a, leaf.origin(), ap, dp);
      for (int q = 0; q < kBox; ++q) {
        const double w = dp[q] > 0.f ? double(dp[q]) : 0.0;
        const float* v = components(ap[q]);
        ch[0][q] = w;
        for (int k = 0; k < kC; ++k) ch[k + 1][q] = w * double(v[k]);
      }
      for (int k = 0; k <= kC; ++k) neighbourSums(ch[k], sums[k], t1, t2);
      for (auto on = leaf.cbeginValueOn(); on; ++on) {
        const openvdb::Index pos = on.pos();
        if (dp[padIndex(int(pos >> 6), int((pos >> 3) & 7), int(pos & 7))] > 0.f)
          continue;  // matter: the object's own value
        const double W = sums[0][pos];
        if (W > 0) {
          V mean;
          float* m = components(mean);
          for (int k = 0; k < kC; ++k) m[k] = float(sums[k + 1][pos] / W);
          leaf.setValueOnly(pos, mean);
          ++written[i];
        }
      }
    }
  });
  // A split leaf whose apron came out as the tile's value (a constant field beside
  // constant matter) is a tile again.
  for (const Coord& o : split) {
    const LeafT* leaf = attr.probeConstLeaf(o);
    V first;
    bool on = false;
    if (leaf && leaf->isConstant(first, on) && on) attr.addTile(1, o, first, true);
  }
  uint64_t total = 0;
  for (uint64_t w : written) total += w;
  return total;
}

}  // namespace

uint64_t extrapolateApron(FloatTree& attribute, const FloatTree& density) {
  return extrapolate(attribute, density);
}
uint64_t extrapolateApron(Vec3Tree& attribute, const FloatTree& density) {
  return extrapolate(attribute, density);
}

}  // namespace voxel
