// Step 4 of the voxeliser (voxelizer.cpp): an attribute grid on the attribute support
// (the density topology dilated by one voxel, tiles kept), private to voxelize/src. The
// support's tiles are interval-checked for constancy (else split down to leaves), its
// leaves grouped by kBlockSize^3 block; the programs are shortened top-down over an
// octree of the boxes that hold leaves, aligned to the VDB tree (above the blocks
// serially from each 4096^3 root box down to 128, then per block in parallel: 64, 32,
// 16 and each leaf), each box from its parent's program; constant
// leaves need no samples, other leaves are evaluated at their active voxels only. With
// `matterOnly` (the density, for a grid whose apron is extrapolated afterwards,
// attribute_apron.h), only at those that hold matter (density > 0): the apron voxels are
// active and hold the background until the extrapolation sets them.
#pragma once
#include "field_plan.h"
#include "lattice.h"
#include "programs.h"
#include "reporting.h"
#include "voxel/voxelizer.h"

#include <cstdint>
#include <string>
#include <vector>

namespace voxel {

constexpr int kBlockSize = 64;  // attribute leaves are grouped (and programs shortened) per block

template <class TreeT>
struct AttrResult {
  typename TreeT::Ptr tree;
  uint64_t evaluations = 0;  // point evaluations (summed over components / K)
  uint64_t intervals = 0;
};

// A float attribute (one component) or the colour (three).
AttrResult<FloatTree> buildFloatAttribute(const AttrSpec& spec, const MaskTree& mask,
                                          const Geometry& geo, double tol, NanTracker& nans,
                                          const Options& opt, const FloatTree* matterOnly = nullptr);
AttrResult<Vec3Tree> buildColorAttribute(const AttrSpec& spec, const MaskTree& mask,
                                         const Geometry& geo, double tol, NanTracker& nans,
                                         const Options& opt, const FloatTree* matterOnly = nullptr);

}  // namespace voxel
