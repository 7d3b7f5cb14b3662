// The rendering policy (render_policy.h): step, shadow and framing defaults per input
// kind.
#include "render/render_policy.h"

#include "render/scene_setup.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cmath>
#include <stdexcept>
#include <string>

namespace render {

InputKind inputKind(const std::string& input, const std::string& volume) {
  // ".vdb" in any case (a file from a case-insensitive file system: "X.VDB").
  const std::string ext = ".vdb";
  bool vdb = input.size() >= ext.size();
  for (size_t i = 0; vdb && i < ext.size(); ++i)
    vdb = std::tolower(static_cast<unsigned char>(input[input.size() - ext.size() + i])) == ext[i];
  if (vdb) return InputKind::GridFile;
  return volume.empty() ? InputKind::Scene : InputKind::SceneGrids;
}

void applyStepPolicy(InputKind kind, const InputScales& scales, const StepRequest& request,
                     IntegratorSettings& settings) {
  const bool gridFile = kind == InputKind::GridFile;
  settings.stepping = request.fixedSteps || request.step > 0 || request.stepVoxels > 0
                          ? Stepping::Fixed
                          : Stepping::Adaptive;
  settings.step = request.step > 0 ? request.step : scales.sceneStep;
  if (request.shadowStepFactor > 0) settings.shadowStepFactor = request.shadowStepFactor;
  if (request.stepVoxels < 0) throw std::runtime_error("--step-voxels must be positive");
  // The indirect path marches like the direct one (the scene's step, else Delta), so
  // the two images differ only by the representation.
  if (settings.step <= 0 && !gridFile) settings.step = scales.liveStep;
  if (request.stepVoxels > 0) {
    if (kind == InputKind::Scene)
      throw std::runtime_error("--step-voxels needs a grid input (--volume or a .vdb)");
    settings.step = request.stepVoxels * scales.voxelSize;
  }
  // A .vdb on its own: primary and shadow rays both march 2 voxels by default (measured
  // with bench/render_vs_vdb_render.sh: the same error against the converged reference
  // as 1-voxel primary and 2-voxel shadow steps, with half the primary samples).
  if (gridFile && settings.step <= 0 && request.stepVoxels <= 0) {
    settings.step = 2 * scales.voxelSize;
    if (request.shadowStepFactor <= 0) settings.shadowStepFactor = 1;
  }
  // The light cache's exact-ray fallback: a third-party fog has no hard surfaces (fog
  // sphere: RMSE 0.0092 -> 0.0085 for +40% time, so off by default; the Blender smoke:
  // 0.0122 -> 0.0075 with --shadow-spread 0.3).
  // The cell walk on a grid file: the light cache one voxel apart (fog sphere, 512^2:
  // RMSE 0.0192 -> 0.0064 against exact shadow rays' 0.0033, for 1.9x the shadow
  // samples; bench/render_vs_vdb_render.sh's reference).
  if (gridFile && settings.stepping == Stepping::Adaptive && scales.voxelSize > 0)
    settings.shadowCacheSpacing = scales.voxelSize;
  settings.shadowCacheSpread = request.shadowSpread >= 0 ? request.shadowSpread
                               : gridFile                ? 1.0
                                                         : 0.3;
}

View frameBounds(const Aabb& bounds, double fovDegrees) {
  View v;
  const double r = 0.5 * glm::length(bounds.size());
  v.lookAt = bounds.center();
  v.eye = v.lookAt + dvec3(0, 0, 1) * (r / std::sin(fovDegrees * M_PI / 360.0));
  v.up = {0, 1, 0};
  return v;
}

View defaultView(InputKind kind, const field::Scene& scene, const Aabb& bounds,
                 double fovDegrees) {
  if (kind == InputKind::GridFile && !bounds.empty()) return frameBounds(bounds, fovDegrees);
  return {toDvec3(scene.camera.eye), toDvec3(scene.camera.lookAt), toDvec3(scene.camera.up)};
}

WorkEstimate estimateWork(const FieldSource& source, const IntegratorSettings& settings) {
  WorkEstimate w;
  w.rays = double(settings.width) * double(settings.height) * double(std::max(1, settings.spp));
  const Aabb b = source.bounds();
  if (b.empty()) return w;
  const dvec3 e = b.size();
  w.diagonal = std::sqrt(e.x * e.x + e.y * e.y + e.z * e.z);
  CellLattice lattice;
  w.cellWalk = settings.stepping == Stepping::Adaptive && source.cellLattice(lattice);
  const double step = settings.step > 0 ? settings.step : source.defaultStep();
  const double unit = w.cellWalk ? 0.5 * source.minCellSize() : step;
  w.samplesPerRay = unit > 0 ? std::max(1.0, w.diagonal / unit) : 0;
  return w;
}

void checkWork(const WorkEstimate& w, const IntegratorSettings& settings, double maxSamples) {
  if (!(w.samples() > maxSamples)) return;
  char buf[512];
  std::string fits;
  const double spp = std::floor(maxSamples / (w.rays / std::max(1, settings.spp)) / w.samplesPerRay);
  if (settings.spp > 1 && spp >= 1) {
    fits = "at most --spp " + std::to_string(long(spp)) + " fits";
  } else if (w.cellWalk) {
    fits = "a smaller --res fits";
  } else {
    std::snprintf(buf, sizeof buf, "a step of at least %.3g world units fits",
                  w.diagonal * w.rays / maxSamples);
    fits = buf;
  }
  std::snprintf(buf, sizeof buf,
                "the render asks for about %.2g samples along its primary rays (%dx%d pixels x "
                "%d spp x %.3g samples across the bounds' diagonal of %.3g), over the limit of "
                "%.2g (--max-samples; at 1-5 million a second, that is %.0f hours or more): ",
                w.samples(), settings.width, settings.height, std::max(1, settings.spp),
                w.samplesPerRay, w.diagonal, maxSamples, w.samples() / 5e6 / 3600);
  throw std::runtime_error(std::string(buf) + fits);
}

}  // namespace render
