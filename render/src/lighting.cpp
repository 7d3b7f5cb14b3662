// Lighting in the ray marcher (marcher.h): Phong shading of a batch of samples with
// the lights' transmittance (cached, light_cache.h, where the cache's error stays
// within its share of the tolerance, else exact shadow rays), the shadow ray itself
// (leaving an opaque sample's own matter first), and the bisection that finds where a
// ray leaves matter (for refraction).
#include "marcher.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace render {
namespace detail {

float Marcher::shadow(Context& c, const dvec3& p, const LightDesc& L, bool fromSurface) const {
  dvec3 dir;
  double tmax;
  if (L.kind == LightDesc::Kind::Directional) {
    dir = -glm::normalize(L.direction);
    tmax = std::numeric_limits<double>::infinity();
  } else {
    dir = L.position - p;
    tmax = glm::length(dir);
    if (!(tmax > 0)) return 1.f;
    dir /= tmax;
  }
  Ray ray{p, dir};
  double t0, t1;
  if (!intersect(ray, occ_.bounds(), 0.0, tmax, t0, t1)) return 1.f;
  float T = 1.f;
  double tStart = std::max(t0, 0.0);
  if (fromSurface) {
    int k = 0;
    for (; k < kSurfaceExit; ++k) {
      const dvec3 q = p + (k + 0.5) * step_ * dir - origin_;
      float x = float(q.x), y = float(q.y), z = float(q.z), tau;
      c.view[int(RayClass::Shadow)]->opticalDepth(&x, &y, &z, &tau, 1);
      ++c.n.shadow;
      if (!std::isinf(tau)) break;
    }
    if (k == kSurfaceExit) return 0.f;
    if (adaptive()) {
      // The adaptive schedules start where the ray leaves the opaque matter, found by
      // bisection between the last opaque probe (or p) and the first one out: starting
      // at the probe instead would skip up to a step of what lies just outside (a
      // shell's soft edge is its surface's self-shadow).
      double in = k > 0 ? (k - 0.5) * step_ : 0.0, out = (k + 0.5) * step_;
      for (int it = 0; it < kSurfaceBisections; ++it) {
        const double mid = 0.5 * (in + out);
        const dvec3 q = p + mid * dir - origin_;
        float x = float(q.x), y = float(q.y), z = float(q.z), tau;
        c.view[int(RayClass::Shadow)]->opticalDepth(&x, &y, &z, &tau, 1);
        ++c.n.shadow;
        (std::isinf(tau) ? in : out) = mid;
      }
      tStart = std::max(tStart, out);
    } else {
      tStart = std::max(tStart, k * step_);  // the fixed lattice: its midpoint half a step out
    }
  }
  // The fixed lattice by the midpoint rule: sample k stands for [t0 + k h, t0 + (k + 1) h]
  // (starting a whole step out would drop the first half step of optical depth next to
  // the point); or the cell walk, exact for the trilinear model.
  FieldSampler* S = c.view[int(RayClass::Shadow)];
  SampleSchedule sched;
  beginSamples(sched, c.shadowWalk.get(), S, ray, tStart + 0.5 * shadowStep_, tStart, t1, false,
               shadowStep_, shadowRatio_);
  int batch = 8;  // grows: dense media end a shadow ray after a few samples
  while (T > 1e-3f) {
    int m = sched.next(batch, c.sx, c.sy, c.sz, c.st, c.srat, c.sseq);
    if (!m) break;
    S->opticalDepth(c.sx, c.sy, c.sz, c.sop, m);
    c.n.shadow += m;
    float tau = 0.f;
    if (adaptive()) {
      for (int i = 0; i < m; ++i) tau += c.sop[i] * c.srat[i];
      T *= std::exp(-tau);  // one exp per batch
    } else {
      for (int i = 0; i < m; ++i) tau += c.sop[i];
      T *= std::exp(-tau * shadowRatio_);
    }
    batch = std::min(K, batch * 2);
  }
  return T;
}

namespace {

// Bisection of the segment between `in` (where inside(tau) holds) and `out` (where it
// does not), n halvings, one optical depth of S per probe (counted in `probes`); returns
// the last point found inside. `origin`: the sampler's local frame.
template <class Inside>
dvec3 bisectSegment(FieldSampler& S, const dvec3& origin, dvec3 in, dvec3 out, int n,
                    uint64_t& probes, Inside inside) {
  for (int k = 0; k < n; ++k) {
    const dvec3 mid = 0.5 * (in + out);
    float x = float(mid.x - origin.x), y = float(mid.y - origin.y), z = float(mid.z - origin.z);
    float tau;
    S.opticalDepth(&x, &y, &z, &tau, 1);
    ++probes;
    (inside(tau) ? in : out) = mid;
  }
  return in;
}

}  // namespace

dvec3 Marcher::boundary(Context& c, FieldSampler& S, dvec3 in, dvec3 out, const dvec3& dir,
                        dvec3& N) const {
  in = bisectSegment(S, origin_, in, out, 10, c.n.opacity,
                     [&](float tau) { return alphaOf(tau, ratio_) > 0.f; });
  float x = float(in.x - origin_.x), y = float(in.y - origin_.y), z = float(in.z - origin_.z);
  ShadingBlock blk = c.block();  // (clobbers the batch's first entry: callers are done)
  S.shading(&x, &y, &z, 1, blk);
  ++c.n.shading;
  const dvec3 grad(c.gx[0], c.gy[0], c.gz[0]);
  const double gl = glm::length(grad);
  if (gl > 1e-12 && std::isfinite(gl)) {
    N = -grad / gl;
    if (glm::dot(N, dir) > 0) N = -N;
  }
  return in;
}

dvec3 Marcher::surfaceEntry(Context& c, FieldSampler& S, dvec3 before, dvec3 at) const {
  // to step / 1024, at most 10 halvings (a piece of the bisection: fewer)
  int n = 0;
  for (double l = glm::length(at - before); l > step_ / 1024 && n < 10; l *= 0.5) ++n;
  return bisectSegment(S, origin_, at, before, n, c.n.opacity,
                       [](float tau) { return std::isinf(tau); });
}

// The largest spread of the 8 cached transmittances around sample q that may be
// interpolated: the spread, at most, is what interpolation can get wrong, and the pixel
// pays it times the sample's weight and its colour per unit of light (diffuse albedo
// plus specular, times the light's colour), which must stay within the cache's budget.
float Marcher::spreadFor(const Context& c, int q, const vec3& albedo, const LightDesc& L) const {
  // The budget holds at any spread (a .vdb's default of 1 caps nothing: the budget alone
  // decides; a dense fog's transmittance falls by orders of magnitude across one cache
  // cell, where interpolation was off by up to 0.36 in a pixel, arnoldusd_torus01.vdb).
  if (!(cacheBudget_ > 0.f) || !(c.eyeW[q] > 0.f)) return cacheSpread_;
  const vec3 lc(L.color);
  const float light = std::max(lc.r, std::max(lc.g, lc.b));
  const float perT = c.eyeW[q] * light *
                     (std::max(c.kd[q], 0.f) * std::max(albedo.r, std::max(albedo.g, albedo.b)) +
                      std::max(c.ks[q], 0.f));
  return perT > 0.f ? std::min(cacheSpread_, cacheBudget_ / perT) : cacheSpread_;
}

void Marcher::shade(Context& c, int m, const dvec3& viewDir, int first) const {
  if (!s_.shading && !s_.npr) return;
  for (int q = first; q < first + m; ++q) {
    int i = c.idx[q];
    dvec3 p = origin_ + dvec3(c.x[i], c.y[i], c.z[i]);  // world
    vec3 albedo(c.r[q], c.g[q], c.b[q]);
    vec3 grad(c.gx[q], c.gy[q], c.gz[q]);
    float gl = glm::length(grad);
    bool hasN = gl > 1e-12f && std::isfinite(gl);
    vec3 N = hasN ? -grad / gl : vec3(0);
    vec3 V = -vec3(viewDir);
    if (hasN && glm::dot(N, V) < 0) N = -N;  // two-sided
    vec3 diffuse(0), specular(0);
    float lum = 0.f;
    // No diffuse and no specular term (and no npr, which wants the light): the lights
    // cannot change the colour, so no shadow rays (clear glass has thousands of such
    // samples along a ray).
    const bool lit = s_.npr || c.kd[q] != 0.f || c.ks[q] != 0.f;
    // (no transmittance computed yet for this sample: see Context::lightT)
    std::fill(c.lightT[q], c.lightT[q] + kLightSlots, -1.f);
    if (lit) {
      for (const LightDesc& L : s_.lights) {
        const size_t li = size_t(&L - s_.lights.data());
        vec3 Ld = L.kind == LightDesc::Kind::Directional ? toLight_[li]
                                                         : glm::normalize(vec3(L.position - p));
        float T = 1.f;
        const bool surface = c.opaque[q] && hasN;
        if (surface && glm::dot(N, Ld) <= 0.f) continue;  // facing away: unlit
        if (s_.shadows) {
          // An opaque sample's own shadow ray, which leaves its matter first (cached
          // transmittance there would mix in the dark vertices inside it). Also without
          // a normal: a hard-edged object's opacity (a `cond ? 1 : 0`) has no gradient,
          // and a shadow ray from inside it would find the object itself.
          const bool given = c.givenLight && li < size_t(kLightSlots) && c.givenLight[li] >= 0.f;
          T = given ? c.givenLight[li]
              : c.opaque[q] ? shadow(c, p, L, true)
              : caches_.empty()
                  ? shadow(c, p, L)
                  : caches_[li]->lookup(p, c.refining ? 1.f : spreadFor(c, q, albedo, L), [&](const dvec3& v) { return shadow(c, v, L); });
          if (li < size_t(kLightSlots)) c.lightT[q][li] = T;
          const float recv = std::min(std::max(c.recv[q], 0.f), 1.f);
          if (recv < 1.f) T = 1.f - recv * (1.f - T);  // receives_shadows
        }
        vec3 lc = vec3(L.color) * T;
        const float lcLum = 0.2126f * lc.r + 0.7152f * lc.g + 0.0722f * lc.b;
        if (!hasN) {
          diffuse += lc;  // no normal (zero gradient): lit as if facing the light
          lum += lcLum;
          continue;
        }
        float nl = glm::dot(N, Ld);
        if (nl <= 0) continue;
        diffuse += lc * nl;
        lum += lcLum * nl;
        vec3 R = 2.f * nl * N - Ld;
        float rv = glm::dot(R, V);
        if (rv > 0) specular += lc * std::pow(rv, std::max(c.shin[q], 0.f));
      }
    }
    c.lum[q] = lum;
    if (!s_.shading) continue;
    vec3 col = albedo * (c.ka[q] * vec3(s_.ambientLight) + c.kd[q] * diffuse) +
               c.ks[q] * specular;
    c.r[q] = col.r;
    c.g[q] = col.g;
    c.b[q] = col.b;
  }
}

}  // namespace detail
}  // namespace render
