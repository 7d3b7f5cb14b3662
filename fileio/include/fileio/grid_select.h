// Choosing grids in a file by name, when names may repeat (OpenVDB allows several grids
// of one name in a file; Houdini and vdb_tool write such files). Every tool's grid option
// (`render --grid`, `volume("x.vdb", grid = ...)`, `vdbtools diff --grid`, `vdbtools
// convert --grid`) takes a selector:
//
//   NAME     the first grid of that name, in file order
//   NAME#K   the K-th grid of that name, counted from 0 (NAME#0 is NAME)
//   #K       the K-th grid of the file, whatever its name
//
// and messages and `vdbtools info` label a grid whose name repeats as NAME#K.
// OpenVDB types: include only from translation units that already use OpenVDB.
#pragma once
#include <openvdb/openvdb.h>

#include <cstddef>
#include <string>

namespace fileio {

// "density", or "density#1" for the second grid named density.
std::string gridLabel(const openvdb::GridPtrVec& grids, std::size_t index);
// "'a' (float), 'b' (vec3s), 'b#1' (float)", or "none".
std::string gridList(const openvdb::GridPtrVec& grids);

// True when `selector` has the NAME#K or #K form (so it cannot be a plain name).
bool isIndexedSelector(const std::string& selector);

// The index in `grids` of the grid `selector` names, or SIZE_MAX when there is none.
// Throws std::runtime_error for a malformed selector ("density#x", "#-1").
std::size_t findGrid(const openvdb::GridPtrVec& grids, const std::string& selector);

// The same, throwing "'path': no grid 'sel'; the file has <gridList>" when none.
openvdb::GridBase::Ptr selectGrid(const openvdb::GridPtrVec& grids, const std::string& selector,
                                  const std::string& path);

}  // namespace fileio
