// Copying a tree's nodes brick by brick (private to voxelize/src; OpenVDB types): the
// leaves and active tiles whose origin lies in a brick `keep` accepts (part_plan.h),
// copied into another tree with the same background. A part's grids are its bricks'
// nodes of the grids it built (voxelize_parts.h), and merging adds each part's nodes to
// one tree. The trees the voxeliser builds hold nothing else (inactive tiles are the
// background; internal nodes exist only above leaves and tiles), so a tree copied this
// way from disjoint parts is the original node for node: the same internal nodes,
// leaves, tiles, values and memory.
#pragma once
#include "part_plan.h"

#include <openvdb/openvdb.h>

namespace voxel {

// Adds src's leaves and active tiles in bricks `keep(brickOrigin)` accepts to dst.
template <class TreeT, class Keep>
void copyBricks(const TreeT& src, TreeT& dst, Keep&& keep) {
  using LeafT = typename TreeT::LeafNodeType;
  for (auto it = src.cbeginLeaf(); it; ++it)
    if (keep(brickOf(it->origin()))) dst.addLeaf(new LeafT(*it));
  auto t = src.cbeginValueOn();
  t.setMaxDepth(TreeT::ValueOnCIter::LEAF_DEPTH - 1);
  for (; t; ++t) {
    const openvdb::CoordBBox bb = t.getBoundingBox();
    if (keep(brickOf(bb.min()))) dst.addTile(t.getLevel(), bb.min(), t.getValue(), true);
  }
}

// A new tree (src's background) of src's nodes in the bricks `keep` accepts.
template <class TreeT, class Keep>
typename TreeT::Ptr copyOfBricks(const TreeT& src, Keep&& keep) {
  auto out = std::make_shared<TreeT>(src.background());
  copyBricks(src, *out, keep);
  return out;
}

}  // namespace voxel
