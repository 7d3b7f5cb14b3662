// Step 4 of the voxeliser (voxelizer.cpp): the grids of the field plan, in its order,
// on one transform (private to voxelize/src). The density as a FOG_VOLUME; the colour
// and the other attributes (attributes.h) on the attribute support: the density
// topology (tiles included) dilated by one voxel (26-neighbourhood, tiles preserved),
// so trilinear interpolation never reads an unsampled voxel; their apron extrapolated
// from matter (attribute_apron.h) except for the geometry and the view grids, each
// grid's choice in its metadata (fileio/grid_contract.h, kMetaAttributeApron). A stored
// scene field where it is not 0 instead (stored_field.h).
// A part (part_plan.h) keeps its bricks' nodes only (brick_copy.h): the density it was
// given reaches one leaf beyond them, so its bricks' share of the dilated support is the
// whole run's; the apron is left to the merge (voxel/voxelize_parts.h), and a density
// the plan leaves out is kept as kPartDensityGrid for it.
#pragma once
#include "field_plan.h"
#include "lattice.h"
#include "part_plan.h"
#include "reporting.h"
#include "voxel/voxelizer.h"

#include <openvdb/openvdb.h>

#include <cstdint>
#include <string>
#include <vector>

namespace voxel {

struct AssembledGrids {
  openvdb::GridPtrVec grids;     // named, with the transform and half storage set
  std::vector<GridStats> stats;  // in the same order
  uint64_t intervals = 0;        // interval evaluations of the attributes (stored fields' too)
  FloatTree::Ptr density;        // a part's density (its bricks); null without parts
  std::vector<std::string> warnings;  // a stored field not 0 on the bounds' faces
};

// The counts and memory of `grid` (a float or vec3s grid) into gs.
void countGrid(const openvdb::GridBase& grid, GridStats& gs);

AssembledGrids assembleGrids(const std::vector<Plan>& plans, const FloatTree::Ptr& density,
                             uint64_t densityEvals, const Geometry& geo, NanTracker& nans,
                             const Options& opt, const PartPlan& part = PartPlan(),
                             uint64_t maxLeaves = UINT64_MAX);

}  // namespace voxel
