// Test support that needs grids (fieldvol_vdb_tests only; the core tests stay free of
// OpenVDB): a scene voxelised to a temporary file and opened as a GridSource, a grid
// written and opened as one.
#pragma once
#include "field/scene.h"
#include "render/grid_source.h"
#include "voxel/voxelizer.h"

#include <openvdb/openvdb.h>

#include <memory>
#include <string>

namespace testsupport {

// The scene voxelised with `options` (made quiet) to a temporary file, opened as a
// GridSource with `gridOptions` (its fallback, if any, owned by the caller); the file
// is removed again. `stats`, when given, receives the voxeliser's statistics.
std::unique_ptr<render::GridSource> voxeliseToGrids(const field::Scene& sc, voxel::Options options,
                                                    const render::GridSourceOptions& gridOptions,
                                                    voxel::Stats* stats = nullptr);

// A GridSource over `grid` alone, written to a temporary file (removed again).
std::unique_ptr<render::GridSource> gridSourceOf(const openvdb::FloatGrid& grid);

}  // namespace testsupport
