// `vdbtools bench`: the speed-against-error report of the direct and indirect paths.
//
// A converged reference (direct path, step Delta/8, 16 spp, exact shadow rays) is
// rendered first; then the direct path at steps Delta/2, Delta, 2 Delta, 4 Delta and the
// indirect path (voxelised in-process, rendered from the grids with the live scene as
// the fallback for what the grids lack, as `render --volume` does) at grid resolutions
// x steps. Each row is timed (voxelise and render separately) and scored against the
// reference (RMSE and PSNR of the premultiplied RGB, vdbtools::compareImages).
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace vdbtools {

struct BenchOptions {
  std::string scenePath;
  std::string outDir;
  std::vector<std::string> sets;  // name=value scene parameter overrides
  int width = 128, height = 128;
  int spp = 4;                    // samples per pixel of the measured renders
  int referenceSpp = 16;
  double referenceStepFactor = 0.125;               // reference step / Delta
  std::vector<double> directSteps{0.5, 1, 2, 4};    // in units of Delta
  std::vector<int> resolutions{64, 128, 256};       // voxels along the longest side
  std::vector<double> indirectSteps{1, 2};          // in units of Delta
  int threads = 0;                                  // 0: all cores
  std::function<void(const std::string&)> log;      // progress lines (may be empty)
};

struct BenchRow {
  std::string path;        // "reference", "direct" or "indirect"
  int resolution = 0;      // indirect only
  double stepFactor = 0;   // step / Delta
  double step = 0;         // world units
  double voxelizeSeconds = 0, renderSeconds = 0;
  double rmse = 0, psnr = 0;
  uint64_t memoryBytes = 0;  // indirect: in-memory size of the grids
};

struct BenchResult {
  double delta = 0;
  std::vector<BenchRow> rows;   // reference first
  bool plotted = false;         // error-vs-time.png written
  std::string plotMessage;      // why not, when not
};

// Writes outDir/report.csv, outDir/report.md and (when gnuplot is installed)
// outDir/error-vs-time.png, each through a temporary file and a rename. Creates outDir
// if needed. Throws std::runtime_error (or field::SceneError) on bad input.
BenchResult runBench(const BenchOptions& options);

}  // namespace vdbtools
