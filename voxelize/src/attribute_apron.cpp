// The apron of an attribute grid, extrapolated from matter (attribute_apron.h): step 4b
// of the voxeliser.
#include "attribute_apron.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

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
        // (the buffer's values read directly: LeafNode::getValue checks for delayed
        // loading at every call, 14% of fig1a's voxelisation)
        const V* buf = leaf ? leaf->buffer().data() : nullptr;
        // The part of block b inside the padded box, in b's local coordinates.
        const int x0 = bx < 0 ? 7 : 0, x1 = bx > 0 ? 0 : 7, y0 = by < 0 ? 7 : 0,
                  y1 = by > 0 ? 0 : 7, z0 = bz < 0 ? 7 : 0, z1 = bz > 0 ? 0 : 7;
        for (int x = x0; x <= x1; ++x)
          for (int y = y0; y <= y1; ++y)
            for (int z = z0; z <= z1; ++z) {
              const int i = padIndex(8 * bx + x, 8 * by + y, 8 * bz + z);
              if (!where || where[i] > 0.f)
                out[i] = buf ? buf[(x << 6) | (y << 3) | z] : tile;
            }
      }
}

// Accumulation in double, one value type at a time.
struct Sum1 {
  double s = 0;
  void add(float v, double w) { s += w * v; }
  float mean(double W) const { return float(s / W); }
};
struct Sum3 {
  double s[3] = {0, 0, 0};
  void add(const openvdb::Vec3s& v, double w) {
    for (int k = 0; k < 3; ++k) s[k] += w * v[k];
  }
  openvdb::Vec3s mean(double W) const {
    return openvdb::Vec3s(float(s[0] / W), float(s[1] / W), float(s[2] / W));
  }
};
template <class V> struct SumOf;
template <> struct SumOf<float> { using type = Sum1; };
template <> struct SumOf<openvdb::Vec3s> { using type = Sum3; };

template <class TreeT>
uint64_t extrapolate(TreeT& attr, const FloatTree& density) {
  using LeafT = typename TreeT::LeafNodeType;
  using V = typename TreeT::ValueType;
  using Sum = typename SumOf<V>::type;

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
  // 1 / |offset|^2 for 1, 2, 3 non-zero offsets (face, edge, corner neighbours).
  constexpr double kInvDist2[4] = {0.0, 1.0, 1.0 / 2, 1.0 / 3};
  tbb::parallel_for(tbb::blocked_range<size_t>(0, leaves.size(), 16),
                    [&](const tbb::blocked_range<size_t>& rg) {
    DensityAccessor d(density);
    openvdb::tree::ValueAccessor<const TreeT> a(attr);  // reads matter voxels only
    float dp[kPad * kPad * kPad];
    V ap[kPad * kPad * kPad];
    for (size_t i = rg.begin(); i != rg.end(); ++i) {
      LeafT& leaf = *leaves[i];
      if (allMatter(d, leaf.origin(), 1)) continue;
      gather(d, leaf.origin(), dp);
      gather(a, leaf.origin(), ap, dp);
      for (auto on = leaf.cbeginValueOn(); on; ++on) {
        const openvdb::Index pos = on.pos();
        const int x = int(pos >> 6), y = int((pos >> 3) & 7), z = int(pos & 7);
        if (dp[padIndex(x, y, z)] > 0.f) continue;  // matter: the object's own value
        Sum sum;
        double W = 0;
        for (int dx = -1; dx <= 1; ++dx)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dz = -1; dz <= 1; ++dz) {
              const int n = (dx != 0) + (dy != 0) + (dz != 0);
              const int q = padIndex(x + dx, y + dy, z + dz);
              if (n == 0 || !(dp[q] > 0.f)) continue;
              const double w = double(dp[q]) * kInvDist2[n];
              sum.add(ap[q], w);
              W += w;
            }
        if (W > 0) {
          leaf.setValueOnly(pos, sum.mean(W));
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
