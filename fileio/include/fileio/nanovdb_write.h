// Writing grids as a NanoVDB file (.nvdb), atomically (atomic_write.h): `voxelize -o
// X.nvdb` and `vdbtools convert IN.vdb OUT.nvdb`, through NanoVDB's own converter
// (nanovdb::openToNanoVDB) and writer (nanovdb::io::writeGrids, uncompressed). Optional
// at build time (cmake/nanovdb.cmake): without NanoVDB's headers every function here
// that writes refuses with "built without NanoVDB support". nanovdb_write.cpp is the
// one translation unit that includes NanoVDB.
//
// What a .nvdb keeps of each grid: its name, value type (float, vec3s, double, int32,
// int64, bool, mask, ...), class (fog volume, level set, ...), transform, active voxels
// and tiles with their values, and NanoVDB's own statistics (value range, bounding
// box) and checksum. What it cannot carry is lost: the file metadata (voxelize's
// fieldvol_* keys: scene, params, sampling distance, opacity mapping, bounds, axes
// (fieldvol_axes, _scene_to_file, _scene_up: the rotation itself is in the transform,
// which is kept), the view (fieldvol_view: the camera and lights the Blender add-on
// sets up), tolerance) and each grid's own metadata (fieldvol_attribute_apron,
// creator, ...); half-float storage (values are written as 32-bit floats) and
// OpenVDB's compression.
//
// OpenVDB types: include only from translation units that already use OpenVDB.
#pragma once
#include <openvdb/openvdb.h>

#include <string>

namespace fileio {

// Whether `path` names a NanoVDB file: it ends with ".nvdb" (any case).
bool isNanoVdbPath(const std::string& path);

// Whether this build can write .nvdb files.
bool nanoVdbSupported();

// Throws std::runtime_error "'PATH': cannot write NanoVDB (.nvdb): built without
// NanoVDB support (...)" when !nanoVdbSupported().
void checkNanoVdbSupported(const std::string& path);

// Converts every grid of `grids` to NanoVDB, in order, and writes them to `outPath`
// atomically. Throws std::runtime_error ("cannot write 'outPath': ...") naming a grid
// whose type NanoVDB has no equivalent for, or when built without NanoVDB support;
// `outPath` is then untouched.
void writeNanoVdbAtomically(const openvdb::GridPtrVec& grids, const std::string& outPath);

}  // namespace fileio
