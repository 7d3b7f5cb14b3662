// Checks on grids read from a file, shared by every reader (the renderer's GridSource,
// `vdbtools diff`): points grids recognised, and NaN / inf
// values, either refused (naming the file, the grid and the first bad voxel) or replaced
// by zero with a count for the reader's warning. OpenVDB types:
// include only from translation units that already use OpenVDB.
#pragma once
#include <openvdb/openvdb.h>

#include <cstdint>
#include <string>

namespace fileio {

// An OpenVDB points grid (no voxel values to sample).
bool isPointsGrid(const openvdb::GridBase& g);


// Throws std::runtime_error "'path': grid 'G' holds a non-finite value (v) at voxel
// (i, j, k); <refusal>" for the first NaN or inf among the active values. Leaf buffers
// are scanned in parallel (which also loads a delay-loaded file's leaves); tiles
// through a value iterator that stops above the leaves.
void checkFinite(const openvdb::FloatGrid& grid, const std::string& path, const char* refusal);
void checkFinite(const openvdb::Vec3SGrid& grid, const std::string& path, const char* refusal);

// Replaces every non-finite value, active or not (an inactive NaN in a leaf still reaches
// trilinear interpolation), in leaves, tiles and the background, by zero. Returns how
// many there were (not counting the inactive copies of a non-finite background) and the
// first (lowest leaf, then lowest offset), for a warning.
struct NonFinite {
  uint64_t count = 0;
  bool background = false;  // the background was non-finite
  openvdb::Coord first;
  std::string describe(const std::string& path, const std::string& grid) const;
};
NonFinite zeroNonFinite(openvdb::FloatGrid& grid);
NonFinite zeroNonFinite(openvdb::Vec3SGrid& grid);

}  // namespace fileio
