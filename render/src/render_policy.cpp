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
  // The light cache's exact-ray fallback: a third-party fog has no hard surfaces, so no
  // spread cap (1); on the adaptive schedules the tolerance's budget still gives the
  // samples whose interpolated light could cost the pixel too much their own shadow ray
  // (lighting.cpp, spreadFor). Against the fixed lattice at 1/8 voxel with exact rays,
  // 64^2 (bench/tolerance_check.sh): arnoldusd_torus01 RMSE 0.079 -> 0.0024,
  // arnoldusd_grids 0.020 -> 0.0005, the Blender smoke 0.0066 -> 0.0004; the fog sphere
  // at 512^2 0.0037 -> 0.0029 for 1.6x the rendering time (12.1M against 6.1M shadow
  // samples; 2x at 1920x1080). The fixed lattice at the default spread always
  // interpolates, as before.
  // The cell walk on a grid file: the light cache one voxel apart (fog sphere, 512^2:
  // RMSE 0.0192 -> 0.0064 against exact shadow rays' 0.0033, for 1.9x the shadow
  // samples; bench/render_vs_vdb_render.sh's reference).
  if (gridFile && settings.stepping == Stepping::Adaptive && scales.voxelSize > 0)
    settings.shadowCacheSpacing = scales.voxelSize;
  settings.shadowCacheSpread = request.shadowSpread >= 0 ? request.shadowSpread
                               : gridFile                ? 1.0
                                                         : 0.3;
}

UpAxis fileUpAxis(const FileAxesFacts& facts, const Aabb& bounds) {
  if (facts.recorded) {
    const dvec3& u = facts.sceneUp;
    const int a = std::fabs(u.x) > 0 ? 0 : std::fabs(u.y) > 0 ? 1 : 2;
    const double sgn = a == 0 ? u.x : a == 1 ? u.y : u.z;
    return {u, std::string(sgn < 0 ? "-" : "+") + "xyz"[a] +
                   ": the scene's up axis, recorded by voxelize"};
  }
  auto names = [&facts](std::initializer_list<const char*> tools) {
    std::string c = facts.creator;
    for (char& ch : c) ch = char(std::tolower(static_cast<unsigned char>(ch)));
    for (const char* t : tools)
      if (c.find(t) != std::string::npos) return true;
    return false;
  };
  if (names({"blender"}))
    return {{0, 0, 1}, "+z: written by '" + facts.creator + "' (Blender is Z-up)"};
  if (names({"houdini", "maya", "bifrost", "embergen"}))
    return {{0, 1, 0}, "+y: written by '" + facts.creator + "' (a Y-up tool)"};
  if (!bounds.empty()) {
    const dvec3 e = bounds.size();
    if (e.z > 1.25 * e.x && e.z > 1.25 * e.y)
      return {{0, 0, 1}, "+z: no known creator, and the volume is tallest along z"};
  }
  return {{0, 1, 0}, "+y: no known creator (OpenVDB's convention)"};
}

View frameBounds(const Aabb& bounds, double fovDegrees, const dvec3& upIn) {
  const double len = glm::length(upIn);
  const dvec3 up = len > 0 && std::isfinite(len) ? upIn / len : dvec3(0, 1, 0);
  // The front: +z, unless up is (nearly) along z, then -y.
  const dvec3 front = std::fabs(up.z) < 0.9 ? glm::normalize(dvec3(0, 0, 1) - up * up.z)
                                            : glm::normalize(dvec3(0, -1, 0) - up * -up.y);
  const dvec3 side = glm::cross(up, front);
  const double az = M_PI / 4, el = M_PI / 6;
  const dvec3 dir = std::cos(el) * (std::cos(az) * front + std::sin(az) * side) + std::sin(el) * up;
  const double r = 0.5 * glm::length(bounds.size());
  View v;
  v.lookAt = bounds.center();
  v.eye = v.lookAt + dir * (r / std::sin(fovDegrees * M_PI / 360.0));
  v.up = up;
  return v;
}

View defaultView(InputKind kind, const field::Scene& scene, const Aabb& bounds,
                 double fovDegrees, const dvec3& up) {
  if (kind == InputKind::GridFile && !bounds.empty()) return frameBounds(bounds, fovDegrees, up);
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
