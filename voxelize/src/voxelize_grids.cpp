// voxelizeToGrids (voxel/voxelize_grids.h): buildGrids and writeGrids (build.h) with the
// write skipped, the grids kept.
#include "voxel/voxelize_grids.h"

#include "build.h"
#include "file_metadata.h"

namespace voxel {

VoxelizedGrids voxelizeToGrids(const field::Scene& scene, const Options& options) {
  Options opt = options;
  opt.skipWrite = true;
  BuiltGrids b = buildGrids(scene, opt, std::string());
  VoxelizedGrids out;
  out.stats = writeGrids(b, scene, opt, std::string());  // stamps every grid's metadata
  out.metadata = fileMetadata(scene, b.delta, b.stats.resolution, b.geo.h, b.lo, b.hi);
  out.grids = std::move(b.grids);
  return out;
}

}  // namespace voxel
