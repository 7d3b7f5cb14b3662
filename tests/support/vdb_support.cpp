// Test support that needs grids (vdb_support.h).
#include "vdb_support.h"

#include "temp_file.h"

namespace testsupport {

std::unique_ptr<render::GridSource> voxeliseToGrids(const field::Scene& sc, voxel::Options options,
                                                    const render::GridSourceOptions& gridOptions,
                                                    voxel::Stats* stats) {
  static int count = 0;
  TempFile file("grids_" + std::to_string(count++) + ".vdb");
  options.quiet = true;
  voxel::Stats st = voxel::voxelizeScene(sc, options, file.path);
  if (stats) *stats = st;
  return std::make_unique<render::GridSource>(file.path, gridOptions);
}

std::unique_ptr<render::GridSource> gridSourceOf(const openvdb::FloatGrid& grid) {
  static int count = 0;
  TempFile file("grid_" + std::to_string(count++) + ".vdb");
  openvdb::io::File(file.path).write({grid.copyGrid()});
  return std::make_unique<render::GridSource>(file.path, render::GridSourceOptions());
}

}  // namespace testsupport
