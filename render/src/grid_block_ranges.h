// GridSource's block value ranges (private to the grid_*.cpp files of librender; OpenVDB
// types): for every 8^3 block B of a float grid's index space, the smallest and the
// largest value that a trilinear sample inside the cells of B (index coordinates in
// [8B, 8B + 8)) can read, i.e. the voxels 8B .. 8B + 8 on each axis, which reach into
// the blocks B + {0, 1}^3. The integrator's cell walk (render/src/sample_schedule.h)
// takes a block whose range is one value in one step (the optical depth is exact there
// for any step) and a block whose values are all zero not at all.
//
// Built once per grid from the leaves' own ranges (every value of the leaf, active or
// not) and, where a neighbour is not a leaf, the tile's or the background's value.
// Blocks no leaf reaches hold only tiles and background: the sampler reads their values
// through its accessor (rangeAt below does, given one).
#pragma once
#include <openvdb/openvdb.h>

#include <algorithm>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace render {

class BlockRanges {
 public:
  struct Range {
    float lo, hi;
  };

  explicit BlockRanges(const openvdb::FloatTree& tree) {
    using LeafT = openvdb::FloatTree::LeafNodeType;
    std::vector<const LeafT*> leaves;
    leaves.reserve(tree.leafCount());
    tree.getNodes(leaves);
    std::unordered_map<Key, Range, Hash> leafRange;
    leafRange.reserve(leaves.size() * 2);
    for (const LeafT* l : leaves) {
      const float* v = l->buffer().data();
      const auto mm = std::minmax_element(v, v + LeafT::SIZE);
      const openvdb::Coord o = l->origin();
      leafRange[key(o.x() >> 3, o.y() >> 3, o.z() >> 3)] = {*mm.first, *mm.second};
    }
    openvdb::tree::ValueAccessor<const openvdb::FloatTree> acc(tree);
    ranges_.reserve(leaves.size() * 8);
    for (const LeafT* l : leaves) {
      const openvdb::Coord o = l->origin();
      const int lx = o.x() >> 3, ly = o.y() >> 3, lz = o.z() >> 3;
      for (int q = 0; q < 8; ++q) {  // the blocks whose samples read this leaf
        const int bx = lx - (q & 1), by = ly - ((q >> 1) & 1), bz = lz - (q >> 2);
        const Key k = key(bx, by, bz);
        if (ranges_.count(k)) continue;
        Range r{INFINITY, -INFINITY};
        for (int n = 0; n < 8; ++n) {
          const int nx = bx + (n & 1), ny = by + ((n >> 1) & 1), nz = bz + (n >> 2);
          auto it = leafRange.find(key(nx, ny, nz));
          if (it != leafRange.end()) {
            r.lo = std::min(r.lo, it->second.lo);
            r.hi = std::max(r.hi, it->second.hi);
          } else {
            const float v = acc.getValue(openvdb::Coord(nx * 8, ny * 8, nz * 8));
            r.lo = std::min(r.lo, v);
            r.hi = std::max(r.hi, v);
          }
        }
        ranges_[k] = r;
      }
    }
  }

  // The range of block (bx, by, bz); blocks no leaf reaches from the accessor's values
  // of the eight blocks (tiles of 8^3 voxels or more hold one value per block).
  template <class Accessor>
  Range rangeAt(int bx, int by, int bz, Accessor& acc) const {
    auto it = ranges_.find(key(bx, by, bz));
    if (it != ranges_.end()) return it->second;
    Range r{INFINITY, -INFINITY};
    for (int n = 0; n < 8; ++n) {
      const float v = acc.getValue(
          openvdb::Coord((bx + (n & 1)) * 8, (by + ((n >> 1) & 1)) * 8, (bz + (n >> 2)) * 8));
      r.lo = std::min(r.lo, v);
      r.hi = std::max(r.hi, v);
    }
    return r;
  }

 private:
  struct Key {
    int x, y, z;
    bool operator==(const Key& o) const { return x == o.x && y == o.y && z == o.z; }
  };
  struct Hash {
    size_t operator()(const Key& k) const {
      uint64_t h = uint64_t(uint32_t(k.x)) * 0x9E3779B97F4A7C15ull;
      h ^= (uint64_t(uint32_t(k.y)) + 0x632BE59BD9B4E019ull + (h << 6) + (h >> 2));
      h ^= (uint64_t(uint32_t(k.z)) * 0xC2B2AE3D27D4EB4Full) + (h << 6) + (h >> 2);
      return size_t(h ^ (h >> 29));
    }
  };
  static Key key(int x, int y, int z) { return {x, y, z}; }
  std::unordered_map<Key, Range, Hash> ranges_;
};

}  // namespace render
