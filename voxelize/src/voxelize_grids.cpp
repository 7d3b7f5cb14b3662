// voxelizeToGrids (voxel/voxelize_grids.h): buildGrids and writeGrids (build.h) with the
// write skipped, the grids kept.
#include "voxel/voxelize_grids.h"

#include "build.h"

namespace voxel {

VoxelizedGrids voxelizeToGrids(const field::Scene& scene, const Options& options) {
  Options opt = options;
  opt.skipWrite = true;
  BuiltGrids b = buildGrids(scene, opt, std::string());
  VoxelizedGrids out;
  // The file's axes and every grid's metadata, as for the file; nothing written.
  out.stats = writeGrids(b, scene, opt, std::string(), openvdb::MetaMap(), &out.metadata);
  out.grids = std::move(b.grids);
  return out;
}

}  // namespace voxel
