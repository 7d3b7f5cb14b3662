// Grids handed to pyopenvdb (Debian's python3-openvdb) in memory: the one place that
// speaks Boost.Python (pyopenvdb_bridge.cpp). Safe because both modules run the same
// libopenvdb.so.10 and libboost_python (one converter registry), so a pyopenvdb grid
// object can own a grid this module made: the grid is shared, not copied.
#pragma once
#include <Python.h>

#include <openvdb/Grid.h>

namespace fieldvol_py {

// Whether this build can hand grids to pyopenvdb (FIELDVOL_HAVE_PYOPENVDB).
bool canMakePyopenvdbGrids();

// A new reference to a pyopenvdb FloatGrid / Vec3SGrid sharing `grid`, or nullptr with
// a Python error set (pyopenvdb not importable, another grid type). Needs the GIL.
PyObject* toPyopenvdb(const openvdb::GridBase::Ptr& grid);

}  // namespace fieldvol_py
