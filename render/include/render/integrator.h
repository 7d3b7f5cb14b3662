// The one ray marcher for the direct and the indirect path.
//
// Front-to-back emission-absorption compositing with the paper's opacity correction for
// each sample's length (O' = 1 - (1 - O)^(length/Delta), computed stably), samples placed
// by the adaptive, deterministic schedules (the cell walk on grids, interval bisection
// on live fields; render/src/sample_schedule.h) or the fixed lattice (optionally with
// a jittered first sample), optional adaptive anti-aliasing to a tolerance, early ray
// termination, empty-space skipping over an
// occupancy grid, Phong shading from the object's fields with normals from the gradient
// of its geometry field, and shadows attenuated by every semi-transparent object between
// the sample and each light. Modes: dvr (default), mip, iso (multiple semi-transparent
// iso-surfaces of the geometry field). dvr is a volume ray tracer (section 4.3):
// reflected rays from the `reflection` field, rays bent by Snell's law where the `ior`
// field changes in matter with `refraction` > 0 (total internal reflection included),
// under ray-tree depth control (docs/scene-language.md, "Reflection and refraction").
#pragma once
#include "fileio/image.h"  // the output
#include "render/camera.h"
#include "render/field_source.h"
#include "render/npr.h"
#include "render/pixel_deal.h"

#include <cstdint>
#include <functional>
#include <vector>

namespace render {

struct LightDesc {
  enum class Kind { Directional, Point } kind = Kind::Directional;
  dvec3 direction{-1, -1, -1};  // directional: the direction light travels
  dvec3 position{0, 0, 0};      // point
  dvec3 color{1, 1, 1};         // colour times intensity
};

enum class RenderMode { Dvr, Mip, Iso };

// How dvr places its samples along a ray. Adaptive: the cell walk on sources with a
// cell lattice (grids: transmittance exact for the trilinear model, no step parameter),
// the fixed lattice elsewhere; Fixed: always the lattice of `step` (with the jittered
// first sample), as `render --step` asks.
enum class Stepping { Adaptive, Fixed };

struct IntegratorSettings {
  int width = 512, height = 512;
  int spp = 1;  // every pixel: one sample at its centre, or spp stratified samples
  // The error allowed per pixel and channel of premultiplied RGBA: the interval
  // bisection's budget per piece of a ray (live fields), and with adaptivePixels the
  // refinement's stopping rule (render_image.cpp).
  double tolerance = 1.0 / 255;
  bool adaptivePixels = false;  // adaptive anti-aliasing (render --anti-alias)
  int maxSpp = 256;  // the refinement's cap per pixel
  double step = 0;          // world units; 0: the source's default step
  Stepping stepping = Stepping::Adaptive;
  RenderMode mode = RenderMode::Dvr;
  std::vector<double> isoLevels;
  float isoAlpha = 0.5f;    // opacity of each iso-surface
  bool shading = true;      // Phong; off: emission-absorption with the albedo only
  bool shadows = true;
  double shadowStepFactor = 2.0;  // shadow rays march at this multiple of the step
  // Light transmittance cached on a lattice (spacing: the shadow step, or this) and
  // interpolated, instead of one shadow ray per shaded sample.
  bool shadowCache = true;
  double shadowCacheSpacing = 0;
  // ... except where the 8 cached vertices around a sample differ by more than this
  // transmittance (hard shadow edges, surfaces of opaque objects): there the sample
  // gets its own shadow ray. 1: no such cap. Measured against exact shadows at 192^2
  // (fig4 / smoke.cvg, fixed lattice): RMSE 0.072 / 0.034 at 1, 0.0027 / 0.0008 at 0.3
  // (+36% / +13% shadow samples). Adaptive stepping (any spread) also gives a sample its
  // own ray where the spread times its weight in the pixel and its colour per unit of
  // light exceeds tolerance / 2, so the cache stays within the tolerance (lighting.cpp);
  // the fixed lattice at 1 always interpolates.
  double shadowCacheSpread = 0.3;
  // Rays end once their accumulated opacity reaches this. Negative: the source's (the
  // scene's render-block `termination_opacity`, 0.995 by default).
  double terminationAlpha = -1;
  // Ray-tree depth control (reflection and refraction, dvr mode): at most maxDepth
  // reflection / refraction events along one path, and no secondary ray whose colour
  // weight in the pixel is below minContribution. Negative: the source's values (the
  // scene's render block, via FieldSource::rayTree()).
  int maxDepth = -1;
  double minContribution = -1;
  std::vector<LightDesc> lights;
  dvec3 ambientLight{1, 1, 1};
  // Composited behind the volume: each pixel gets background * (1 - alpha) added to
  // its colour, and then is opaque (alpha 1). Black (the default) leaves the image as
  // rendered, with the volume's alpha.
  dvec3 background{0, 0, 0};
  bool depth = false;       // fill fileio::Image::depth
  // The scene's tuple transfer function (render/npr.h), applied after lighting in dvr
  // mode on both paths; nullptr: none.
  std::shared_ptr<const NprProgram> npr;
  // The fixed lattice's first sample along each ray: jittered by a hash of (pixel,
  // sample, seed) (the stochastic sampler: noise instead of banding), or, by default,
  // half a step in (deterministic).
  bool jitter = false;
  uint32_t seed = 1;
  int threads = 0;          // 0: all cores
  // Cells along the longest axis of the empty-space grid over live fields (one interval
  // evaluation each, at most this cubed). Tiny images (the fuzzer's) need fewer.
  int occupancyCells = 64;
  std::function<void(double)> progress;  // fraction done, from any thread
  // A render over several processes (render/pixel_deal.h): this one renders the tiles
  // dealt to it; the image is complete on the deal's root only. Null: all of it here.
  PixelDeal* deal = nullptr;
};

struct RenderStats {
  double seconds = 0;
  uint64_t rays = 0;
  uint64_t opacitySamples = 0;   // field evaluations of opacity (primary rays)
  uint64_t shadingSamples = 0;   // shading-attribute evaluations
  uint64_t shadowSamples = 0;    // opacity evaluations on shadow rays
  uint64_t secondaryRays = 0;    // reflected and unbent-transmitted rays spawned
  uint64_t bends = 0;            // refraction / total-internal-reflection events
  int maxLevel = 0;              // deepest ray-tree level reached
  double occupiedFraction = 0;   // of the empty-space grid
  bool cellWalk = false;         // dvr sampled by the cell walk (else the fixed lattice)
  bool intervalBisection = false;  // ... or by the interval bisection (live fields)
  uint64_t refinedPixels = 0;    // adaptive anti-aliasing: pixels given more samples
  uint64_t cappedPixels = 0;     // ... of which reached maxSpp before the tolerance
  // The estimated RMS error of the image from the anti-aliasing (over all pixels: the
  // last level's change at refined pixels, 0 elsewhere).
  double pixelErrorRms = 0;
};

fileio::Image renderImage(const FieldSource& source, const Camera& camera,
                  const IntegratorSettings& settings, RenderStats* stats = nullptr);

// Mirror direction of d about the normal n (either orientation; n unit length).
dvec3 reflectDirection(const dvec3& d, const dvec3& n);
// Snell's law: the direction of the unit ray d after crossing, from index n1 into
// index n2, a boundary with unit normal n (either orientation). Returns false on total
// internal reflection, with `out` the mirror direction.
bool refractDirection(const dvec3& d, const dvec3& n, double n1, double n2, dvec3& out);

// The optical depth -ln T along the straight segment from -> to as dvr's adaptive
// stepping integrates it (for tests): the cell walk on a grid's lattice, the interval
// bisection of `step` within `tolerance` on live fields; `primary` as for primary rays
// (else shadow rays); `samples` (optional) receives the number of samples. NaN when the
// source has neither (the fixed lattice).
double adaptiveOpticalDepth(const FieldSource& source, const dvec3& from, const dvec3& to,
                            double step, double tolerance, bool primary,
                            uint64_t* samples = nullptr);

// Transmittance along a straight segment through the source (for tests): the product
// of (1 - O') over samples at `step`.
double transmittance(const FieldSource& source, const dvec3& from, const dvec3& to,
                     double step);

}  // namespace render
