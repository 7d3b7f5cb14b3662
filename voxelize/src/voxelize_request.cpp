// settingsFor and runVoxelize (voxel/voxelize_request.h): the voxelize CLI's checks of
// its options, for every caller.
#include "voxel/voxelize_request.h"

namespace voxel {

VoxelizeSettings settingsFor(const VoxelizeRequest& r) {
  const auto opt = [&](const std::string& name) {
    return r.optionName ? r.optionName(name) : "--" + name;
  };
  VoxelizeSettings s;
  Options& o = s.options;
  o.resolution = r.resolution.value_or(128);
  o.voxelSize = r.voxelSize.value_or(0);
  o.half = r.half;
  o.threads = r.threads;
  o.quiet = r.quiet;
  o.allowNonFinite = r.allowNonFinite;
  o.sceneAxes = r.sceneAxes;
  o.maxMemoryBytes = r.maxMemoryBytes;
  s.byTolerance = r.tolerance.has_value();
  if (s.byTolerance && (r.resolution || r.voxelSize))
    throw VoxelizeError(opt("tolerance") + " chooses the voxel size; it cannot be combined with " +
                        (r.resolution ? opt("res") : opt("voxel-size")) +
                        " (give one or the other)");
  if (!s.byTolerance && r.maxResolution)
    throw VoxelizeError(opt("max-res") + " needs " + opt("tolerance"));
  s.tolerance.maxResolution = r.maxResolution.value_or(2048);
  if (s.byTolerance) s.tolerance.tolerance = *r.tolerance;
  if (r.voxelSize && !(*r.voxelSize > 0))
    throw VoxelizeError(opt("voxel-size") + " must be positive, got " + std::to_string(*r.voxelSize));
  if (!r.voxelSize && o.resolution <= 0)
    throw VoxelizeError(opt("res") + " must be a positive number of voxels, got " +
                        std::to_string(o.resolution));
  if (r.threads < 0) throw VoxelizeError(opt("threads") + " must be >= 0");
  if (r.threads > 4096) {  // harmless to clamp: more threads than work only wait
    if (r.warn) r.warn(opt("threads") + " " + std::to_string(r.threads) + " clamped to 4096");
    o.threads = 4096;
  }
  if (r.partCount != 0) {
    if (r.partCount < 0 || r.partIndex < 0 || r.partIndex >= r.partCount)
      throw VoxelizeError(opt("brick") + " " + std::to_string(r.partIndex) + "/" +
                          std::to_string(r.partCount) + " is out of range: parts are numbered 0 to N-1");
    if (s.byTolerance)
      throw VoxelizeError(opt("brick") + " cannot be combined with " + opt("tolerance") +
                          " (the search for the voxel size needs the whole; give --res)");
    o.partIndex = r.partIndex;
    o.partCount = r.partCount;
    o.partPlanPath = r.partPlanPath;
  } else if (!r.partPlanPath.empty()) {
    throw VoxelizeError(opt("brick-plan") + " needs " + opt("brick"));
  }
  if (r.bounds) {
    for (int d = 0; d < 3; ++d) {
      o.boundsMin[d] = (*r.bounds)[d];
      o.boundsMax[d] = (*r.bounds)[d + 3];
    }
    o.hasBounds = true;
  }
  if (r.fields) {
    for (const std::string& f : *r.fields)
      if (!f.empty()) o.fields.push_back(f);
    if (o.fields.empty()) throw VoxelizeError(opt("fields") + " is empty");
  }
  for (const std::string& f : r.storedFields)
    if (!f.empty()) o.storedFields.push_back(f);
  return s;
}

ToleranceStats runVoxelize(const field::Scene& scene, const VoxelizeSettings& s,
                           const std::string& outPath) {
  if (s.byTolerance) return voxelizeToTolerance(scene, s.options, s.tolerance, outPath);
  ToleranceStats ts;
  ts.stats = voxelizeScene(scene, s.options, outPath);
  return ts;
}

}  // namespace voxel
