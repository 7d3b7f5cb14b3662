// The shading's error along a piece of ray (marcher.h, Marcher::refineShading). The
// interval bisection (sample_schedule.h) bounds the opacity's error only: a piece it
// accepts is one sample at its midpoint, and the colour there (albedo, normal, light)
// stands for the whole piece. Where the colour varies along the piece (bump-mapped
// normals, CT data, a texture), that one point is a quadrature with no error estimate.
// Here it gets one, as an embedded pair of rules: the midpoint's colour against the
// composite of the two halves' midpoints. Their difference, times what the piece gives
// the pixel, is the estimate; within the budget (half the tolerance), the halves'
// composite is kept (the better rule), else each half is refined with half the budget,
// down to the bisection's finest piece. In dvr only the colour changes: the alpha is
// the opacity test's, so fields that only shade (a bump map) leave the alpha alone. The
// halves of a dvr piece take its sample's light (Context::givenLight): what varies along
// a piece is refined (albedo, normals, textures), the light is the cache's business
// (its own light per point cost 2.4x the time on fig1a for 1.3x lower error). npr's
// halves compute their own light, which its transfer function thresholds; and npr's
// alpha is its transfer function's, which can threshold or saturate inside a piece, so
// there the alpha is refined with the colour (the estimate is the premultiplied
// colour's and the alpha's difference) and the refinement is a search for where they
// jump: each half keeps the whole budget (halving it, as for smooth colour, halves it
// as fast as the jump's share of a piece shrinks, so the search never settles), down to
// step / 256. fig2d against the fixed lattice at step / 64, 64^2: RMSE 0.0036 -> 0.0031,
// max 0.082 -> 0.034. npr refines on the cell walk (grids) too, each Gauss point over
// the piece of its length centred on it (fig2d indirect: 0.0106 -> 0.0041); dvr does
// not there.
#include "marcher.h"

#include <algorithm>
#include <cmath>

namespace render {
namespace detail {

namespace {

struct Piece {
  vec3 P;   // premultiplied colour: what the piece gives per unit of light reaching it
  float A;  // alpha
};

}  // namespace

vec3 Marcher::refinedColour(Context& c, const Ray& ray, const dvec3& mid, double len,
                            const vec3& col, float a, float reach,
                            const PairShader& pair, float* alphaOut) const {
  const bool withAlpha = alphaOut != nullptr;
  // dvr: the bisection's finest piece (kMaxDepth levels); npr, whose colour and opacity
  // jump where its transfer function thresholds: finer, see below.
  const double finest = step_ / (withAlpha ? 256 : 16);
  const float split = withAlpha ? 1.f : 0.5f;
  const dvec3 dir = ray.dir;
  auto put = [&](int slot, const dvec3& p) {
    c.x[slot] = float(p.x - origin_.x);
    c.y[slot] = float(p.y - origin_.y);
    c.z[slot] = float(p.z - origin_.z);
    c.idx[slot] = slot;
  };
  // The piece of length `len` centred at `mid`, whose one-point rule gave (col, a);
  // `reach`: the weight in the pixel of what reaches the piece.
  auto refine = [&](auto&& self, const dvec3& mid, double len, const vec3& col, float a,
                    float reach, float budget) -> Piece {
    const Piece one{a * col, a};
    // All the piece gives the pixel is within the budget: so is any error of its colour
    // (taken as at most 1 per channel); with the alpha refined too, all that reaches it.
    // Or it is the finest piece.
    if (!(len > 1.5 * finest) || !(reach * (withAlpha ? 1.f : a) > budget)) return one;
    const dvec3 m1 = mid - 0.25 * len * dir, m2 = mid + 0.25 * len * dir;
    put(K, m1);
    put(K + 1, m2);
    vec3 cs[2];
    float as[2];
    pair(c, float(0.5 * len / delta_), reach, cs, as);
    const vec3 c1 = cs[0], c2 = cs[1];
    const float a1 = as[0], a2 = as[1];
    const Piece two{a1 * c1 + (1.f - a1) * a2 * c2, 1.f - (1.f - a1) * (1.f - a2)};
    // (colours compared at the one-point alpha when the alpha is not this test's; else
    // what the piece gives, premultiplied, and its alpha)
    const vec3 d = withAlpha ? two.P - one.P : a * ((two.A > 0.f ? two.P / two.A : vec3(0)) - col);
    const float dA = withAlpha ? std::fabs(two.A - one.A) : 0.f;
    const float err = reach * std::max({std::fabs(d.r), std::fabs(d.g), std::fabs(d.b), dA});
    if (err <= budget) return two;
    const Piece f = self(self, m1, 0.5 * len, c1, a1, reach, split * budget);
    const Piece b = self(self, m2, 0.5 * len, c2, a2, reach * (1.f - f.A), split * budget);
    return {f.P + (1.f - f.A) * b.P, 1.f - (1.f - f.A) * (1.f - b.A)};
  };
  const Piece p = refine(refine, mid, len, col, a, reach, float(s_.tolerance) / 2);
  // dvr: the colour only: the alpha stays the opacity test's (within its own
  // tolerance), so what the shading fields (a bump map's geometry, say) change is the
  // colour alone.
  if (withAlpha) *alphaOut = p.A;
  return p.A > 0.f ? p.P / p.A : col;
}

void Marcher::refineShading(Context& c, FieldSampler& S, const Ray& ray, int q, float pathT,
                            bool events) const {
  const int i = c.idx[q];
  const float a0 = c.w[q];
  if (!(a0 > 0.f) || !(a0 < 1.f) || c.opaque[q]) return;
  if (events && (c.refl[q] > 0.f || c.refr[q] > 0.f)) return;
  // dvr's pair: optical depth, the shading fields and the lights at the two points
  auto pair = [&](Context& c, float ratio, float reach, vec3* col, float* alpha) {
    S.opticalDepth(c.x + K, c.y + K, c.z + K, c.op + K, 2);
    ShadingBlock blk = c.block(K);
    S.shading(c.x + K, c.y + K, c.z + K, 2, blk);
    c.n.opacity += 2;
    c.n.shading += 2;
    for (int k = 0; k < 2; ++k) alpha[k] = alphaOf(c.op[K + k], ratio);
    for (int k = 0; k < 2; ++k) {
      c.opaque[K + k] = !(alpha[k] < 1.f);
      c.eyeW[K + k] = reach * (k == 0 ? alpha[0] : (1.f - alpha[0]) * alpha[1]);
    }
    c.givenLight = c.lightT[q];
    shade(c, 2, ray.dir, K);
    c.givenLight = nullptr;
    for (int k = 0; k < 2; ++k) col[k] = vec3(c.r[K + k], c.g[K + k], c.b[K + k]);
  };
  const dvec3 mid = origin_ + dvec3(c.x[i], c.y[i], c.z[i]);
  const vec3 col = refinedColour(c, ray, mid, double(c.rat[i]) * delta_,
                                 vec3(c.r[q], c.g[q], c.b[q]), a0, pathT, pair);
  c.r[q] = col.r;
  c.g[q] = col.g;
  c.b[q] = col.b;
}

}  // namespace detail
}  // namespace render
