// The bricks of a voxelisation in parts and their deal to the parts (voxel/voxelize_parts.h;
// private to voxelize/src). A brick is a kTaskSize^3 box of index space (128^3: a lower
// internal node of the 5-4-3 tree). The bricks are the density recursion's tasks and the
// tiles its serial top emits (density_topology.h), so every part finds the same list.
// The bricks next to those (26-neighbours: outside the index box or pruned by the top
// pass) are bricks too, of cost 1: the attribute support's dilation reaches one voxel
// into them. Each brick's cost is estimated by the interval pass over its 32^3 sub-boxes
// with the brick's program: 1 + (sub-boxes where the opacity may be > 0 and is not constant) x
// (program length). The bricks, in Morton order of their index, are dealt as
// contiguous runs of equal cost: brick k, with the cost c before it, goes to part
// floor((2c + cost_k) N / (2 total)), integer arithmetic, the same on every machine.
#pragma once
#include "density_topology.h"
#include "lattice.h"

#include <cstdint>
#include <string>
#include <vector>

namespace voxel {

constexpr int kBrickSize = kTaskSize;

inline Coord brickOf(const Coord& c) {
  return Coord(c[0] & ~(kBrickSize - 1), c[1] & ~(kBrickSize - 1), c[2] & ~(kBrickSize - 1));
}

struct PartPlan {
  int index = 0, count = 0;      // count 0: the whole voxelisation (no parts)
  std::vector<Coord> bricks;     // every brick, in deal (Morton) order
  std::vector<uint64_t> costs;   // bricks[i]'s estimated cost
  std::vector<int> owner;        // bricks[i]'s part
  std::vector<Coord> own;        // this part's bricks, sorted

  bool active() const { return count > 0; }
  // Whether the brick with origin b (a multiple of kBrickSize) is this part's.
  bool ownsBrick(const Coord& b) const;
  // Whether voxel c lies in one of this part's bricks (always, without parts).
  bool owns(const Coord& c) const { return !active() || ownsBrick(brickOf(c)); }
  // Whether the brick b is this part's or one of their 26 neighbours.
  bool nearOwn(const Coord& b) const;
  // Whether the box [lo, lo + size) (inside one brick) meets one of this part's bricks
  // grown by one voxel: the density the dilation of the part's support reads.
  bool inHalo(const Coord& lo, int size) const;
};

// The plan of part `index` of `count` from the serial top of the density recursion
// (`top`: its tasks and tiles; density_topology.h). Costs are estimated in parallel.
PartPlan planParts(const DensityCollect& top, const Geometry& geo, int index, int count);

// The deal as CSV (brick_x,brick_y,brick_z,cost,part; one row per brick in deal order),
// written atomically to `path`. Throws VoxelizeError naming the file.
void writePartPlan(const PartPlan& plan, const std::string& path);

}  // namespace voxel
