// The rendering policy: what the renderer chooses when a caller leaves a choice open,
// settled here for the render CLI, `vdbtools bench` and the tests alike. Per input kind
// (a scene's live fields, a scene with voxelize's grids, a .vdb file on its own): the
// stepping (adaptive, or the fixed lattice when a step is asked for) and its step, the
// shadow-ray step, the light cache's spacing and exact-ray threshold, and the default
// view (the scene's camera, or a grid file framed automatically).
#pragma once
#include "field/scene.h"
#include "render/geometry.h"
#include "render/integrator.h"

#include <string>

namespace render {

enum class InputKind {
  Scene,       // a scene's live fields (the direct path)
  SceneGrids,  // a scene with the grids voxelize wrote for it (the indirect path)
  GridFile,    // a .vdb file on its own (third-party files)
};

// The kind of `render INPUT [--volume VOLUME]`: a .vdb input (in any case) is a grid
// file, a scene with a volume the indirect path, a scene alone the direct path.
InputKind inputKind(const std::string& input, const std::string& volume);

// What the input offers the defaults: 0 where it has no such thing.
struct InputScales {
  double sceneStep = 0;  // the scene's render step (render { step })
  double liveStep = 0;   // the live source's default step (the sampling distance Delta)
  double voxelSize = 0;  // the grids' smallest voxel dimension
};

// The caller's requests (the render CLI's options); 0 (-1 for the spread): the default.
struct StepRequest {
  double step = 0;              // world units (--step)
  double stepVoxels = 0;        // voxels of the grids (--step-voxels); wins over step
  double shadowStepFactor = 0;  // shadow step / step (--shadow-step)
  double shadowSpread = -1;     // the light cache's exact-ray threshold (--shadow-spread)
  bool fixedSteps = false;      // the fixed lattice even where the cell walk applies
};

// Sets settings.stepping, step, shadowStepFactor and shadowCacheSpread. Stepping is
// Adaptive (the cell walk where the source has a lattice) unless a step is asked for
// (step, stepVoxels) or fixedSteps; the step is then the lattice's, else the nominal
// step (offsets of secondary rays, the light cache's spacing). The step: stepVoxels
// voxels, else the requested step, else the scene's step, else Delta; a grid file
// marches 2 voxels with shadow rays at the same step (factor 1) unless told otherwise.
// The spread: 0.3 for scenes, 1 (never an exact ray) for a grid file. Throws
// std::runtime_error for a negative stepVoxels or stepVoxels without grids.
void applyStepPolicy(InputKind kind, const InputScales& scales, const StepRequest& request,
                     IntegratorSettings& settings);

struct View {
  dvec3 eye, lookAt, up;
};

// Automatic framing: looking at the bounds' centre along -z from where the bounding
// sphere fills a vertical field of view of fovDegrees (up +y).
View frameBounds(const Aabb& bounds, double fovDegrees);

// The default view: the scene's camera; a grid file with active voxels (bounds not
// empty) framed automatically.
View defaultView(InputKind kind, const field::Scene& scene, const Aabb& bounds,
                 double fovDegrees);

}  // namespace render
