// Step 4, for a stored scene field (voxelize --store-fields; private to voxelize/src):
// the field's own values as a float grid, found as the density is (density_topology.h,
// density_values.h) but unmapped and of either sign (DensityBuilder::raw): boxes where
// the field is provably exactly 0 are dropped, a voxel is active where it is not 0.
// Outside, the grid's background 0 is the field's own value, so a trilinear
// reconstruction across the edge of the support is the field's, and a transfer function
// applied after it (render --field) sees no false step there.
#pragma once
#include "lattice.h"
#include "part_plan.h"
#include "programs.h"
#include "reporting.h"
#include "voxel/voxelizer.h"

#include <cstdint>
#include <string>

namespace voxel {

struct StoredFieldGrid {
  FloatTree::Ptr tree;
  uint64_t evaluations = 0, intervals = 0;
  // Set when the field is not 0 on the index box's faces: outside the bounds the grid
  // reads 0 where the field does not (a step that render --field would see).
  std::string edgeWarning;
};

// `field` is the field compiled in the lattice's frame. Throws MemoryLimitError naming
// `name` when it needs more than `maxLeaves` leaves; NaNs go to `nans` under `name`.
// With an active `part`, only the boxes of its bricks and their halo are evaluated (the
// caller keeps the part's own bricks: brick_copy.h).
StoredFieldGrid buildStoredField(const std::string& name, const ProgPtr& field,
                                 const Geometry& geo, uint64_t maxLeaves, NanTracker& nans,
                                 const Options& opt, const PartPlan* part = nullptr);

}  // namespace voxel
