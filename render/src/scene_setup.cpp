#include "render/scene_setup.h"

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

}  // namespace render
