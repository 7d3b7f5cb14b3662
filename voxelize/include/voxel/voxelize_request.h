// A voxelisation as its callers ask for it: the voxelize CLI's options as values
// (VoxelizeRequest), checked and turned into the voxeliser's Options (and, with a
// tolerance, its ToleranceOptions) in one place, so that the `voxelize` CLI and the
// Python module (python/src/voxelize.cpp) voxelise alike from the same options. Parsing
// option text (bounds, byte sizes, lists) stays with the callers. No OpenVDB types.
#pragma once
#include "voxel/voxelizer.h"

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace voxel {

// Each member is one option of `voxelize` (its name in the comment); std::optional: not
// given, the default.
struct VoxelizeRequest {
  std::optional<int> resolution;        // --res (default 128)
  std::optional<double> voxelSize;      // --voxel-size
  std::optional<double> tolerance;      // --tolerance E (any double: checked by the library)
  std::optional<int> maxResolution;     // --max-res (default 2048; needs --tolerance)
  std::optional<std::array<double, 6>> bounds;  // --bounds x0,y0,z0,x1,y1,z1
  std::optional<std::vector<std::string>> fields;  // --fields (given: not empty)
  std::vector<std::string> storedFields;  // --store-fields
  bool half = false;                    // --half
  int threads = 0;                      // --threads (0: all cores)
  uint64_t maxMemoryBytes = 0;          // --max-memory (0: half the RAM)
  bool allowNonFinite = false;          // --allow-nonfinite
  bool sceneAxes = false;               // --scene-axes
  int partIndex = 0, partCount = 0;     // --brick i/N (partCount 0: not given)
  std::string partPlanPath;             // --brick-plan FILE (needs --brick)
  bool quiet = false;                   // --quiet
  // How an error names an option, given its CLI name without dashes ("voxel-size"):
  // "--voxel-size" by default; the Python module names its keyword.
  std::function<std::string(const std::string&)> optionName;
  // Called with each warning as it arises (a clamped thread count). Null: not shown.
  std::function<void(const std::string&)> warn;
};

// The checked request: what voxelizeScene or, with byTolerance, voxelizeToTolerance take.
struct VoxelizeSettings {
  Options options;
  bool byTolerance = false;
  ToleranceOptions tolerance;  // with byTolerance
};

// Throws VoxelizeError naming the option for combinations and values the voxeliser
// cannot mean (--tolerance with --res or --voxel-size, --max-res without --tolerance, a
// voxel size or resolution that is not positive, negative threads, empty fields, a part
// out of range or with --tolerance).
VoxelizeSettings settingsFor(const VoxelizeRequest& request);

// Runs settings as the voxelize CLI does: voxelizeToTolerance when byTolerance (its
// ToleranceStats), else voxelizeScene (its Stats in .stats).
ToleranceStats runVoxelize(const field::Scene& scene, const VoxelizeSettings& settings,
                           const std::string& outPath);

}  // namespace voxel
