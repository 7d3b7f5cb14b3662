// Hierarchical DDA over a grid's active topology (empty-space skipping for GridSource).
// Private to librender's OpenVDB translation units: it includes OpenVDB.
//
// A sample at index position p reads the voxels floor(p) and floor(p) + 1 on each axis,
// so the space marked is where a sample may read a visible voxel. Usually that is a
// dense hierarchy of 4^3-voxel cells (TreeDda::Dense). For grids whose active box is
// too large for it, a mask tree in *block* index space (one block = one 8^3 leaf of the
// density grid): a visible leaf at block B marks the blocks B - 1 and B on each axis.
// Either walker steps a ray from one node to the next at the coarsest level that is
// uniform there (supergroups, groups, cells; or root tiles of 4096 blocks, internal
// tiles of 128 and 8 blocks, single blocks), so empty space costs one step per empty
// node, and reports the runs of marked space as intervals of the world-space ray
// parameter.
#pragma once
#include "render/field_source.h"

#include <openvdb/openvdb.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace render {

class TreeDda {
 public:
  // Marks the space in which a trilinear sample may read a voxel for which
  // `visible(value)` holds (an active voxel, or an active tile's value).
  template <class Visible>
  TreeDda(const openvdb::FloatGrid& density, Visible&& visible);

  std::unique_ptr<SpanWalker> makeWalker() const;
  double occupiedFraction() const { return fraction_; }
  const openvdb::math::Transform& transform() const { return *xf_; }
  const openvdb::MaskTree& blocks() const { return *blocks_; }

  // The marks as a dense hierarchy over their bounding box, when it has at most
  // kMaxDense cells: cells of 2^shift voxels per axis (4 voxels, or 8 for large grids)
  // marked where a trilinear sample may read a visible voxel (a sample in cell c reads
  // the voxels c S .. c S + S, so a visible voxel v marks the cells v >> shift and
  // (v - 1) >> shift on each axis); above them groups of 4^3 cells and supergroups of
  // 4^3 groups, each with none, some or all of its cells marked (a node that reaches
  // outside the box counts as partial). The walker finds a cell with index computations
  // instead of a tree descent, and steps over an empty or a full group or supergroup at
  // once. Cells finer than the 8^3 leaves skip the empty parts of the leaves that hold
  // a surface: a ray entering such a leaf no longer samples its empty corner.
  struct Dense {
    enum : unsigned char { kEmpty = 0, kPartial = 1, kFull = 2 };
    struct Level {
      int lo[3] = {0, 0, 0}, n[3] = {0, 0, 0};  // nodes [lo, lo + n) at this level
      std::vector<unsigned char> v;              // cells: 0/1; groups: kEmpty/kPartial/kFull
      size_t index(int x, int y, int z) const {  // x, y, z relative to lo
        return (size_t(x) * unsigned(n[1]) + unsigned(y)) * unsigned(n[2]) + unsigned(z);
      }
    };
    int shift = 2;
    Level level[3];  // cells, groups (cell >> 2), supergroups (cell >> 4)
    bool empty() const { return level[0].v.empty(); }
  };
  static constexpr size_t kMaxDense = size_t(1) << 24;
  const Dense& dense() const { return dense_; }

 private:
  // Dense form: sized from the active voxels' box (false: too large, use the tree).
  bool initDense(const openvdb::CoordBBox& voxelBox);
  // Marks the cells that leaf `origin`'s visible voxels reach; bits[x] holds the visible
  // voxels of the leaf's slice x (bit (y << 3) | z). Safe to call concurrently.
  void markLeaf(const openvdb::Coord& origin, const uint64_t bits[8]);
  void markTile(const openvdb::CoordBBox& voxels);  // a visible tile's voxels
  void finishDense();  // groups, supergroups and the occupied fraction
  void finish(const openvdb::CoordBBox& voxelBox);  // the block tree's fraction
  openvdb::MaskTree::Ptr blocks_;
  openvdb::math::Transform::ConstPtr xf_;
  double fraction_ = 0;
  Dense dense_;
};

template <class Visible>
TreeDda::TreeDda(const openvdb::FloatGrid& density, Visible&& visible)
    : blocks_(std::make_shared<openvdb::MaskTree>(false)),
      xf_(density.transform().copy()) {
  const openvdb::CoordBBox voxelBox = density.evalActiveVoxelBoundingBox();
  if (voxelBox.empty()) return;
  auto tiles = [&](auto&& mark) {  // visible active tiles above the leaves
    auto it = density.tree().cbeginValueOn();
    it.setMaxDepth(openvdb::FloatTree::ValueOnCIter::LEAF_DEPTH - 1);
    for (; it; ++it) {
      if (!visible(*it)) continue;
      openvdb::CoordBBox bb;
      it.getBoundingBox(bb);
      mark(bb);
    }
  };
  if (initDense(voxelBox)) {
    using LeafT = openvdb::FloatTree::LeafNodeType;
    std::vector<const LeafT*> leaves;
    leaves.reserve(density.tree().leafCount());
    density.tree().getNodes(leaves);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, leaves.size(), 64),
                      [&](const tbb::blocked_range<size_t>& r) {
                        for (size_t l = r.begin(); l < r.end(); ++l) {
                          const LeafT& leaf = *leaves[l];
                          const float* buf = leaf.buffer().data();
                          uint64_t bits[8];
                          bool any = false;
                          for (int x = 0; x < 8; ++x) {
                            uint64_t on = leaf.getValueMask().template getWord<uint64_t>(x), vis = 0;
                            for (; on; on &= on - 1) {
                              const int b = __builtin_ctzll(on);
                              if (visible(buf[(x << 6) | b])) vis |= uint64_t(1) << b;
                            }
                            bits[x] = vis;
                            any |= vis != 0;
                          }
                          if (any) markLeaf(leaf.origin(), bits);
                        }
                      });
    tiles([&](const openvdb::CoordBBox& bb) { markTile(bb); });
    finishDense();
    return;
  }
  // Too large for the dense form: a mask tree of 8^3-voxel blocks for the tree walker.
  openvdb::tree::ValueAccessor<openvdb::MaskTree> acc(*blocks_);
  for (auto it = density.tree().cbeginLeaf(); it; ++it) {
    bool any = false;
    for (auto v = it->cbeginValueOn(); v && !any; ++v) any = visible(*v);
    if (!any) continue;
    const openvdb::Coord o = it->origin();
    const openvdb::Coord b(o.x() >> 3, o.y() >> 3, o.z() >> 3);
    for (int q = 0; q < 8; ++q) acc.setValueOn(b.offsetBy(-(q & 1), -((q >> 1) & 1), -(q >> 2)));
  }
  tiles([&](const openvdb::CoordBBox& bb) {
    // blocks of voxels min - 1 .. max (arithmetic shift: floor division by 8)
    openvdb::Coord lo((bb.min().x() - 1) >> 3, (bb.min().y() - 1) >> 3, (bb.min().z() - 1) >> 3);
    openvdb::Coord hi(bb.max().x() >> 3, bb.max().y() >> 3, bb.max().z() >> 3);
    // Small tiles (8^3 voxels: 2^3 blocks) block by block: fill() clears every accessor
    // registered with the tree on each call.
    if (int64_t(hi.x() - lo.x() + 1) * (hi.y() - lo.y() + 1) * (hi.z() - lo.z() + 1) <= 64) {
      for (int x = lo.x(); x <= hi.x(); ++x)
        for (int y = lo.y(); y <= hi.y(); ++y)
          for (int z = lo.z(); z <= hi.z(); ++z) acc.setValueOn(openvdb::Coord(x, y, z));
    } else {
      // Larger tiles (128^3 voxels = 16^3 blocks, root tiles of 4096^3 = 512^3) have
      // the box rounded outward to the mask tree's leaves (8 blocks) or, for root
      // tiles, its internal nodes (128 blocks), so that fill() sets tiles and never
      // makes leaves along the one-block margin: marking a little more is only
      // conservative (empty blocks cost the cell walk nothing), while the exact margin
      // of 4096 root tiles over 65536^3 voxels made 10 GB of mask leaves (issue 15).
      const int a = hi.x() - lo.x() + 1 >= 512 ? 128 : 8;
      auto down = [a](int v) { return v >= 0 ? v / a * a : -((-v + a - 1) / a) * a; };
      for (int k = 0; k < 3; ++k) {
        lo[k] = down(lo[k]);
        hi[k] = down(hi[k]) + a - 1;
      }
      blocks_->fill(openvdb::CoordBBox(lo, hi), true, true);
    }
  });
  blocks_->prune();  // fills that together cover a node leave it a tile
  finish(voxelBox);
}

}  // namespace render
