// The ray marcher's shared state, private to librender: the per-thread Context (sample
// batches, samplers, span walkers), the hash that places stratified and jittered
// samples, and the Marcher class whose members are defined one concern per file:
// integrator.cpp (set-up from the settings), sample_schedule.h (where a ray is sampled:
// the cell walk, interval bisection, the fixed lattice), lighting.cpp (shading, shadow
// rays, the boundary search), shading_refinement.cpp (the shading's error along a
// piece), ray_tree.cpp (dvr as a ray tree of reflection and refraction),
// modes.cpp (dvr with a tuple transfer function, mip, iso) and render_image.cpp (the
// pixel loop over tiles and threads).
#pragma once
#include "field/batch_eval.h"
#include "light_cache.h"
#include "render/integrator.h"
#include "render/occupancy.h"
#include "sample_schedule.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace render {
namespace detail {

constexpr int K = 64;  // samples evaluated per batch along a ray
// Per-sample arrays hold two more: scratch slots at K, K + 1 (shading_refinement.cpp).
constexpr int KS = K + 2;
constexpr int kLightSlots = 8;  // lights whose transmittance a sample keeps (Context::lightT)
constexpr double kShellSkip = 8;  // steps: the longest mirror shell a reflected ray skips
constexpr int kSurfaceExit = 8;   // steps: the deepest an opaque sample's own surface is left
constexpr int kSurfaceBisections = 10;  // adaptive: where a shadow ray leaves opaque matter, to step / 1024


// alpha for a step from the optical depth per Delta: -expm1(-tau * ratio); tau = inf
// gives 1, tau = 0 gives 0, never NaN.
inline float alphaOf(float tau, float ratio) {
  return tau > 0.f ? -std::expm1(-tau * ratio) : 0.f;
}

inline uint32_t hash32(uint32_t x) {  // lowbias32
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}
inline float uniform(uint32_t a, uint32_t b, uint32_t c) {
  uint32_t h = hash32(a * 0x9E3779B1u ^ hash32(b * 0x85EBCA77u ^ hash32(c + 0x165667B1u)));
  return (h >> 8) * (1.0f / 16777216.0f);
}

struct Counters {
  uint64_t rays = 0, opacity = 0, shading = 0, shadow = 0, secondary = 0, bends = 0;
  int maxLevel = 0;
};

struct Context {
  std::unique_ptr<FieldSampler> sampler;  // what primary rays see
  // Per class of rays (effect flags): the sampler whose opacity that class sees; all
  // `sampler` unless the source has views.
  std::unique_ptr<FieldSampler> ownViews[2];
  FieldSampler* view[field::kNumRayClasses] = {nullptr, nullptr, nullptr};
  std::unique_ptr<SpanWalker> walk, shadowWalk;  // primary and shadow rays
  // Secondary rays of the ray tree: one walker per recursion level, made on demand.
  std::vector<std::unique_ptr<SpanWalker>> nested;
  std::function<std::unique_ptr<SpanWalker>()> makeWalker;
  float x[KS], y[KS], z[KS], t[KS], op[KS], w[KS];
  // Per listed sample: its weight in the pixel (the ray's path weight x the
  // transmittance up to it x its alpha), which bounds what an error in its cached light
  // transmittance costs the pixel (lighting.cpp); npr: all the ray has left (it may
  // raise any opacity to 1); 0 where not known (iso: the spread alone decides).
  float eyeW[KS];
  float rat[KS];  // per sample: the length it stands for / Delta (sample_schedule.h)
  int seq[KS];    // per sample: consecutive exactly where the pieces adjoin
  float r[KS], g[KS], b[KS], ka[KS], kd[KS], ks[KS], shin[KS], gx[KS], gy[KS], gz[KS];
  float refl[KS], refr[KS], ior[KS], recv[KS];
  float sx[K], sy[K], sz[K], sop[K], st[K], srat[K];
  int sseq[K];
  int idx[KS];
  // Listed samples that are opaque (alpha 1: a hard surface, such as a level set's
  // inside): lit from where their shadow ray leaves the matter they lie in.
  bool opaque[KS];
  float lum[KS];  // the illumination L at shaded samples (render/npr.h)
  // Per shaded sample and light (the first kLightSlots): the transmittance it used, -1
  // where none was computed. With givenLight set, shade() takes those values instead
  // of computing them (shading_refinement.cpp: the points that halve a piece take the
  // light of its sample).
  float lightT[KS][kLightSlots];
  const float* givenLight = nullptr;
  std::unique_ptr<field::BatchEvaluator> npr[4];  // opacity, red, green, blue
  Counters n;
  // Rendering the extra samples of adaptive anti-aliasing: the light cache interpolates
  // everywhere (the pixel's first sample took the exact shadow rays its spread asked for;
  // the extra samples resolve geometry within the pixel and are averaged).
  bool refining = false;
  // The block from list position `at` on (shading_refinement.cpp's scratch slots: K).
  ShadingBlock block(int at = 0) {
    std::fill(recv + at, recv + KS, 1.f);  // sources without receives_shadows leave it
    return {r + at, g + at, b + at, ka + at, kd + at, ks + at, shin + at, gx + at, gy + at,
            gz + at, refl + at, refr + at, ior + at, recv + at};
  }
  SpanWalker* walker(int nest) {
    if (nest == 0) return walk.get();
    while (int(nested.size()) < nest) nested.push_back(makeWalker());
    return nested[size_t(nest - 1)].get();
  }
};

// Empty-space skipping for `source`: sources with their own span walker (grids: a
// hierarchical DDA over the tree) need the uniform occupancy grid only for its bounds;
// the others walk it (integrator.cpp).
bool hasOwnWalker(const FieldSource& source);
std::unique_ptr<OccupancyGrid> makeOccupancy(const FieldSource& source, int maxCells = 64);
std::unique_ptr<SpanWalker> makeSpanWalker(const FieldSource& source, const OccupancyGrid& occ);

class Marcher {
 public:
  Marcher(const FieldSource& src, const OccupancyGrid& occ, const IntegratorSettings& s);

  double step() const { return step_; }
  bool cells() const { return cells_; }
  bool intervals() const { return intervals_; }
  bool adaptive() const { return cells_ || intervals_; }  // not the fixed lattice

  // A ray's samples (sample_schedule.h) over [tStart, tFar]: the cell walk from tStart
  // where the marcher has one, else the fixed lattice from its first sample tFixed (a
  // jitter, half a step) in the walker's spans from tStart.
  void beginSamples(SampleSchedule& q, SpanWalker* w, FieldSampler* S, const Ray& ray,
                    double tFixed, double tStart, double tFar, bool primary, double step,
                    float ratio) const {
    if (cells_) q.beginCells(w, ray, tStart, tFar, lattice_, S, delta_, primary, origin_);
    else if (intervals_)  // shadow rays: 4 times the tolerance (pieces down to 1/16 as well:
      // fig1b's shell against a step/16 lattice, RMSE 0.0034 -> 0.0026 for 11% more time)
      q.beginIntervals(w, ray, tStart, tFar, step, S, delta_, primary ? tolTau_ : 4 * tolTau_, 4,
                       origin_);
    else q.beginFixed(w, ray, tFixed, tStart, tFar, step, ratio, origin_);
  }

  // lighting.cpp
  // Transmittance from p towards the light through the whole source. `fromSurface`: p
  // lies just inside an opaque surface (a sample is up to a step inside it); the ray
  // starts where it leaves that matter, found at the primary step (at most kSurfaceExit
  // steps: further on, the object shadows itself), then, on the adaptive schedules, by
  // bisection to 1/1024 of a step. Counting the surface's own matter
  // would shade the lit side with its own shadow, as speckle where the jitter decides.
  float shadow(Context& c, const dvec3& p, const LightDesc& L, bool fromSurface = false) const;
  // Where a ray crosses the boundary of matter (a sample of alpha > 0) between `in` (in
  // matter) and `out` (empty): bisection to a 1/1024 of the segment. Returns the last
  // point found in matter; N (facing against dir) becomes the geometry normal there
  // when it has one. Refraction bends the ray at this point rather than at the sample
  // up to a step behind the surface (which offsets the refracted view systematically).
  dvec3 boundary(Context& c, FieldSampler& S, dvec3 in, dvec3 out, const dvec3& dir,
                 dvec3& N) const;
  // Where a ray enters opaque matter (optical depth infinite: opacity 1 in the field,
  // a hard surface such as `cond ? 1 : 0`) between `before` (not opaque) and `at`
  // (opaque): bisection on tau to the step / 1024. Returns the first point found in the
  // opaque matter. An opaque sample is shaded there, not at its piece's midpoint: the
  // sample lies up to a piece behind the surface, which at grazing incidence
  // moves the shaded point across a texture's edge (smoke's checker floor), and the
  // offset differs between schedules and steps.
  dvec3 surfaceEntry(Context& c, FieldSampler& S, dvec3 before, dvec3 at) const;
  // Shade the samples listed in c.idx[first..first + m) (their attributes already in
  // the block arrays at the same list positions); writes RGB into r/g/b.
  void shade(Context& c, int m, const dvec3& viewDir, int first = 0) const;

  // shading_refinement.cpp
  // What the two points in the scratch slots K, K + 1 give (their positions set): their
  // colours and their alphas for pieces of `ratio` (length / Delta); `reach`: the weight
  // in the pixel of what reaches the piece they halve.
  // (A reference to the caller's lambda, not a std::function: no allocation per
  // sample.)
  class PairShader {
   public:
    template <class F>
    PairShader(F& f)  // NOLINT: from any callable of that signature, by reference
        : obj_(&f), call_([](void* o, Context& c, float ratio, float reach, vec3* col,
                             float* alpha) { (*static_cast<F*>(o))(c, ratio, reach, col, alpha); }) {}
    void operator()(Context& c, float ratio, float reach, vec3* col, float* alpha) const {
      call_(obj_, c, ratio, reach, col, alpha);
    }

   private:
    void* obj_;
    void (*call_)(void*, Context&, float, float, vec3*, float*);
  };
  // The colour of the piece of length `len` centred at `mid` whose one point gave
  // (col, a), refined as refineShading says; `reach`: as above; `pair` evaluates halves.
  // With `alphaOut` (npr, whose transfer function makes the opacity), the alpha is
  // refined too and written there: the estimate is then what the piece gives the pixel,
  // premultiplied colour and alpha.
  vec3 refinedColour(Context& c, const Ray& ray, const dvec3& mid, double len, const vec3& col,
                     float a, float reach, const PairShader& pair, float* alphaOut = nullptr) const;
  // The shading's error along the pieces the opacity test accepted (interval bisection):
  // a listed sample q stands for its piece with one shaded point, its midpoint. Where
  // what it gives the pixel could be off by more than the tolerance (one point against
  // the two halves' midpoints, composited), the piece is halved, down to the finest
  // piece, and q's colour becomes the pieces' composite (its alpha stays). Samples that
  // are opaque keep their point, and so do those that reflect or refract when `events`
  // (the ray tree may spawn rays here). `pathT`: the weight in the pixel of what reaches
  // the sample (the path weight times the transmittance before it).
  void refineShading(Context& c, FieldSampler& S, const Ray& ray, int q, float pathT,
                     bool events) const;
  float spreadFor(const Context& c, int q, const vec3& albedo, const LightDesc& L) const;

  // ray_tree.cpp
  // dvr as a ray tree (section 4.3). Front-to-back compositing of one ray; at samples
  // with reflection > 0 and a normal, the proportion `reflection` of the sample's
  // weight goes to a reflected ray (one per contiguous run of reflecting samples, from
  // the run's weighted mean position and normal) traced by this same function; where
  // the refractive index changes between consecutive samples of a refracting object
  // (refraction > 0, a normal), the ray itself bends by Snell's law (total internal
  // reflection: mirrors) and goes on, the proportion 1 - refraction going on unbent as
  // a secondary ray. `level`: events so far on this path (at most maxDepth); `nest`:
  // the recursion depth; `pathW`: this ray's weight in the pixel; out: colour and
  // alpha = 1 - the fraction of the (uniform) background the ray tree sees.
  void trace(Context& c, Ray ray, double tNear, double tFar, float jitter, int level, int nest,
             float pathW, bool refract, bool startsInside, float* out, float* depth,
             bool leavesShell = false) const;
  void dvr(Context& c, const Ray& ray, double tNear, double tFar, float jitter, float* out,
           float& depth, bool startsInside) const;

  // modes.cpp
  // dvr with the scene's tuple transfer function: every sample with non-zero opacity
  // is shaded first (npr needs its light), npr gives its final opacity and colour, then
  // the samples are composited front to back.
  void dvrNpr(Context& c, const Ray& ray, double tNear, double tFar, float jitter, float* out,
              float& depth) const;
  void mip(Context& c, const Ray& ray, double tNear, double tFar, float jitter, float* out,
           float& depth) const;
  void iso(Context& c, const Ray& ray, double tNear, double tFar, float jitter, float* out,
           float& depth) const;

 private:
  const FieldSource& src_;
  const OccupancyGrid& occ_;
  const IntegratorSettings& s_;
  double step_, delta_, shadowStep_;
  dvec3 origin_;
  float ratio_, shadowRatio_;
  int maxDepth_ = 0;
  float minContribution_ = 0.01f;
  float termAlpha_ = 0.995f;  // a ray ends at this accumulated opacity
  double reflectOffset_ = 0;
  float cacheSpread_ = 0.3f;
  // The light cache's share of the tolerance: a sample whose cached transmittance could
  // be off by more than this in the pixel gets its own shadow ray (0: spread only).
  float cacheBudget_ = 0.f;
  std::vector<vec3> toLight_;  // per light: the unit direction towards a directional one
  std::vector<std::unique_ptr<LightCache>> caches_;
  // The cell walk (sample_schedule.h) for dvr's primary rays and every shadow ray where
  // the source has a lattice;
  bool cells_ = false;
  CellLattice lattice_{};
  // The interval bisection (sample_schedule.h) where the source bounds tau over boxes.
  bool intervals_ = false;
  double tolTau_ = 0;
};

}  // namespace detail
}  // namespace render
