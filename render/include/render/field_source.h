// The one interface the integrator samples. A LiveSource evaluates a compiled scene's
// fields (the direct path); a GridSource samples OpenVDB grids (the indirect path and
// third-party files). Everything else — step control, opacity correction, shading,
// shadows, early termination, empty-space skipping — lives in the shared integrator,
// so direct-versus-indirect comparisons isolate the representation.
#pragma once
#include "field/ray_class.h"
#include "render/geometry.h"

#include <cstddef>
#include <memory>
#include <string>

namespace render {

// Shading attributes of n samples, structure of arrays (each pointer n floats).
struct ShadingBlock {
  float *r, *g, *b;            // albedo
  float *ka, *kd, *ks, *shin;  // Phong coefficients and exponent
  float *gx, *gy, *gz;         // gradient of the geometry field (unnormalised)
  float *refl, *refr, *ior;    // reflection, refraction proportions; refractive index
  // How much the lights' shadow rays count at the sample (the `receives_shadows` effect
  // flag: 1 shadowed as usual, 0 lit unoccluded). Preset to 1 by the integrator: a
  // source without the field leaves it alone.
  float* recv;
};

using field::RayClass;

// Ray-tree depth control a source carries from its scene (the render block's
// max_depth and min_contribution); IntegratorSettings may override it.
struct RayTreeLimits {
  int maxDepth = 3;
  double minContribution = 0.01;
  double terminationAlpha = 0.995;  // rays end at this accumulated opacity
};

// Per-thread sampling state (evaluator scratch, grid accessors). Not thread-safe.
// Sample positions are float coordinates relative to the source's origin() (a local
// frame, so objects far from the world origin keep their precision); boxes given to
// maxOpacity are in world coordinates.
class FieldSampler {
 public:
  virtual ~FieldSampler() = default;
  // Opacity for the source's sampling distance Delta at n points, in [0, 1].
  virtual void opacity(const float* x, const float* y, const float* z, float* out,
                       size_t n) = 0;
  // Shading attributes at n points (only called where opacity > 0).
  virtual void shading(const float* x, const float* y, const float* z, size_t n,
                       ShadingBlock& out) = 0;
  // Optical depth per Delta, tau = -ln(1 - O) (infinite where O = 1): the integrator
  // composites alpha = 1 - exp(-tau * step / Delta), the paper's correction written
  // with one transcendental per sample. Grids override it (tau = sigma * Delta
  // directly); the default converts opacity().
  virtual void opticalDepth(const float* x, const float* y, const float* z, float* out,
                            size_t n);
  // The scalar that iso-surface mode extracts levels of: the geometry field (the
  // opacity where the object has none).
  virtual void scalar(const float* x, const float* y, const float* z, float* out,
                      size_t n) = 0;
  // Conservative upper bound of the opacity over a box (used for empty-space skipping).
  virtual double maxOpacity(const Aabb& box) = 0;
  // Conservative bounds [lo, hi] of the optical depth per Delta over a box in the
  // samplers' local frame (live fields: the interval evaluator on this class's opacity).
  // false: not known (the integrator then marches the fixed lattice).
  virtual bool tauRange(const Aabb& /*localBox*/, float& /*lo*/, float& /*hi*/) { return false; }
  // Sources with a cell lattice (FieldSource::cellLattice): the range [lo, hi] of the
  // optical depth per Delta that samples inside the cells of lattice block (bx, by, bz)
  // (index coordinates [8 b, 8 b + 8) per axis) can take. false: not known.
  virtual bool blockTauRange(int /*bx*/, int /*by*/, int /*bz*/, float& /*lo*/, float& /*hi*/) {
    return false;
  }
  // The same for one cell (cx, cy, cz) (index coordinates [c, c + 1]): the range of its
  // eight corner values, which bounds the trilinear interpolant inside it.
  virtual bool cellTauRange(int /*cx*/, int /*cy*/, int /*cz*/, float& /*lo*/, float& /*hi*/) {
    return false;
  }
};

// The lattice on which a source's optical depth is the trilinear interpolant of values at
// integer index coordinates (grids: the voxel centres): index = A * local + b, with local
// the samplers' coordinates (relative to FieldSource::origin()). Inside one unit cell the
// optical depth along a ray is a cubic in the ray parameter, so two-point Gauss-Legendre
// integrates it exactly; the integrator's cell walk does that (sample_schedule.h).
struct CellLattice {
  double A[3][3];  // A[r][c]: index axis r from local axis c
  double b[3];
};

// Per-thread, per-ray empty-space skipping: the intervals of a ray outside which the
// opacity is provably zero. Not thread-safe; one per ray in flight (a shadow ray started
// while a primary ray is marched needs its own).
class SpanWalker {
 public:
  virtual ~SpanWalker() = default;
  // Start a ray; spans are reported inside [t0, t1].
  virtual void begin(const Ray& ray, double t0, double t1) = 0;
  // The next interval [a, b] (a >= the previous b, within [t0, t1]) that may hold
  // non-zero opacity; false when the ray has none left. Samples outside every reported
  // interval would have opacity zero.
  virtual bool next(double& a, double& b) = 0;
};

class FieldSource {
 public:
  virtual ~FieldSource() = default;
  virtual std::unique_ptr<FieldSampler> makeSampler() const = 0;
  // A sampler whose opacity is what rays of class `c` see (per-object effect flags:
  // an object may be invisible to primary rays and still cast shadows). Its maxOpacity
  // and the source's span walkers bound every class's opacity. The default: every
  // class sees the same opacity.
  virtual std::unique_ptr<FieldSampler> makeSampler(RayClass /*c*/) const {
    return makeSampler();
  }
  // Whether some class of rays sees a different opacity (makeSampler(c) differs).
  virtual bool hasViews() const { return false; }
  // A box outside which opacity is zero (world coordinates).
  virtual Aabb bounds() const = 0;
  // The origin of the samplers' local frame (world coordinates).
  virtual dvec3 origin() const { return dvec3(0); }
  // The global sampling distance Delta the opacity is defined for.
  virtual double samplingDistance() const = 0;
  // A sensible default ray-marching step (Delta for live fields, one voxel for grids):
  // the fixed lattice's step, the interval bisection's first pieces, the offsets of
  // secondary rays.
  virtual double defaultStep() const = 0;
  // The finest useful size of an empty-space cell (voxel-node size for grids).
  virtual double minCellSize() const { return 0.0; }
  virtual std::string describe() const = 0;
  // The scene's ray-tree limits (defaults when the source has no scene).
  virtual RayTreeLimits rayTree() const { return RayTreeLimits(); }
  // Optional bulk form of maxOpacity for the whole empty-space grid (n[0] x n[1] x n[2]
  // cells of size `cell` from `origin`, x fastest): grids rasterise their active nodes
  // instead of answering per cell. Returns false when not provided.
  // Empty-space skipping along rays provided by the source itself (grids: a
  // hierarchical DDA over the tree's active topology). nullptr (the default): the
  // integrator walks its uniform occupancy grid (maxOpacity / fillOccupancy).
  virtual std::unique_ptr<SpanWalker> makeSpanWalker() const { return nullptr; }
  // The lattice of cellLattice above; false (the default): the optical depth is not
  // trilinear on a lattice (live fields, level sets, non-linear transforms).
  virtual bool cellLattice(CellLattice& /*out*/) const { return false; }
  // Fraction of the bounds the source's own walker may visit (statistics only).
  virtual double occupiedFraction() const { return 1.0; }
  virtual bool fillOccupancy(const dvec3& /*origin*/, const dvec3& /*cell*/,
                             const int* /*n*/, unsigned char* /*occ*/) const {
    return false;
  }
};

// The local-frame origin the sources use: the bounds' centre when it lies farther from
// the world origin than 16 times the bounds' longest side, else the world origin
// (keeping ordinary scenes' tapes exactly as written).
dvec3 localFrameOrigin(const Aabb& bounds);

}  // namespace render
