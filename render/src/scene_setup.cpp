#include "render/scene_setup.h"

#include <cmath>
#include <filesystem>
#include <sstream>

namespace render {

std::vector<LightDesc> lightsFromScene(const field::Scene& scene) {
  std::vector<LightDesc> lights;
  for (const field::Light& l : scene.lights) {
    LightDesc L;
    L.kind = l.kind == field::Light::Kind::Point ? LightDesc::Kind::Point
                                                  : LightDesc::Kind::Directional;
    L.direction = toDvec3(l.direction);
    L.position = toDvec3(l.position);
    L.color = toDvec3(l.color) * l.intensity;
    lights.push_back(L);
  }
  if (lights.empty()) lights.push_back(LightDesc());
  return lights;
}

Camera cameraFromScene(const field::Scene& scene, int width, int height) {
  const field::Camera& c = scene.camera;
  return Camera(toDvec3(c.eye), toDvec3(c.lookAt), toDvec3(c.up), c.fov, width, height);
}

void applyRayTree(const field::Scene& scene, IntegratorSettings& settings) {
  settings.maxDepth = scene.render.maxDepth;
  settings.minContribution = scene.render.minContribution;
  settings.terminationAlpha = scene.render.terminationOpacity;
}

GridSourceOptions indirectOptions(const field::Scene& scene, const LiveSource& live) {
  GridSourceOptions go;
  go.fallback = &live;
  go.fallbackSetsGeometry = scene.root.has("geometry");
  return go;
}

std::vector<std::string> indirectWarnings(const field::Scene& scene, const GridSource& grids,
                                          const std::string& volumePath, bool overridesGiven) {
  namespace fs = std::filesystem;
  std::vector<std::string> w;
  const GridProvenance& p = grids.provenance();
  const std::string vol = "--volume '" + volumePath + "'";
  if (p.known) {
    // The same scene: the same file where the recorded path still names one (it was
    // given relative to voxelize's directory), else the same file name.
    std::error_code ec;
    bool same = fs::exists(p.scene, ec) && fs::exists(scene.path, ec)
                    ? fs::equivalent(p.scene, scene.path, ec)
                    : fs::path(p.scene).filename() == fs::path(scene.path).filename();
    if (!same)
      w.push_back(vol + " was voxelised from scene '" + p.scene + "', not '" + scene.path +
                  "': its grids may not match this scene");
    std::ostringstream diff;
    for (const auto& kv : scene.params) {
      auto it = p.params.find(kv.first);
      if (it == p.params.end() || it->second == kv.second) continue;
      if (std::fabs(it->second - kv.second) <= 1e-12 * std::max(std::fabs(it->second), std::fabs(kv.second)))
        continue;
      diff << (diff.tellp() > 0 ? ", " : "") << kv.first << " = " << it->second << " there, "
           << kv.second << " here";
    }
    if (diff.tellp() > 0)
      w.push_back(vol + " was voxelised with other param values (" + diff.str() +
                  "): the fields its grids hold keep the voxelised values");
  }
  if (overridesGiven)
    w.push_back("--set with " + vol + " applies to the live parts only (camera, lights, "
                "render block, fields the file lacks); the fields its grids hold keep their "
                "voxelised values (voxelize again with --set to change them)");
  return w;
}

}  // namespace render
