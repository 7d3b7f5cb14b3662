// The rendering policy: what the renderer chooses when a caller leaves a choice open,
// settled here for the render CLI, `vdbtools bench` and the tests alike. Per input kind
// (a scene's live fields, a scene with voxelize's grids, a .vdb file on its own): the
// stepping (adaptive, or the fixed lattice when a step is asked for) and its step, the
// shadow-ray step, the light cache's spacing and exact-ray threshold, the default view
// (the scene's camera, or a grid file framed automatically from a three-quarter view
// with the file's up axis), and the estimate of the
// work a render asks for, by which absurd requests are refused before they start.
#pragma once
#include "field/scene.h"
#include "render/geometry.h"
#include "render/grid_source.h"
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

// An upper estimate of the samples along the primary rays: pixels x spp rays, each
// crossing the source's bounds' diagonal in steps of the step (the fixed lattice, the
// interval bisection's pieces before bisection) or of half a cell (the cell walk on a
// source with a cell lattice). Shadow rays and the ray tree come on top.
struct WorkEstimate {
  double rays = 0;
  double samplesPerRay = 0;
  double samples() const { return rays * samplesPerRay; }
  double diagonal = 0;  // of the source's bounds, world units
  bool cellWalk = false;
};
WorkEstimate estimateWork(const FieldSource& source, const IntegratorSettings& settings);

// Throws std::runtime_error when the estimate passes maxSamples: the message gives the
// estimate, its parts, and the step (or, for the cell walk, the spp) that would fit.
// Measured on this 2-core machine: 1-5 million primary samples a second (fig1a 5 M/s,
// smoke.cvg at a 0.001 step 0.8 M/s with its shadow rays), so 1e11 is a day's work.
void checkWork(const WorkEstimate& w, const IntegratorSettings& settings, double maxSamples);

struct View {
  dvec3 eye, lookAt, up;
};

// The up axis a grid file is framed with, and why (for the CLI's report):
//  - our files: the scene's up axis, recorded by voxelize (fileio/scene_axes.h);
//  - a creator naming Blender (Z-up): +z; Houdini, Maya, Bifrost, EmberGen (Y-up): +y;
//  - otherwise, from the shape: +z when the active bounds are taller along z than 1.25
//    times both other extents (a plume rising in a Z-up tool: the Blender smoke of
//    ../shared/data, which carries no creator), else +y, OpenVDB's and most tools' up.
// `render --up` overrides it.
struct UpAxis {
  dvec3 up{0, 1, 0};
  std::string reason;
};
UpAxis fileUpAxis(const FileAxesFacts& facts, const Aabb& bounds);

// Automatic framing: a three-quarter view of the bounds' centre from where the bounding
// sphere fills a vertical field of view of fovDegrees, `up` up. The eye lies 45 degrees
// round from the front (+z for a Y-up file, -y for a Z-up one: Blender's front view)
// towards +x, and 30 degrees above the horizontal plane.
View frameBounds(const Aabb& bounds, double fovDegrees, const dvec3& up = {0, 1, 0});

// The default view: the scene's camera; a grid file with active voxels (bounds not
// empty) framed automatically with `up`.
View defaultView(InputKind kind, const field::Scene& scene, const Aabb& bounds,
                 double fovDegrees, const dvec3& up = {0, 1, 0});

}  // namespace render
