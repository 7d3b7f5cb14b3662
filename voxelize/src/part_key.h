// Which voxelisation a part belongs to (voxel/voxelize_parts.h; private to
// voxelize/src): a 64-bit FNV-1a hash, as 16 hex digits, of the text of every scene file
// read (the top-level file and its includes), the names and sizes of the data files it
// read, the final params, and the options that change the grids (resolution or voxel
// size, bounds, fields, --half, --scene-axes, the tile tolerance, --allow-nonfinite) and
// the part count. Parts whose keys differ are refused by merge.
#pragma once
#include "voxel/voxelizer.h"

#include <string>

namespace voxel {

std::string partKey(const field::Scene& scene, const Options& options);

}  // namespace voxel
