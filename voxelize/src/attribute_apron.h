// Step 4b of the voxeliser (voxelizer.cpp): the apron of an attribute grid extrapolated
// from the matter next to it (private to voxelize/src). The apron is the attribute
// support's voxels outside matter (density <= 0), each within one voxel of matter: the
// voxels a plain trilinear reconstruction (Blender, Houdini, vdb_render, NanoVDB's
// samplers) reads at points where the density is > 0. The scene's field there is
// whatever CVG gives outside every object (on a union's tie, the first operand's
// attribute), so a plain trilinear client would show a fringe of another object's
// colour at every boundary. Each apron voxel instead gets the mean of its 26 neighbours
// that hold matter (density > 0), weighted by density / |offset|^2, so it continues the
// matter beside it, mostly the densest and nearest. Matter voxels (any density > 0,
// however low) keep their values: they are the object's own field, and they are all our
// renderer's density-weighted interpolation reads.
//
// Every apron voxel depends only on matter voxels, which the pass never writes (and it
// reads nothing else of other leaves), so the leaves are filled in parallel with the
// same bits for any thread count and order.
// Active tiles of the attribute grid over matter (the density's tiles, and leaves
// whose voxels all hold matter) are left as they are; apron voxels next to them read
// their constant. A tile over apron too (the dilation of the support prunes every leaf
// it fills into a tile, e.g. a slab 6 voxels thick in a leaf 8 wide) is split into
// leaves first, and made a tile again where its values came out all the same.
#pragma once
#include "lattice.h"

#include <cstdint>

namespace voxel {

// The number of apron voxels written (those with a matter neighbour; an apron voxel with
// none, possible only where an active density voxel holds 0, keeps its value).
uint64_t extrapolateApron(FloatTree& attribute, const FloatTree& density);
uint64_t extrapolateApron(Vec3Tree& attribute, const FloatTree& density);

}  // namespace voxel
