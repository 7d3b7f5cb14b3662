// The voxeliser's two halves (private to voxelize/src), split so that `voxelize
// --tolerance` (tolerance.cpp) can build the grids at several resolutions, measure them
// (reconstruction_error.h) and write only the one it keeps: buildGrids runs steps 0-4
// of voxelizer.cpp (checks, bounds, lattice, topology, values, attributes) and keeps
// what the measurement needs (the lattice, the live programs in its local frame, the
// plan); writeGrids is step 5 (metadata, atomic write) and the statistics.
#pragma once
#include "field_plan.h"
#include "lattice.h"
#include "part_plan.h"
#include "programs.h"
#include "voxel/voxelizer.h"

#include <openvdb/openvdb.h>

#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace voxel {

// The voxeliser refused a voxel size because the grids would exceed the memory limit
// (--max-memory). The refinement loop of --tolerance catches it and keeps the finest
// grid that fitted; voxelize without --tolerance reports it like any VoxelizeError.
class MemoryLimitError : public VoxelizeError {
 public:
  using VoxelizeError::VoxelizeError;
};

struct BuiltGrids {
  openvdb::GridPtrVec grids;  // the plan's grids, in its order (named, transform set)
  std::vector<Plan> plans;    // plans[i] made grids[i]; programs in geo's local frame
  FloatTree::Ptr density;     // the density's tree (built even when not written)
  ProgPtr opacity;            // the live opacity any class of rays sees, in geo's frame
  Geometry geo;
  double delta = 0;           // the scene's sampling distance
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};  // the bounds
  double extent = 0;          // their longest side
  bool empty = false;         // opacity provably 0 everywhere
  Stats stats;                // everything but the time of the write
  PartPlan part;              // a part's bricks (voxel/voxelize_parts.h); inactive: the whole
  openvdb::MetaMap partMeta;  // a part's metadata (fileio/grid_contract.h, kMetaPart*)
  double startSeconds = 0;    // steady-clock time buildGrids began (for Stats::seconds)
};

// The memory limit in bytes: opt.maxMemoryBytes, or half the physical RAM.
uint64_t memoryLimit(const Options& opt);

// The lattice of voxel size h over the bounds [lo, hi] and its local frame (voxelizer.cpp,
// step 1): what buildGrids uses, for re-measuring a written file on the same lattice.
Geometry latticeFor(const double lo[3], const double hi[3], double h);

// `node` compiled in g's local frame (x -> x' + origin); `memo` is shared by the fields
// of one frame.
ProgPtr compileInFrame(const field::Scene& scene, const Geometry& g,
                       std::unordered_map<field::NodeId, field::NodeId>& memo, field::NodeId node);

// Unless opt.skipWrite: the output path is writable and is not the scene, else a
// VoxelizeError naming it (before any work).
void checkOutputPath(const field::Scene& scene, const Options& opt, const std::string& outPath);

// Steps 0-4. The output path is checked (writable, not the scene) unless
// opt.skipWrite; `suggestResolution`: when over the memory limit, search for a
// resolution that fits and name it in the MemoryLimitError (several topology passes).
BuiltGrids buildGrids(const field::Scene& scene, const Options& opt, const std::string& outPath,
                      bool suggestResolution = true);

// Step 5: the file (unless opt.skipWrite), with built.partMeta and `extraMeta` added to the file's and
// every grid's metadata (the file's also into *metaOut, when given); returns the
// statistics with the total time.
Stats writeGrids(BuiltGrids& built, const field::Scene& scene, const Options& opt,
                 const std::string& outPath, const openvdb::MetaMap& extraMeta = openvdb::MetaMap(),
                 openvdb::MetaMap* metaOut = nullptr);

}  // namespace voxel
