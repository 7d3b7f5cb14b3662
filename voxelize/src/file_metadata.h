// Step 5 of the voxeliser (voxelizer.cpp): the metadata of a file voxelize writes,
// under the grid contract's keys (fileio/grid_contract.h): the scene and its params,
// Delta and the density mapping with its cap, the lattice (resolution, voxel size,
// bounds, voxel centres), the file's axes' view of the scene (camera, lights) for other
// clients. Private to voxelize/src.
#pragma once
#include "field/scene.h"
#include "fileio/scene_axes.h"

#include <openvdb/openvdb.h>

#include <string>

namespace voxel {

// The file-level metadata (with OpenVDB's "creator").
openvdb::MetaMap fileMetadata(const field::Scene& scene, double delta, int resolution,
                              double voxelSize, const double lo[3], const double hi[3]);
// The scene's camera, lights, background and image size in the file's axes, as JSON
// (grid_contract.h, kMetaView).
std::string viewDescription(const field::Scene& scene, const fileio::SceneAxes& axes);
// Every grid gets the same keys, and the creator as its own.
void stampGrids(openvdb::GridPtrVec& grids, const openvdb::MetaMap& meta);

}  // namespace voxel
