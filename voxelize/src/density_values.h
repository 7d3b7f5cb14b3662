// Step 3 of the voxeliser (voxelizer.cpp): the density's values (private to
// voxelize/src). The topology's leaves are filled in parallel with the batch evaluator
// (one per thread and tape), 512 points per call, after the 4^3 sub-boxes where the
// opacity is provably 0 are dropped; a voxel is active where O > 0 and holds
// sigma = opacityToDensity(O, Delta) (fileio/grid_contract.h), or, for a stored field,
// active where F != 0 and holds F. The tiles go in as
// they are.
#pragma once
#include "density_topology.h"
#include "reporting.h"
#include "voxel/voxelizer.h"

#include <cstdint>

namespace voxel {

struct DensityValues {
  FloatTree::Ptr tree;
  uint64_t evaluations = 0;  // point evaluations
  uint64_t intervals = 0;    // sub-box interval evaluations
};

// Consumes dc.leaves (cleared on return). With `rawField` (a DensityBuilder::raw
// topology: stored_field.h) the values are the field's own, a voxel active where it
// is not 0, and the progress stage and NaN reports are named for it.
DensityValues fillDensity(DensityCollect& dc, const Geometry& geo, double delta,
                          NanTracker& nans, const Options& opt, const char* rawField = nullptr);

}  // namespace voxel
