// Test support for rendering: scenes from text, integrator settings the tests start
// from (flat emission-absorption, or a scene's lights) and image checks. No OpenVDB.
#pragma once
#include "field/scene.h"
#include "fileio/image.h"
#include "render/integrator.h"
#include "render/scene_setup.h"

#include <cmath>
#include <string>

namespace testsupport {

inline field::Scene scene(const std::string& body, const std::string& name = "test.cvg") {
  return field::parseScene(name, body);
}

// w x h at `step`, no shading and no shadows: colour = albedo, pure emission-absorption
// (images comparable with closed forms and between paths).
inline render::IntegratorSettings flatSettings(int w, int h, double step, int spp = 1) {
  render::IntegratorSettings s;
  s.width = w;
  s.height = h;
  s.step = step;
  s.spp = spp;
  s.shading = false;
  s.shadows = false;
  return s;
}

// w x h at `step`, lit by the scene's lights.
inline render::IntegratorSettings litSettings(const field::Scene& sc, int w, int h, double step) {
  render::IntegratorSettings s;
  s.width = w;
  s.height = h;
  s.step = step;
  s.lights = render::lightsFromScene(sc);
  return s;
}

inline bool allFinite(const fileio::Image& img) {
  for (float v : img.rgba)
    if (!std::isfinite(v)) return false;
  return true;
}

}  // namespace testsupport
