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
//    trilinear interpolation never mixes in unsampled values. The apron voxels (O = 0)
//    of the colour and of every attribute but `geometry` hold the density-weighted mean
//    of their neighbours in matter, not the scene's field (on a CVG tie another
//    object's), so plain trilinear clients such as Blender show no fringe of it.
//  - One shared linear transform with cubic voxels of size h: voxel (i, j, k) has its
//    centre at scene (i*h, j*h, k*h) (OpenVDB's convention: index coordinates are voxel
//    centres; the scene's origin is a voxel centre) and covers [(i-1/2)h, (i+1/2)h] etc.
//    The index box is every voxel whose cell meets the bounds. The file's world is the
//    scene turned so that its up axis is +Z (Blender's up): the transform is the scale
//    followed by that signed permutation of the axes (fileio/scene_axes.h), recorded in
//    the metadata; Options::sceneAxes keeps the scene's axes.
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
  // Scene `field`s written too, each as a float grid of its name holding the field's own
  // values (not a transfer function's output) wherever it is not 0; the background, 0,
  // is its value elsewhere, so a trilinear reconstruction is the field's across the edge
  // of its support: render --field NAME=FILE classifies after reconstruction.
  std::vector<std::string> storedFields;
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
  // Write the grids in the scene's own axes. By default the scene's up axis (its
  // camera's `up`, snapped to the nearest axis) is turned onto the file's +Z, Blender's
  // up (fileio/scene_axes.h); the rotation is recorded and undone by our readers.
  bool sceneAxes = false;
  // partCount > 0: only part partIndex of partCount (voxelize --brick i/N): the bricks
  // dealt to it, before the apron, in full float, with the part's metadata; merged by
  // mergePartFiles (voxel/voxelize_parts.h, which describes parts).
  int partIndex = 0, partCount = 0;
  // With partCount > 0: write the deal to this file (CSV: every brick's origin, its
  // estimated cost and its part; voxelize --brick-plan), "" none.
  std::string partPlanPath;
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
  // Other warnings, a line each (a stored field not 0 at the edge of the bounds).
  std::vector<std::string> warnings;
  // The file's axes against the scene's ("file +x = scene +x, file +y = scene -z, ...").
  std::string axes;
};

// The field names a scene can write: "density", "color" (if red/green/blue set), and
// each other set attribute. Used for the default of Options::fields and for errors.
std::vector<std::string> availableFields(const field::Scene& scene);

// Bounds of the region where the scene's opacity may be non-zero, by interval analysis
// over an octree (conservative). Throws VoxelizeError when the opacity is not provably
// zero outside a finite box. Returns false when the opacity is provably zero everywhere.
bool deriveBounds(const field::Scene& scene, double lo[3], double hi[3]);

// Voxelise `scene` and write `outPath` atomically (temporary file in the same directory,
// then rename; on error or SIGINT/TERM/HUP/QUIT the temporary file is removed). Throws
// VoxelizeError (bad input) or field::SceneError; never leaves `outPath` half-written.
Stats voxelizeScene(const field::Scene& scene, const Options& options,
                    const std::string& outPath);

// A human-readable multi-line summary of `stats` (for the CLI).
std::string formatSummary(const Stats& stats);

// --- voxelising to an error (voxelize --tolerance; tolerance.cpp, reconstruction_error.h)
//
// The reconstruction error of a voxelisation: the live fields against what the renderer's
// indirect path reconstructs from the grids (render/src/grid_sampler.cpp), at
// deterministic hashed points spread uniformly over the cells of the density's active
// leaves and tiles (clipped to the box between the outermost voxel centres):
//  - "opacity": |O_live - O_grid| with O_live clamped to [0, kMaxOpacity] and O_grid =
//    densityToOpacity(trilinear density) (fileio/grid_contract.h), over the samples
//    where either is > 0 (matter; empty-on-both samples are exact and not counted).
//    Measured when the density grid is written. A view grid (density_primary, ...) is
//    measured the same way under its own name.
//  - the colour ("color": the largest of |dr|, |dg|, |db|) and every other attribute
//    grid: |A_live - A_grid| with A_grid the density-weighted trilinear interpolation the
//    renderer uses (plain trilinear where the 8 voxels hold no density), over the samples
//    where O_live > 0, in the attribute's own units.
//  - with stored fields (Options::storedFields) only they are measured (what render
//    --field reads; the other grids come with the chosen voxel size): |F_live - F_grid|,
//    plain trilinear, over every sample, in the field's own units.
// With --half the voxel values are rounded to half first, as the file stores them.
struct ErrorStats {
  std::string quantity;    // "opacity", "color", or the attribute grid's name
  uint64_t samples = 0;    // samples counted (in matter)
  double rms = 0, p99 = 0, max = 0;
};

struct ToleranceOptions {
  // The criterion: the RMS reconstruction error of every measured quantity <= tolerance.
  double tolerance = 0;
  int startResolution = 64;   // voxels along the longest side of the bounds, first level
  int maxResolution = 2048;   // the finest level tried
  uint64_t samples = uint64_t(1) << 18;  // sample points per measurement
  uint64_t seed = 0x5eed5eedULL;
  // Progress lines (one per level, no newline); null: none.
  std::function<void(const std::string&)> log;
};

struct ToleranceLevel {
  int resolution = 0;
  double voxelSize = 0;
  std::vector<ErrorStats> errors;
  double seconds = 0;          // building and measuring this level
  uint64_t memoryBytes = 0;
};

struct ToleranceStats {
  Stats stats;                  // of the grids written (the last level kept)
  double tolerance = 0;
  bool met = false;             // every measured quantity's RMS <= tolerance
  std::string capReason;        // when !met: why the refinement stopped
  std::vector<ToleranceLevel> levels;  // in the order built
  std::vector<ErrorStats> errors;      // of the grids written
  double seconds = 0;           // the whole search, the write included
};

// Chooses the voxel size so that the reconstruction error (above) of every measured
// quantity has an RMS <= topt.tolerance and writes those grids (see tolerance.cpp for
// the refinement). options.resolution / voxelSize are ignored. When the tolerance is not
// met by maxResolution or within the memory limit, the finest grid built is written and
// the result says so (met = false, capReason). Throws VoxelizeError for a tolerance that
// is not a finite number > 0, below 1e-6 (float grids), or that would need a resolution
// beyond 4 x maxResolution by the observed convergence (nothing written then).
ToleranceStats voxelizeToTolerance(const field::Scene& scene, const Options& options,
                                   const ToleranceOptions& topt, const std::string& outPath);

// Re-measures a file written by voxelize (its grids, bounds and voxel size) against the
// scene's live fields, with `samples` points from `seed`. `options` supplies the fields
// (as for voxelizeScene) and `half`.
std::vector<ErrorStats> measureFileError(const field::Scene& scene, const Options& options,
                                         const std::string& vdbPath, uint64_t samples,
                                         uint64_t seed);

// The summary's lines on the search and the achieved error (for the CLI).
std::string formatToleranceSummary(const ToleranceStats& stats);

}  // namespace voxel
