// bindRender (bindings.h): fieldvol.render, a scene (direct, or with volume= the grids
// voxelize wrote for it) or a .vdb file rendered to an (H, W, 4) float32 array of
// premultiplied RGBA, with the render CLI's options as keywords. The options are checked
// and the render set up by librender (render/render_request.h), exactly as for the CLI,
// so the same options give the CLI's pixels bit for bit; output= also writes the image
// as `render -o` does. The render releases the GIL and polls Ctrl-C once per image row
// (interrupt.h); loading the grids and setting the render up are not interrupted.
#include "args.h"
#include "bindings.h"
#include "errors.h"
#include "images.h"
#include "interrupt.h"
#include "scene.h"

#include "fileio/image.h"
#include "fileio/output_path.h"
#include "render/render_request.h"

#include <pybind11/stl.h>

#include <optional>

namespace py = pybind11;

namespace fieldvol_py {

namespace {

std::string keyword(const std::string& cliName) {
  if (cliName == "no-shadows") return "shadows=False";
  std::string k = cliName;
  for (char& c : k)
    if (c == '-') c = '_';
  return k + "=";
}

// {"dir": (x, y, z)} or {"pos": (x, y, z)}, with "color": (r, g, b) and "intensity": k,
// as `render --light dir=x,y,z,color=r,g,b,intensity=k`.
render::LightDesc lightArg(const py::handle& obj) {
  if (!py::isinstance<py::dict>(obj))
    throw py::type_error("lights= must be a list of dicts such as {'dir': (x, y, z)}");
  render::LightDesc L;
  L.color = {1, 1, 1};
  double intensity = 1;
  bool kindSet = false;
  for (auto item : py::reinterpret_borrow<py::dict>(obj)) {
    const std::string key = py::str(item.first).cast<std::string>();
    if (key == "dir" || key == "direction") {
      L.kind = render::LightDesc::Kind::Directional;
      L.direction = vec3Arg(item.second, "lights: 'dir'");
      if (glm::length(L.direction) == 0) throw ArgumentError("lights: 'dir' must not be zero");
      kindSet = true;
    } else if (key == "pos" || key == "position") {
      L.kind = render::LightDesc::Kind::Point;
      L.position = vec3Arg(item.second, "lights: 'pos'");
      kindSet = true;
    } else if (key == "color" || key == "colour") {
      L.color = vec3Arg(item.second, "lights: 'color'");
    } else if (key == "intensity") {
      intensity = item.second.cast<double>();
      if (!std::isfinite(intensity)) throw ArgumentError("lights: 'intensity' must be finite");
    } else {
      throw ArgumentError("lights: unknown key '" + key + "' (dir, pos, color, intensity)");
    }
  }
  if (!kindSet) throw ArgumentError("lights: give 'dir' or 'pos' for every light");
  L.color *= intensity;
  return L;
}

struct Keywords {
  py::object volume, grid, res;
  std::optional<int> spp;
  std::optional<double> tolerance;
  bool antiAlias;
  std::optional<int> maxSpp;
  bool jitter;
  std::optional<double> step, stepVoxels;
  bool fixedSteps;
  std::optional<double> shadowStep, shadowSpread, fov;
  py::object eye, lookAt, up, lights;
  std::string mode;
  py::object iso;
  bool shadows, strict, exactShadows, flat, depth;
  double absorb, scatter;
  int threads;
  double maxSamples;
};

py::object renderImpl(const py::object& input, const py::object& outputObj, const Keywords& k) {
  // The input: a Scene, or a path (.vdb: a grid file; else a scene file, loaded).
  std::optional<PyScene> scene;
  std::string gridFile;
  if (py::isinstance<PyScene>(input)) {
    scene = input.cast<PyScene>();
  } else {
    const std::string path = pathArg(input, "input");
    if (render::inputKind(path, "") == render::InputKind::GridFile) {
      gridFile = path;
    } else {
      scene = py::module_::import("fieldvol").attr("Scene").attr("load")(path).cast<PyScene>();
    }
  }
  const bool vdbInput = !scene;
  if (!k.volume.is_none()) {
    if (vdbInput) throw ArgumentError("volume= needs a scene input, not a .vdb file");
    gridFile = pathArg(k.volume, "volume");
  }
  std::string output;
  if (!outputObj.is_none()) {
    output = pathArg(outputObj, "output");
    fileio::checkImageOutputPath(output);  // refuse a bad output path before any work
    std::vector<std::string> inputs{gridFile};
    if (scene) {
      inputs.push_back(scene->ref->scene.path);
      inputs.insert(inputs.end(), scene->ref->scene.files.begin(), scene->ref->scene.files.end());
      inputs.insert(inputs.end(), scene->ref->scene.dataFiles.begin(), scene->ref->scene.dataFiles.end());
    }
    fileio::checkNotAnInput(output, inputs);
  }
  if (!gridFile.empty()) fileio::checkInputFile(gridFile);

  render::RenderRequest rq;
  rq.optionName = keyword;
  rq.gridFile = gridFile;
  if (!k.grid.is_none()) rq.gridName = k.grid.cast<std::string>();
  rq.overridesGiven = scene && scene->ref->overridesGiven;
  if (!k.res.is_none()) {
    std::vector<int> wh;
    try {
      wh = k.res.cast<std::vector<int>>();
    } catch (const py::cast_error&) {
    }
    if (wh.size() != 2) throw py::type_error("res= must be (width, height)");
    rq.width = wh[0];
    rq.height = wh[1];
  }
  rq.spp = k.spp;
  rq.tolerance = k.tolerance;
  rq.antiAlias = k.antiAlias;
  rq.maxSpp = k.maxSpp;
  rq.jitter = k.jitter;
  rq.step = k.step;
  rq.stepVoxels = k.stepVoxels;
  rq.fixedSteps = k.fixedSteps;
  rq.shadowStep = k.shadowStep;
  rq.shadowSpread = k.shadowSpread;
  rq.fov = k.fov;
  if (!k.eye.is_none()) rq.eye = vec3Arg(k.eye, "eye=");
  if (!k.lookAt.is_none()) rq.lookAt = vec3Arg(k.lookAt, "look_at=");
  if (!k.up.is_none()) rq.up = vec3Arg(k.up, "up=");
  if (!k.lights.is_none()) {
    if (!py::isinstance<py::sequence>(k.lights) || py::isinstance<py::dict>(k.lights))
      throw py::type_error("lights= must be a list of dicts such as {'dir': (x, y, z)}");
    for (auto l : py::reinterpret_borrow<py::sequence>(k.lights)) rq.lights.push_back(lightArg(l));
    if (rq.lights.empty()) throw ArgumentError("lights=: give at least one light (or None: the scene's)");
  }
  if (k.mode == "dvr") rq.mode = render::RenderMode::Dvr;
  else if (k.mode == "mip") rq.mode = render::RenderMode::Mip;
  else if (k.mode == "iso") rq.mode = render::RenderMode::Iso;
  else throw ArgumentError("mode='" + k.mode + "': expected 'dvr', 'mip' or 'iso' (with iso=[levels])");
  if (!k.iso.is_none()) {
    if (rq.mode != render::RenderMode::Iso) throw ArgumentError("iso= needs mode='iso'");
    rq.isoLevels = k.iso.cast<std::vector<double>>();
  }
  rq.noShadows = !k.shadows;
  rq.strict = k.strict;
  rq.exactShadows = k.exactShadows;
  rq.flat = k.flat;
  rq.depth = k.depth;
  rq.absorb = k.absorb;
  rq.scatter = k.scatter;
  rq.threads = k.threads;
  rq.maxSamples = k.maxSamples;
  std::vector<std::string> warnings;
  rq.warn = [&](const std::string& w) { warnings.push_back(w); };

  fileio::Image img;
  {
    std::unique_lock<std::mutex> lock;
    if (scene) lock = scene->ref->lock();
    Interruptible stop;
    py::gil_scoped_release nogil;
    render::PreparedRender prepared =
        render::prepareRender(scene ? &scene->ref->scene : nullptr, rq);
    prepared.settings.progress = [&stop](double) { stop.poll(); };
    img = render::runRender(prepared);
    if (!output.empty()) fileio::writeImage(img, output);
  }
  for (const std::string& w : warnings)
    if (PyErr_WarnEx(PyExc_RuntimeWarning, ("render: " + w).c_str(), 2) != 0)
      throw py::error_already_set();
  if (!k.depth) return rgbaArray(std::move(img));
  py::array_t<float> depth = depthArray(img);
  return py::make_tuple(rgbaArray(std::move(img)), depth);
}

}  // namespace

void bindRender(py::module_& m) {
  m.def(
      "render",
      [](const py::object& input, const py::object& output, const py::object& volume,
         const py::object& grid, const py::object& res, std::optional<int> spp,
         std::optional<double> tolerance, bool antiAlias, std::optional<int> maxSpp,
         bool jitter, std::optional<double> step, std::optional<double> stepVoxels,
         bool fixedSteps, std::optional<double> shadowStep, std::optional<double> shadowSpread,
         std::optional<double> fov, const py::object& eye, const py::object& lookAt,
         const py::object& up, const py::object& lights, const std::string& mode,
         const py::object& iso, bool shadows, bool strict, bool exactShadows, bool flat,
         bool depth, double absorb, double scatter, int threads, double maxSamples) {
        return renderImpl(input, output,
                          {volume, grid, res, spp, tolerance, antiAlias, maxSpp, jitter, step,
                           stepVoxels, fixedSteps, shadowStep, shadowSpread, fov, eye, lookAt,
                           up, lights, mode, iso, shadows, strict, exactShadows, flat, depth,
                           absorb, scatter, threads, maxSamples});
      },
      py::arg("input"), py::arg("output") = py::none(), py::kw_only(),
      py::arg("volume") = py::none(), py::arg("grid") = py::none(), py::arg("res") = py::none(),
      py::arg("spp") = py::none(), py::arg("tolerance") = py::none(),
      py::arg("anti_alias") = false, py::arg("max_spp") = py::none(), py::arg("jitter") = false,
      py::arg("step") = py::none(), py::arg("step_voxels") = py::none(),
      py::arg("fixed_steps") = false, py::arg("shadow_step") = py::none(),
      py::arg("shadow_spread") = py::none(), py::arg("fov") = py::none(),
      py::arg("eye") = py::none(), py::arg("look_at") = py::none(), py::arg("up") = py::none(),
      py::arg("lights") = py::none(), py::arg("mode") = "dvr", py::arg("iso") = py::none(),
      py::arg("shadows") = true, py::arg("strict") = false, py::arg("exact_shadows") = false,
      py::arg("flat") = false, py::arg("depth") = false, py::arg("absorb") = 0.1,
      py::arg("scatter") = 1.5, py::arg("threads") = 0, py::arg("max_samples") = 1e11,
      "Render a Scene (its live fields; volume='g.vdb': the grids voxelize wrote for it) or "
      "a path (.vdb: a grid file framed automatically; else a scene file) to an (H, W, 4) "
      "float32 array of premultiplied RGBA, the pixels `render` writes to an EXR. The "
      "keywords are the CLI's options (--no-shadows is shadows=False, --mode iso=L1,L2 is "
      "mode='iso', iso=[L1, L2], --light is lights=[{'dir': (x, y, z), 'color': (r, g, b), "
      "'intensity': k}]). output='x.exr' or '.png' also writes the image. With depth=True: "
      "(rgba, depth), depth (H, W).");
}

}  // namespace fieldvol_py
