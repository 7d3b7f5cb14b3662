// prepareRender (render_request.h): the render CLI's checks of its options and its
// set-up of the source, settings and camera, for every caller.
#include "render/render_request.h"

#include "render/npr.h"
#include "render/scene_setup.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace render {

const FieldSource& PreparedRender::source() const {
  if (grids) return *grids;
  if (!live) throw std::logic_error("PreparedRender: no source");
  return *live;
}

namespace {

// The largest side of an image (as `render --res` accepts it).
constexpr int kMaxImageSide = 32768;

}  // namespace

PreparedRender prepareRender(field::Scene* scenePtr, const RenderRequest& r) {
  const auto opt = [&](const std::string& name) {
    return r.optionName ? r.optionName(name) : "--" + name;
  };
  const auto warn = [&](const std::string& w) {
    if (r.warn) r.warn(w);
  };
  field::Scene noScene;  // a grid file's defaults: 512x512, black, fov 40
  field::Scene& scene = scenePtr ? *scenePtr : noScene;
  const bool vdbInput = scenePtr == nullptr;
  if (vdbInput && r.gridFile.empty())
    throw std::runtime_error("prepareRender: neither a scene nor a grid file");
  PreparedRender p;
  p.kind = vdbInput ? InputKind::GridFile
                    : r.gridFile.empty() ? InputKind::Scene : InputKind::SceneGrids;
  IntegratorSettings& st = p.settings;
  st.width = scene.render.width;
  st.height = scene.render.height;
  if (r.width.has_value() != r.height.has_value())
    throw std::runtime_error(opt("res") + ": give both the width and the height");
  if (r.width) {
    if (*r.width < 1 || *r.height < 1 || *r.width > kMaxImageSide || *r.height > kMaxImageSide)
      throw std::runtime_error(opt("res") + " " + std::to_string(*r.width) + "x" +
                               std::to_string(*r.height) + ": expected WxH with 1 <= W, H <= " +
                               std::to_string(kMaxImageSide));
    st.width = *r.width;
    st.height = *r.height;
  }
  {  // the image's memory (float RGBA, and Z) against the machine's, before any work
    const double bytes = double(st.width) * st.height * (r.depth ? 20 : 16);
    const double ram = double(::sysconf(_SC_PHYS_PAGES)) * double(::sysconf(_SC_PAGESIZE));
    if (ram > 0 && bytes > 0.75 * ram) {
      char msg[256];
      std::snprintf(msg, sizeof msg,
                    "%s %dx%d: the image alone needs %.1f GiB, more than 3/4 of this "
                    "machine's %.1f GiB of memory",
                    opt("res").c_str(), st.width, st.height, bytes / 1073741824.0,
                    ram / 1073741824.0);
      throw std::runtime_error(msg);
    }
  }
  st.spp = r.spp && *r.spp > 0 ? *r.spp : scene.render.spp;
  if (r.spp && *r.spp <= 0) throw std::runtime_error(opt("spp") + " must be at least 1");
  const double tolerance = r.tolerance.value_or(1.0 / 255);
  if (!(tolerance > 0) || !std::isfinite(tolerance))
    throw std::runtime_error(opt("tolerance") + " must be a positive number (default 1/255 = 0.0039)");
  if (tolerance < 1e-6)
    throw std::runtime_error(opt("tolerance") + " " + std::to_string(tolerance) +
                             ": below 1e-6 the refinement's sample counts (error ~ 1 / "
                             "samples) would exceed any cap; the smallest accepted is 1e-6");
  const int maxSpp = r.maxSpp.value_or(256);
  if (maxSpp < 4 || maxSpp > 65536)
    throw std::runtime_error(opt("max-spp") + " must be in [4, 65536]");
  st.tolerance = tolerance;
  st.maxSpp = maxSpp;
  st.adaptivePixels = r.antiAlias;
  const double step = r.step.value_or(0), stepVoxels = r.stepVoxels.value_or(0);
  if (r.tolerance && (step > 0 || stepVoxels > 0 || r.fixedSteps))
    throw std::runtime_error(
        opt("tolerance") + " sets the adaptive stepping's error; " + opt("step") + ", " +
        opt("step-voxels") + " and " + opt("fixed-steps") +
        " ask for the fixed lattice instead: give one or the other");
  if (r.maxSpp && !r.antiAlias)
    throw std::runtime_error(opt("max-spp") + " caps " + opt("anti-alias") + ": give " +
                             opt("anti-alias") + " too");
  st.jitter = r.jitter;
  // Option values a render cannot mean (issue 15): refused before any work.
  if (r.step && !(step > 0 && std::isfinite(step)))
    throw std::runtime_error(opt("step") + " must be a positive number of world units");
  if (r.stepVoxels && !(stepVoxels > 0 && std::isfinite(stepVoxels)))
    throw std::runtime_error(opt("step-voxels") + " must be a positive number of voxels");
  const double shadowStep = r.shadowStep.value_or(0);
  if (r.shadowStep && !(shadowStep > 0 && std::isfinite(shadowStep)))
    throw std::runtime_error(opt("shadow-step") + " must be a positive multiple of the step");
  const double fov = r.fov.value_or(0);
  if (r.fov && !(fov > 0 && fov < 180))
    throw std::runtime_error(opt("fov") + " must be between 0 and 180 degrees (exclusive)");
  if (!(r.absorb >= 0 && std::isfinite(r.absorb)) || !(r.scatter >= 0 && std::isfinite(r.scatter)))
    throw std::runtime_error(opt("absorb") + " and " + opt("scatter") + " must be finite and >= 0");
  int threads = r.threads;
  if (threads < 0)
    throw std::runtime_error(opt("threads") + " must be 0 (all cores) or a positive count");
  if (threads > 4096) {  // harmless to clamp: more threads than work only wait
    warn(opt("threads") + " " + std::to_string(threads) + " clamped to 4096");
    threads = 4096;
  }
  st.mode = r.mode;
  if (r.mode == RenderMode::Iso) {
    st.isoLevels = r.isoLevels;
    if (st.isoLevels.empty())
      throw std::runtime_error(opt("mode") + " iso=: give at least one level");
    for (double l : st.isoLevels)
      if (!std::isfinite(l)) throw std::runtime_error(opt("mode") + " iso: a level is not a finite number");
  }
  st.shadows = !r.noShadows;
  st.shadowCache = !r.exactShadows;
  if (r.shadowSpread && !(*r.shadowSpread >= 0))
    throw std::runtime_error(opt("shadow-spread") + " must be >= 0");
  st.background = toDvec3(scene.render.background);  // black for .vdb input
  st.shading = !r.flat;
  st.depth = r.depth;
  st.threads = threads;
  st.lights = r.lights.empty() ? lightsFromScene(scene) : r.lights;

  // The field source: live fields, grids with the live scene as fallback, or a file.
  if (!vdbInput) p.live = std::make_unique<LiveSource>(scene);
  if (vdbInput || !r.gridFile.empty()) {
    GridSourceOptions go = p.live ? indirectOptions(scene, *p.live) : GridSourceOptions();
    go.gridName = r.gridName;
    go.absorb = r.absorb;
    go.scatter = r.scatter;
    go.strict = r.strict;
    p.grids = std::make_unique<GridSource>(r.gridFile, go);
    for (const std::string& w : p.grids->warnings()) warn(w);
    if (!vdbInput && !p.grids->writtenByFieldvol())
      throw std::runtime_error(opt("volume") + " '" + r.gridFile +
                               "': the file was not written by voxelize (no sampling distance "
                               "in its metadata); render it on its own instead");
    if (!vdbInput)
      for (const std::string& w : indirectWarnings(scene, *p.grids, r.gridFile, r.overridesGiven))
        warn(w);
  }
  const FieldSource& source = p.source();
  // The scene's npr { } block: evaluated after lighting, on both paths (dvr mode).
  if (!vdbInput) {
    st.npr = NprProgram::compile(scene, source.origin());
    if (st.npr && st.mode != RenderMode::Dvr)
      warn("the scene's npr block applies in dvr mode only");
  }
  InputScales scales;
  scales.sceneStep = scene.render.step;
  scales.liveStep = p.live ? p.live->defaultStep() : 0;
  scales.voxelSize = p.grids ? p.grids->voxelSize() : 0;
  StepRequest request;
  request.step = step;
  request.stepVoxels = stepVoxels;
  request.shadowStepFactor = shadowStep;
  request.shadowSpread = r.shadowSpread.value_or(-1);
  request.fixedSteps = r.fixedSteps;
  applyStepPolicy(p.kind, scales, request, st);
  if (source.bounds().empty() && vdbInput)
    warn("'" + r.gridFile + "' has no active voxels; the image is empty");

  // Absurd sizes (--step 1e-6, --spp 1e6, a huge --res) refused before the work.
  if (!(r.maxSamples > 0)) throw std::runtime_error(opt("max-samples") + " must be positive");
  checkWork(estimateWork(source, st), st, r.maxSamples);

  const double camFov = fov > 0 ? fov : scene.camera.fov;
  // A grid file is framed with its up axis (render_policy.h: recorded, by its creator,
  // by its shape), or the requested up's.
  dvec3 frameUp{0, 1, 0};
  if (r.up) {
    frameUp = *r.up;
    if (!(glm::length(frameUp) > 0)) throw std::runtime_error(opt("up") + " must not be the zero vector");
  } else if (vdbInput) {
    const UpAxis ua = fileUpAxis(p.grids->axesFacts(), source.bounds());
    frameUp = ua.up;
    if (!r.eye)
      p.framing = "framing '" + r.gridFile + "' with up " + ua.reason + " (" + opt("up") + " overrides)";
  }
  View view = defaultView(p.kind, scene, source.bounds(), camFov, frameUp);
  if (r.eye) view.eye = *r.eye;
  if (r.lookAt) view.lookAt = *r.lookAt;
  if (r.up) view.up = frameUp;
  p.camera.emplace(view.eye, view.lookAt, view.up, camFov, st.width, st.height);
  return p;
}

fileio::Image runRender(const PreparedRender& p, RenderStats* stats) {
  return renderImage(p.source(), *p.camera, p.settings, stats);
}

}  // namespace render
