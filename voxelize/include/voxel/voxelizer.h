// voxelize: sample a scene onto sparse OpenVDB grids (the indirect path).
//
// No OpenVDB types here, so other tools include this cheaply.
//
// Grid layout (see voxelizer.cpp for the algorithm):
//  - `density`: float, FOG_VOLUME, background 0: extinction per world unit,
//    opacityToDensity(O, Delta) (fileio/grid_contract.h, which names every grid and
//    metadata key below). Active where O > 0.
//  - `color`: Vec3s from red/green/blue (defaults for unset components), written when the
//    scene sets any of them; other set attributes as float grids under their own names.
//    Attributes are sampled where O > 0 plus a one-voxel apron (26-neighbourhood), so
//    trilinear interpolation never mixes in unsampled values.
//  - One shared linear transform with cubic voxels of size h: voxel (i, j, k) has its
//    centre at world (i*h, j*h, k*h) (OpenVDB's convention: index coordinates are voxel
//    centres; the world origin is a voxel centre) and covers [(i-1/2)h, (i+1/2)h] etc.
//    The index box is every voxel whose cell meets the bounds.
//  - Far from the world origin (the bounds' centre farther than 16 times their longest
//    side) the fields are evaluated in a local frame centred on a voxel near the bounds'
//    centre, so float coordinates keep the object's detail; the grids and their
//    transform are the same world lattice either way.
#pragma once
#include "field/scene.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace voxel {

// Every input error (bad resolution, bounds, field names, unwritable output, NaN, memory).
class VoxelizeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Options {
  int resolution = 128;          // voxels along the longest side of the bounds (if voxelSize == 0)
  double voxelSize = 0.0;        // > 0: use this voxel size instead of `resolution`
  bool hasBounds = false;        // explicit bounds (else: scene's, else interval analysis)
  double boundsMin[3] = {0, 0, 0}, boundsMax[3] = {0, 0, 0};
  std::vector<std::string> fields;  // empty: exactly the fields the scene sets
  bool half = false;             // store float grids as half in the file
  int threads = 0;               // 0: all cores
  uint64_t maxMemoryBytes = 0;   // 0: half of the physical RAM
  bool quiet = false;
  // A field whose interval over a region is narrower than this (in the field's own
  // units) is written as a constant active tile there.
  double tileTolerance = 1e-6;
  // Non-finite values (NaN/inf produced by an expression) are an error by default; with
  // this set they are replaced (NaN -> 0, +-inf -> +-FLT_MAX) and only reported.
  bool allowNonFinite = false;
  // Benchmarks: build the grids and the statistics, write nothing (outPath is ignored).
  bool skipWrite = false;
  // Called from worker threads, serialised, at most a few hundred times:
  // (stage name, fraction done in [0, 1]).
  std::function<void(const char* stage, double fraction)> progress;
};

struct NonFiniteReport {
  std::string field;   // e.g. "density" (from opacity), "red", "temperature"
  uint64_t count = 0;  // replaced values
  double x = 0, y = 0, z = 0;  // world position of one of them
  std::string replacement;     // what was written instead
};

struct GridStats {
  std::string name;
  std::string type;  // "float" or "vec3s"
  uint64_t activeVoxels = 0;  // including voxels of active tiles
  uint64_t activeTiles = 0;
  uint64_t leaves = 0;
  uint64_t evaluations = 0;   // points at which this grid's field(s) were evaluated
  uint64_t memoryBytes = 0;
};

struct Stats {
  std::vector<GridStats> grids;     // in file order
  uint64_t activeVoxels = 0;        // sum over grids
  uint64_t activeTiles = 0;
  uint64_t memoryBytes = 0;         // in-memory size of the grids
  uint64_t estimatedBytes = 0;      // the estimate made before the work
  uint64_t fieldEvaluations = 0;    // point evaluations, all grids
  uint64_t intervalEvaluations = 0; // box evaluations
  double evaluationsPerActiveVoxel = 0;  // fieldEvaluations / activeVoxels
  double densityEvaluationsPerActiveVoxel = 0;
  double seconds = 0;
  double voxelSize = 0;
  int resolution = 0;               // voxels along the longest side of the bounds
  double boundsMin[3] = {0, 0, 0}, boundsMax[3] = {0, 0, 0};
  int indexMin[3] = {0, 0, 0}, indexMax[3] = {0, 0, 0};  // inclusive
  // Origin (world) of the local frame the fields were evaluated in: (0, 0, 0) unless
  // the bounds lie far from the world origin (voxelizer.cpp, step 1).
  double localOrigin[3] = {0, 0, 0};
  std::vector<NonFiniteReport> nonFinite;
};

// The field names a scene can write: "density", "color" (if red/green/blue set), and
// each other set attribute. Used for the default of Options::fields and for errors.
std::vector<std::string> availableFields(const field::Scene& scene);

// Bounds of the region where the scene's opacity may be non-zero, by interval analysis
// over an octree (conservative). Throws VoxelizeError when the opacity is not provably
// zero outside a finite box. Returns false when the opacity is provably zero everywhere.
bool deriveBounds(const field::Scene& scene, double lo[3], double hi[3]);

// Voxelise `scene` and write `outPath` atomically (temporary file in the same directory,
// then rename; on error or SIGINT/SIGTERM the temporary file is removed). Throws
// VoxelizeError (bad input) or field::SceneError; never leaves `outPath` half-written.
Stats voxelizeScene(const field::Scene& scene, const Options& options,
                    const std::string& outPath);

// A human-readable multi-line summary of `stats` (for the CLI).
std::string formatSummary(const Stats& stats);

}  // namespace voxel
