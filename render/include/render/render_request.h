// A render as its callers ask for it: every option of the render CLI as a value
// (RenderRequest), checked and turned into what the integrator runs (PreparedRender:
// the field source, the settings, the camera) in one place, so that the `render` CLI
// and the Python module (python/src/render.cpp) make the same image, bit for bit, from
// the same options. Parsing option text (WxH, x,y,z, light specs) stays with the
// callers; values a render cannot mean are refused here, before any work, with a
// std::runtime_error naming the option as the caller spells it.
#pragma once
#include "field/scene.h"
#include "render/camera.h"
#include "render/grid_source.h"
#include "render/integrator.h"
#include "render/live_source.h"
#include "render/render_policy.h"

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace render {

// Each member is one option of `render` (its name in the comment); std::optional and
// empty values: not given, the input's default.
struct RenderRequest {
  std::string gridFile;  // the .vdb input, or --volume with a scene
  std::string gridName;  // --grid
  bool overridesGiven = false;  // --set: the indirect path warns that it changes the live parts only
  std::optional<int> width, height;  // --res (both or neither); else the scene's render block
  std::optional<int> spp;            // --spp
  std::optional<double> tolerance;   // --tolerance (default 1/255)
  bool antiAlias = false;            // --anti-alias
  std::optional<int> maxSpp;         // --max-spp (default 256)
  bool jitter = false;               // --jitter
  std::optional<double> step;        // --step
  std::optional<double> stepVoxels;  // --step-voxels
  bool fixedSteps = false;           // --fixed-steps
  std::optional<double> shadowStep;  // --shadow-step
  std::optional<double> shadowSpread;  // --shadow-spread
  std::optional<double> fov;         // --fov
  std::optional<dvec3> eye, lookAt;  // --eye, --look-at
  std::optional<dvec3> up;  // --up: the camera's up, and a grid file's framing up axis
  std::vector<LightDesc> lights;     // --light (replace the scene's); empty: the scene's
  RenderMode mode = RenderMode::Dvr; // --mode
  std::vector<double> isoLevels;     // --mode iso=LEVELS
  bool noShadows = false;            // --no-shadows
  bool strict = false;               // --strict
  bool exactShadows = false;         // --exact-shadows
  bool flat = false;                 // --flat
  bool depth = false;                // --depth
  double absorb = 0.1, scatter = 1.5;  // --absorb, --scatter
  int threads = 0;                   // --threads
  double maxSamples = 1e11;          // --max-samples
  // How an error names an option, given its CLI name without dashes ("shadow-step"):
  // "--shadow-step" by default; the Python module names its keyword.
  std::function<std::string(const std::string&)> optionName;
  // Called with each warning as it arises (the CLI prints "render: warning: LINE"): a
  // clamped thread count, NaN voxels read as 0, grids from another scene, an npr block
  // outside dvr mode, a grid file with no active voxels. Null: not shown.
  std::function<void(const std::string&)> warn;
};

// A render ready to run: the source (live fields, grids with the live scene as their
// fallback, or a grid file), the integrator's settings and the camera.
struct PreparedRender {
  InputKind kind = InputKind::Scene;
  std::unique_ptr<LiveSource> live;
  std::unique_ptr<GridSource> grids;
  IntegratorSettings settings;
  std::optional<Camera> camera;
  // A grid file framed automatically with its up axis: "framing 'F' with up +z (recorded
  // by voxelize) (--up overrides)", which the CLI prints unless quiet; empty otherwise.
  std::string framing;

  const FieldSource& source() const;
};

// Checks `request` and sets up the render of `scene` (`scene` null: request.gridFile is
// a .vdb file rendered on its own, framed automatically; otherwise the scene's live
// fields, with request.gridFile the grids voxelize wrote for it, if given). Throws
// std::runtime_error naming the option or the file (GridSource's errors), and refuses
// a render over request.maxSamples (checkWork) or an image bigger than 3/4 of the RAM.
// Compiling the scene's npr block adds nodes to its DAG (hence not const).
PreparedRender prepareRender(field::Scene* scene, const RenderRequest& request);

// renderImage of the prepared render.
fileio::Image runRender(const PreparedRender& prepared, RenderStats* stats = nullptr);

}  // namespace render
