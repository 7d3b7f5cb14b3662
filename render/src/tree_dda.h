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

 private:
  void finish(const openvdb::CoordBBox& voxelBox);
  openvdb::MaskTree::Ptr blocks_;
  openvdb::math::Transform::ConstPtr xf_;
  double fraction_ = 0;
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
    blocks_->fill(openvdb::CoordBBox(lo, hi), true, true);
  }
  finish(density.evalActiveVoxelBoundingBox());
}

}  // namespace render
