// The rendering policy (render_policy.h): step, shadow and framing defaults per input
// kind.
#include "render/render_policy.h"

#include "render/scene_setup.h"

#include <cctype>
#include <cmath>
#include <stdexcept>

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

}  // namespace render
