// The reconstruction error of built grids against the live fields (private to
// voxelize/src; the definition of each quantity is in voxel/voxelizer.h, "voxelising to an
// error"). Used by `voxelize --tolerance` (tolerance.cpp) on every level it builds and by
// measureFileError on a written file.
//
// Sampling: the regions are the cells of the density's active leaves (8^3 voxel cells)
// and of its active tiles, clipped to the box between the outermost voxel centres of the
// index box (beyond them the reconstruction reads voxels the voxeliser never samples);
// region r gets floor(N v_r / V) or one more sample (a hashed draw on its fraction), N the
// sample budget, v_r its volume, V their sum, so the points are uniform over the active region. Each point is
// splitmix64(seed, region origin, sample index): the same points for any thread count and
// iteration order, and a different seed gives an independent set. Cells of inactive
// leaves are not sampled (matter the grid misses within half a voxel of its support).
// Statistics over the counted samples, summed in sample order: RMS, 99th percentile (the
// ceil(0.99 n)-th smallest) and max.
#pragma once
#include "field_plan.h"
#include "lattice.h"
#include "programs.h"
#include "voxel/voxelizer.h"

#include <openvdb/openvdb.h>

#include <cstdint>
#include <vector>

namespace voxel {

struct BuiltGrids;

struct MeasureTarget {
  const Geometry* geo = nullptr;   // the lattice; the programs are compiled in its frame
  double delta = 0;                // the sampling distance of the density mapping
  const FloatTree* density = nullptr;  // the support of the samples
  ProgPtr opacity;                 // the live opacity any class of rays sees
  bool measureOpacity = true;      // the density grid is written
  struct Attr {
    const Plan* plan;              // Plan::Float or Plan::Color, programs compiled
    openvdb::GridBase::ConstPtr grid;  // its grid (FloatGrid or Vec3SGrid)
  };
  std::vector<Attr> attrs;
  bool half = false;               // round voxel values to half first
};

// The target of grids just built (every attribute grid of the plan).
MeasureTarget measureTargetOf(const BuiltGrids& built, const Options& opt);

// One ErrorStats per quantity: "opacity" first (if measured), then the plan's order.
std::vector<ErrorStats> measureReconstructionError(const MeasureTarget& target,
                                                   uint64_t samples, uint64_t seed);

}  // namespace voxel
