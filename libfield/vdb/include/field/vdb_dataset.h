// OpenVDB grids as datasets (volume("file.vdb", grid = "density") in a scene): float
// grids as scalar fields, Vec3 grids as three component fields, sampled in the grid's
// own transform (non-cubic voxels included) with nearest, trilinear or tricubic
// reconstruction; the interval rule takes the value range of a region from per-leaf and
// per-block min/max tables over the tree, so empty space in a grid is skipped like
// empty space in an expression, and that of a box of a few voxels from the voxels (for
// trilinear: the interpolant's exact range), so a ray segment's bisection sees the field
// along it. The grid's background is the value outside. A file
// voxelize wrote is sampled in the axes of the scene it came from (the rotation onto
// Blender's Z-up, fileio/scene_axes.h, undone).
//
// The only translation unit of this library includes OpenVDB; this header does not.
#pragma once
#include "field/dataset_loader.h"

namespace field {

// Registers ".vdb" with loadDataset (idempotent; call once at tool start-up).
void registerVdbDatasetLoader();

// The loader itself: throws VolumeFileError naming the file and, for a missing grid,
// the grids that exist.
std::vector<DatasetPtr> loadVdbDataset(const std::string& path, const DatasetOptions& options);

}  // namespace field
