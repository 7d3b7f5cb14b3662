// Step 2 of the voxeliser (voxelizer.cpp): the density's topology, top-down over an
// octree of index space aligned to the VDB tree, interval-pruned (private to
// voxelize/src). Boxes where the opacity is provably 0 are dropped, boxes where it is
// constant within the tolerance become active tiles, and 8^3 boxes become leaf work
// items carrying the program shortened for them (a short program for the leaf itself,
// a longer one for its 16^3 box: density_topology.cpp). The boxes of kTaskSize voxels
// are the parallel tasks; the recursion stops as soon as the leaf count exceeds
// maxLeaves.
// top() is the serial part above the tasks (every part of a voxelisation in parts runs
// it: part_plan.h), runTasks() the tasks, all of them or a part's: its own bricks whole,
// its neighbours' only where they meet its bricks grown by one voxel (the density the
// dilation of its attribute support reads), the boxes elsewhere skipped unevaluated.
#pragma once
#include "lattice.h"
#include "programs.h"

#include <atomic>
#include <cstdint>
#include <utility>
#include <vector>

namespace voxel {

struct PartPlan;  // part_plan.h

constexpr int kTaskSize = 128;  // parallel tasks of the density recursion

struct DensityLeafItem {
  Coord origin;
  ProgPtr prog;
  bool mayBeZero;  // the leaf's interval includes 0: prune its 4^3 sub-boxes first
};

struct DensityCollect {
  std::vector<DensityLeafItem> leaves;
  std::vector<ValuedTile<float>> tiles;
  std::vector<std::pair<Coord, ProgPtr>> tasks;  // boxes of kTaskSize
  uint64_t intervals = 0;
};

struct DensityBuilder {
  const Geometry& geo;
  double delta;
  double tol;
  uint64_t maxLeaves;
  // A stored field's topology (stored_field.h) instead of the density's: the program
  // is the field itself, of either sign; boxes where it is provably exactly 0 are
  // dropped, tiles hold its value unmapped.
  bool raw = false;
  std::atomic<uint64_t> leafCount{0};
  std::atomic<bool> aborted{false};

  void recurse(const Coord& lo, int size, const ProgPtr& prog, DensityCollect& out,
               bool collectTasks, const PartPlan* halo = nullptr);
  // The serial part: the tasks (boxes of kTaskSize) and the tiles above them.
  DensityCollect top(const ProgPtr& root);
  // The tasks of `top` in parallel, their leaves and tiles added to it (tasks cleared);
  // with `part`, only the part's bricks and, restricted to its halo, their neighbours
  // (its tiles above the tasks too).
  void runTasks(DensityCollect& top, const PartPlan* part = nullptr);
  // The whole topology: top() then runTasks().
  DensityCollect run(const ProgPtr& root);
};

}  // namespace voxel
