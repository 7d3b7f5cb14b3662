// Voxelising to grids in memory: the grids voxelizeScene would write (the same values,
// names, transform and metadata), handed to the caller instead of a file. For callers
// that pass them on (the Python module gives them to pyopenvdb). Includes OpenVDB.
#pragma once
#include "voxel/voxelizer.h"

#include <openvdb/openvdb.h>

namespace voxel {

struct VoxelizedGrids {
  openvdb::GridPtrVec grids;  // in file order: density first, then color, attributes
  openvdb::MetaMap metadata;  // the file-level metadata voxelizeScene writes
  Stats stats;
};

// Throws as voxelizeScene does (options.skipWrite is implied; there is no output path).
VoxelizedGrids voxelizeToGrids(const field::Scene& scene, const Options& options);

}  // namespace voxel
