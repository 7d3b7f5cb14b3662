// The axes of voxelize's files (issue 16): grids are written so that Blender, whose up
// axis is +Z, shows the scene upright. The scene's up axis (the coordinate axis nearest
// its camera's `up`; +Y by default, as in every bundled scene) is turned onto the file's
// +Z by the smallest rotation that does it, a signed permutation of the axes, so the
// grids stay axis-aligned and the rotation is exact in floating point:
//
//     scene up   file = M scene (column vectors)       scene up   file = M scene
//     +y         (x, -z, y)   (+90 deg about x)        -y         (x, z, -y)
//     +z         (x, y, z)    (none)                   -z         (x, -y, -z)
//     +x         (-z, y, x)   (-90 deg about y)        -x         (z, y, -x)
//
// +Y up is the glTF importer's convention: a Y-up scene's front (+z) faces Blender's -Y,
// its front view. The rotation is composed into every grid's transform (index -> scene
// -> file world) and recorded in the metadata (grid_contract.h: kMetaSceneToFile, the
// matrix, kMetaSceneUp, kMetaAxes, a sentence); `voxelize --scene-axes` writes the
// identity instead. Our readers (the renderer's GridSource, volume("x.vdb") datasets,
// `vdbtools diff`) undo it, so they see the scene's own coordinates whichever way a file
// was written. OpenVDB types: include only from translation units that already use
// OpenVDB.
#pragma once
#include <openvdb/openvdb.h>

#include <string>

namespace fileio {

// A signed permutation of the axes: file[i] = sign[i] * scene[axis[i]].
struct SceneAxes {
  int axis[3] = {0, 1, 2};
  int sign[3] = {1, 1, 1};
  bool identity() const;
  // The scene's up axis, the one this maps onto the file's +Z: (0, 1, 0) for +Y.
  openvdb::Vec3d sceneUp() const;
  // A scene point or direction in the file's axes: file[i] = sign[i] * scene[axis[i]].
  openvdb::Vec3d toFile(const openvdb::Vec3d& scene) const;
  // OpenVDB's row-vector form: file = scene * matrix() (the transpose of M above).
  openvdb::Mat4d matrix() const;
  // "file +x = scene +x, file +y = scene -z, file +z = scene +y".
  std::string describe() const;
};

// The rotation for a scene whose camera has `up` (any non-zero vector; its largest
// component chooses the axis, ties to the earlier of x, y, z). A zero or non-finite
// vector is taken as +Y.
SceneAxes sceneAxesForUp(const double up[3]);

// Composes the rotation into the transforms of `grids` (each distinct transform once,
// whether the grids share one or not).
void applySceneAxes(openvdb::GridPtrVec& grids, const SceneAxes& axes);

// Records `axes` in `meta` (kMetaSceneToFile, kMetaSceneUp, kMetaAxes).
void writeSceneAxes(openvdb::MetaMap& meta, const SceneAxes& axes);

// The axes recorded on a grid (its own metadata, else the file's `fileMeta`, may be
// null). False when neither has kMetaSceneToFile (third-party files, files written
// before the key, which are in scene axes); throws std::runtime_error naming `path` and
// the grid when the recorded matrix is not a signed permutation.
bool readSceneAxes(const openvdb::GridBase& grid, const openvdb::MetaMap* fileMeta,
                   const std::string& path, SceneAxes& out);

// Undoes the recorded rotation of every grid that has one, so the grids' transforms map
// index to the scene's coordinates (for axis-aligned grids the original map type comes
// back exactly: a voxelize file read this way has the transform voxelize built).
// Returns whether any grid has a record; `axes` (may be null) receives the first one.
bool undoSceneAxes(openvdb::GridPtrVec& grids, const openvdb::MetaMap* fileMeta,
                   const std::string& path, SceneAxes* axes = nullptr);

}  // namespace fileio
