// render: one integrator, three inputs. A thin CLI over librender:
//   render SCENE.cvg -o OUT            direct: the live fields
//   render SCENE.cvg --volume G.vdb    indirect: every field the grids hold from the grids
//   render ANY.vdb -o OUT              a third-party file, framed automatically
#include "field/file_formats.h"
#include "field/scene.h"
#include "render/camera.h"
#include "render/grid_source.h"
#include "render/integrator.h"
#include "render/live_source.h"
#include "render/scene_setup.h"

#include <CLI/CLI.hpp>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <iostream>
#include <mutex>
#include <sstream>

namespace {

bool parseVec3(const std::string& s, render::dvec3& v) {
  std::stringstream ss(s);
  char c1, c2;
  double a, b, c;
  if (!(ss >> a >> c1 >> b >> c2 >> c) || c1 != ',' || c2 != ',') return false;
  std::string rest;
  if (ss >> rest) return false;
  v = {a, b, c};
  return std::isfinite(a) && std::isfinite(b) && std::isfinite(c);
}

// "dir=x,y,z[,color=r,g,b]" or "pos=x,y,z[,color=r,g,b]"; also "intensity=k".
// A finite number or an error naming the option.
double parseNumber(const std::string& text, const std::string& what) {
  char* end = nullptr;
  double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v))
    throw std::runtime_error(what + ": '" + text + "' is not a number");
  return v;
}

render::LightDesc parseLight(const std::string& spec) {
  render::LightDesc L;
  L.color = {1, 1, 1};
  double intensity = 1;
  bool kindSet = false;
  size_t i = 0;
  while (i < spec.size()) {
    size_t eq = spec.find('=', i);
    if (eq == std::string::npos) throw std::runtime_error("--light '" + spec + "': expected key=value");
    std::string key = spec.substr(i, eq - i);
    size_t end = spec.find('=', eq + 1);
    // the value runs to the comma before the next key (or the end)
    size_t stop = end == std::string::npos ? spec.size() : spec.rfind(',', end);
    std::string val = spec.substr(eq + 1, stop - eq - 1);
    i = stop == spec.size() ? stop : stop + 1;
    render::dvec3 v;
    if (key == "dir" || key == "direction") {
      if (!parseVec3(val, v) || glm::length(v) == 0) throw std::runtime_error("--light: bad direction '" + val + "'");
      L.kind = render::LightDesc::Kind::Directional;
      L.direction = v;
      kindSet = true;
    } else if (key == "pos" || key == "position") {
      if (!parseVec3(val, v)) throw std::runtime_error("--light: bad position '" + val + "'");
      L.kind = render::LightDesc::Kind::Point;
      L.position = v;
      kindSet = true;
    } else if (key == "color" || key == "colour") {
      if (!parseVec3(val, v)) throw std::runtime_error("--light: bad color '" + val + "'");
      L.color = v;
    } else if (key == "intensity") {
      intensity = parseNumber(val, "--light intensity");
    } else {
      throw std::runtime_error("--light: unknown key '" + key + "' (dir, pos, color, intensity)");
    }
  }
  if (!kindSet) throw std::runtime_error("--light '" + spec + "': give dir=x,y,z or pos=x,y,z");
  L.color *= intensity;
  return L;
}


}  // namespace

int main(int argc, char** argv) {
  field::registerFileFormats();  // volume("x.vdb"), image("x.png") in scenes
  CLI::App app{
      "render: ray-march volumes with one integrator for every input.\n"
      "  render SCENE.cvg -o OUT.png                 direct: the scene's live fields\n"
      "  render SCENE.cvg --volume G.vdb -o OUT.exr  indirect: fields from voxelize's grids\n"
      "  render ANY.vdb -o OUT.png                   a .vdb file, framed automatically\n"
      "Camera, lights and render settings come from the scene; options override them.\n"
      "Output: .exr (float RGBA, premultiplied, optional Z) or .png (8-bit sRGB + alpha)."};
  std::string input, output, resStr, eyeS, lookS, upS, modeS = "dvr", volume, gridName;
  double stepVoxels = 0, absorb = 0.1, scatter = 1.5;
  std::vector<std::string> sets, lightSpecs;
  int spp = 0, threads = 0;
  double step = 0, fov = 0;
  bool quiet = false, noShadows = false, depth = false, flat = false, exactShadows = false;
  double shadowStep = 0;
  double shadowSpread = -1;  // -1: the default for the input
  app.add_option("input", input, "Scene file (.cvg) or grid file (.vdb)")->required();
  app.add_option("--volume", volume, "With a scene: render the grids voxelize wrote (indirect path)");
  app.add_option("--grid", gridName, "Grid to render from a .vdb (default: density, else the first float grid)");
  app.add_option("--step-voxels", stepVoxels, "Ray-marching step in voxels of the grid (default for a .vdb input: 2, with shadow rays at the same step)");
  app.add_option("--absorb", absorb, "Third-party fog: absorption per unit density per voxel (vdb_render's -absorb)")
      ->capture_default_str();
  app.add_option("--scatter", scatter, "Third-party fog: scattering per unit density per voxel (vdb_render's -scatter)")
      ->capture_default_str();
  app.add_option("-o,--output", output, "Output image (.exr or .png)")->required();
  app.add_option("--res", resStr, "Image size WxH (default: the scene's render block, else 512x512)");
  app.add_option("--spp", spp, "Samples per pixel (default: scene, else 1)");
  app.add_option("--step", step, "Ray-marching step in world units (default: scene step, else its sampling distance)");
  app.add_option("--eye", eyeS, "Camera position x,y,z");
  app.add_option("--look-at", lookS, "Camera target x,y,z");
  app.add_option("--up", upS, "Camera up vector x,y,z");
  app.add_option("--fov", fov, "Vertical field of view, degrees");
  app.add_option("--light", lightSpecs,
                 "Replace the scene's lights (repeatable): dir=x,y,z[,color=r,g,b][,intensity=k] "
                 "or pos=x,y,z[,...]");
  app.add_option("--mode", modeS, "dvr (default), mip, or iso=L1,L2,... (iso-surfaces of the geometry field)");
  app.add_flag("--no-shadows", noShadows, "Do not attenuate lights by the volume");
  app.add_flag("--exact-shadows", exactShadows,
               "One shadow ray per shaded sample instead of the cached light transmittance");
  app.add_option("--shadow-spread", shadowSpread,
                 "Light cache: where the cached transmittances around a sample differ by more "
                 "than this, the sample gets its own shadow ray (default 0.3; 1 for a .vdb "
                 "input: never)");
  app.add_option("--shadow-step", shadowStep, "Shadow-ray step as a multiple of the step (default 2; 1 for a .vdb input at its default step)");
  app.add_flag("--flat", flat, "No Phong shading: emission-absorption with the albedo");
  app.add_flag("--depth", depth, "Add a depth (Z) channel to EXR output");
  app.add_option("--threads", threads, "Worker threads (default: all cores)");
  app.add_option("--set", sets, "Override a scene param: name=value (repeatable)");
  app.add_flag("-q,--quiet", quiet, "No progress bar or summary");
  CLI11_PARSE(app, argc, argv);

  try {
    fileio::checkImageOutputPath(output);  // refuse a bad output path before any work
    field::ParamOverrides ov;
    for (const auto& s : sets) field::parseOverride(s, ov);
    auto endsWith = [](const std::string& a, const std::string& b) {
      return a.size() >= b.size() && a.compare(a.size() - b.size(), b.size(), b) == 0;
    };
    const bool vdbInput = endsWith(input, ".vdb");
    field::Scene scene;
    if (!vdbInput) scene = field::loadScene(input, ov);
    else if (!sets.empty()) throw std::runtime_error("--set needs a scene (.cvg) input");
    if (vdbInput && !volume.empty()) throw std::runtime_error("--volume needs a scene (.cvg) input");
    render::IntegratorSettings st;
    st.width = scene.render.width;
    st.height = scene.render.height;
    if (!resStr.empty()) {
      int w = 0, h = 0;
      char x = 0, extra = 0;
      if (std::sscanf(resStr.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || x != 'x' ||
          w <= 0 || h <= 0 || w > 32768 || h > 32768)
        throw std::runtime_error("--res '" + resStr + "': expected WxH with 1 <= W, H <= 32768");
      st.width = w;
      st.height = h;
    }
    st.spp = spp > 0 ? spp : scene.render.spp;
    st.step = step > 0 ? step : scene.render.step;
    if (step < 0) throw std::runtime_error("--step must be positive");
    if (modeS == "dvr") st.mode = render::RenderMode::Dvr;
    else if (modeS == "mip") st.mode = render::RenderMode::Mip;
    else if (modeS.rfind("iso=", 0) == 0) {
      st.mode = render::RenderMode::Iso;
      std::stringstream ss(modeS.substr(4));
      std::string tok;
      while (std::getline(ss, tok, ',')) st.isoLevels.push_back(parseNumber(tok, "--mode iso"));
      if (st.isoLevels.empty()) throw std::runtime_error("--mode iso=: give at least one level");
    } else {
      throw std::runtime_error("--mode '" + modeS + "': expected dvr, mip or iso=LEVELS");
    }
    st.shadows = !noShadows;
    st.shadowCache = !exactShadows;
    if (shadowStep < 0) throw std::runtime_error("--shadow-step must be positive");
    if (shadowStep > 0) st.shadowStepFactor = shadowStep;
    if (app.count("--shadow-spread") && !(shadowSpread >= 0))
      throw std::runtime_error("--shadow-spread must be >= 0");
    st.background = render::toDvec3(scene.render.background);  // black for .vdb input
    st.shading = !flat;
    st.depth = depth;
    st.threads = threads;
    if (!lightSpecs.empty()) {
      for (const auto& s : lightSpecs) st.lights.push_back(parseLight(s));
    } else {
      st.lights = render::lightsFromScene(scene);
    }
    // The field source: live fields, grids with the live scene as fallback, or a file.
    const auto tLoad = std::chrono::steady_clock::now();
    std::unique_ptr<render::LiveSource> live;
    std::unique_ptr<render::GridSource> grids;
    if (!vdbInput) live = std::make_unique<render::LiveSource>(scene);
    if (vdbInput || !volume.empty()) {
      render::GridSourceOptions go = live ? render::indirectOptions(scene, *live)
                                          : render::GridSourceOptions();
      go.gridName = gridName;
      go.absorb = absorb;
      go.scatter = scatter;
      grids = std::make_unique<render::GridSource>(vdbInput ? input : volume, go);
      if (!vdbInput && !grids->writtenByFieldvol())
        throw std::runtime_error("--volume '" + volume +
                                 "': the file was not written by voxelize (no sampling distance "
                                 "in its metadata); render it on its own instead");
    }
    const render::FieldSource& source =
        grids ? static_cast<const render::FieldSource&>(*grids) : *live;
    // The scene's npr { } block: evaluated after lighting, on both paths (dvr mode).
    if (!vdbInput) {
      st.npr = render::NprProgram::compile(scene, source.origin());
      if (st.npr && st.mode != render::RenderMode::Dvr)
        std::fprintf(stderr, "render: warning: the scene's npr block applies in dvr mode only\n");
    }
    if (stepVoxels < 0) throw std::runtime_error("--step-voxels must be positive");
    // The indirect path marches like the direct one (the scene's step, else Delta), so
    // the two images differ only by the representation.
    if (st.step <= 0 && live) st.step = live->defaultStep();
    if (stepVoxels > 0) {
      if (!grids) throw std::runtime_error("--step-voxels needs a grid input (--volume or a .vdb)");
      st.step = stepVoxels * grids->voxelSize();
    }
    // A .vdb on its own: primary and shadow rays both march 2 voxels by default (measured
    // with bench/render_vs_vdb_render.sh: the same error against the converged reference
    // as 1-voxel primary and 2-voxel shadow steps, with half the primary samples).
    if (vdbInput && st.step <= 0 && stepVoxels <= 0) {
      st.step = 2 * grids->voxelSize();
      if (shadowStep <= 0) st.shadowStepFactor = 1;
    }
    // The light cache's exact-ray fallback: a third-party fog has no hard surfaces (fog
    // sphere: RMSE 0.0092 -> 0.0085 for +40% time, so off by default; the Blender smoke:
    // 0.0122 -> 0.0075 with --shadow-spread 0.3).
    st.shadowCacheSpread = shadowSpread >= 0 ? shadowSpread : vdbInput ? 1.0 : 0.3;
    if (source.bounds().empty() && vdbInput)
      std::fprintf(stderr, "render: warning: '%s' has no active voxels; the image is empty\n",
                   input.c_str());

    render::dvec3 eye = render::toDvec3(scene.camera.eye), look = render::toDvec3(scene.camera.lookAt),
                  up = render::toDvec3(scene.camera.up);
    double camFov = fov > 0 ? fov : scene.camera.fov;
    if (vdbInput && !source.bounds().empty()) {
      // Automatic framing: look at the centre along -z from where the bounding sphere
      // fills the view.
      render::Aabb b = source.bounds();
      double r = 0.5 * glm::length(b.size());
      look = b.center();
      eye = look + render::dvec3(0, 0, 1) * (r / std::sin(camFov * M_PI / 360.0));
      up = {0, 1, 0};
    }
    if (!eyeS.empty() && !parseVec3(eyeS, eye)) throw std::runtime_error("--eye: expected x,y,z");
    if (!lookS.empty() && !parseVec3(lookS, look)) throw std::runtime_error("--look-at: expected x,y,z");
    if (!upS.empty() && !parseVec3(upS, up)) throw std::runtime_error("--up: expected x,y,z");
    render::Camera cam(eye, look, up, camFov, st.width, st.height);

    bool tty = !quiet && ::isatty(2);
    std::mutex mu;
    int lastPct = -1;
    if (tty)
      st.progress = [&](double f) {
        int pct = int(f * 100);
        std::lock_guard<std::mutex> lock(mu);
        if (pct == lastPct) return;
        lastPct = pct;
        int bar = pct / 2;
        std::fprintf(stderr, "\rrender [%-50s] %3d%%", std::string(bar, '#').c_str(), pct);
      };
    const auto tRender = std::chrono::steady_clock::now();
    render::RenderStats stats;
    fileio::Image img = render::renderImage(source, cam, st, &stats);
    if (tty) std::fprintf(stderr, "\n");
    const auto tWrite = std::chrono::steady_clock::now();
    fileio::writeImage(img, output);
    const auto tEnd = std::chrono::steady_clock::now();
    auto secs = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
    if (!quiet) {
      std::fprintf(stderr,
                   "render: wrote %s (%dx%d, %d spp, step %g, %s) in %.2f s: %llu rays, "
                   "%llu opacity + %llu shading + %llu shadow samples, %.1f%% of space occupied; "
                   "loading %.3f s, rendering %.3f s, writing %.3f s\n",
                   output.c_str(), st.width, st.height, st.spp,
                   st.step > 0 ? st.step : source.defaultStep(),
                   grids ? (vdbInput ? "grid file" : "indirect") : "direct", stats.seconds,
                   (unsigned long long)stats.rays, (unsigned long long)stats.opacitySamples,
                   (unsigned long long)stats.shadingSamples,
                   (unsigned long long)stats.shadowSamples, 100 * stats.occupiedFraction,
                   secs(tLoad, tRender), secs(tRender, tWrite), secs(tWrite, tEnd));
    }
  } catch (const field::SceneError& e) {
    std::cerr << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "render: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
