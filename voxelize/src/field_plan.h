// Step 0 of the voxeliser (voxelizer.cpp): which grids to write and from which fields
// (private to voxelize/src). The grid contract's names (fileio/grid_contract.h): the
// density from the opacity any class of rays sees, a view grid per class where the
// scene's effect flags make it differ, the colour from red/green/blue (defaults for
// unset components), every other attribute under its own name.
#pragma once
#include "programs.h"
#include "voxel/voxelizer.h"

#include "field/dag.h"

#include <string>
#include <vector>

namespace voxel {

struct AttrSpec {
  std::string name;                 // grid name
  std::vector<std::string> fields;  // component field names (for messages)
  std::vector<field::NodeId> nodes; // kNoNode: constant component
  std::vector<ProgPtr> progs;       // compiled from `nodes` in the local frame; null: constant
  std::vector<float> constants;     // value of constant components
};

struct Plan {
  std::string name;
  enum Kind { Density, Float, Color } kind;
  AttrSpec spec;
  // A stored scene field (Options::storedFields): a Float grid of the field's own values
  // where it is not 0 (stored_field.h), not on the density's support.
  bool stored = false;
};

// The plans for `opt.fields` (every field the scene sets when empty; "opacity" is the
// density), duplicates dropped, in order, then those of `opt.storedFields`. The programs are left to the caller (they
// are compiled in the lattice's local frame). Throws VoxelizeError for a field the scene
// does not set, listing those it does, and for a stored field the scene does not
// declare or whose name is taken by another grid.
std::vector<Plan> planFields(const field::Scene& scene, const Options& opt);

}  // namespace voxel
