// Hierarchical DDA over a grid's active topology (empty-space skipping for GridSource).
// Private to librender's OpenVDB translation units: it includes OpenVDB.
//
// The topology is a mask tree in *block* index space (one block = one 8^3 leaf of the
// density grid), marking every block in which a trilinear sample may read a visible
// voxel: a sample at index position p reads the voxels floor(p) and floor(p) + 1 on each
// axis, so a visible leaf at block B affects the blocks B - 1 and B on each axis. The
// walker steps a ray from one node to the next at the coarsest level that is uniform
// there (root tiles of 4096 blocks, internal tiles of 128 and 8 blocks, single blocks),
// so empty space costs one step per empty node, and reports the runs of marked blocks
// as intervals of the world-space ray parameter.
#pragma once
#include "render/field_source.h"

#include <openvdb/openvdb.h>

#include <memory>
#include <vector>

namespace render {

class TreeDda {
 public:
  // Marks blocks from the density's leaves and tiles for which `visible(value)` holds
  // for some active value (leaf voxels, or the tile's value).
  template <class Visible>
  TreeDda(const openvdb::FloatGrid& density, Visible&& visible);

  std::unique_ptr<SpanWalker> makeWalker() const;
  double occupiedFraction() const { return fraction_; }
  const openvdb::math::Transform& transform() const { return *xf_; }
  const openvdb::MaskTree& blocks() const { return *blocks_; }

  // The marked blocks as a dense array over their bounding box (when it has at most
  // kMaxDense blocks): one byte per block, and one per group of 4^3 blocks (none, some
  // or all of its blocks marked; a group that reaches outside the box counts as partial),
  // so the walker finds a block with an index computation instead of a tree descent and
  // steps over an empty or a full group at once.
  struct Dense {
    enum : unsigned char { kEmpty = 0, kPartial = 1, kFull = 2 };
    int lo[3] = {0, 0, 0}, n[3] = {0, 0, 0};  // blocks [lo, lo + n)
    int glo[3] = {0, 0, 0}, gn[3] = {0, 0, 0};  // groups (block >> 2)
    std::vector<unsigned char> block, group;
    bool empty() const { return block.empty(); }
  };
  static constexpr size_t kMaxDense = size_t(1) << 24;
  const Dense& dense() const { return dense_; }

 private:
  void finish(const openvdb::CoordBBox& voxelBox);
  openvdb::MaskTree::Ptr blocks_;
  openvdb::math::Transform::ConstPtr xf_;
  double fraction_ = 0;
  Dense dense_;
};

template <class Visible>
TreeDda::TreeDda(const openvdb::FloatGrid& density, Visible&& visible)
    : blocks_(std::make_shared<openvdb::MaskTree>(false)),
      xf_(density.transform().copy()) {
  openvdb::tree::ValueAccessor<openvdb::MaskTree> acc(*blocks_);
  for (auto it = density.tree().cbeginLeaf(); it; ++it) {
    bool any = false;
    for (auto v = it->cbeginValueOn(); v && !any; ++v) any = visible(*v);
    if (!any) continue;
    const openvdb::Coord o = it->origin();
    const openvdb::Coord b(o.x() >> 3, o.y() >> 3, o.z() >> 3);
    for (int q = 0; q < 8; ++q) acc.setValueOn(b.offsetBy(-(q & 1), -((q >> 1) & 1), -(q >> 2)));
  }
  auto it = density.tree().cbeginValueOn();
  it.setMaxDepth(openvdb::FloatTree::ValueOnCIter::LEAF_DEPTH - 1);
  for (; it; ++it) {
    if (!visible(*it)) continue;
    openvdb::CoordBBox bb;
    it.getBoundingBox(bb);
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
      blocks_->fill(openvdb::CoordBBox(lo, hi), true, true);
    }
  }
  finish(density.evalActiveVoxelBoundingBox());
}

}  // namespace render
