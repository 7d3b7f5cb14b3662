// The ray marcher of integrator.h: per-ray spans from the source's span walker or the
// occupancy grid, batches of K samples along a ray, emission-absorption compositing with
// the opacity correction, shading and shadows (through the light cache, light_cache.h,
// or exact shadow rays), the ray tree of reflection and refraction, the mip and iso
// modes, and renderImage's tiles over threads. One class (Marcher) on purpose: its hot
// paths inline into each other.
#include "render/integrator.h"

#include "field/batch_eval.h"
#include "field/sampling.h"
#include "light_cache.h"
#include "render/occupancy.h"

#include <tbb/blocked_range2d.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <new>
#include <type_traits>

namespace render {

void FieldSampler::opticalDepth(const float* x, const float* y, const float* z, float* out,
                                size_t n) {
  opacity(x, y, z, out, n);
  for (size_t i = 0; i < n; ++i) out[i] = -std::log1p(-std::min(std::max(out[i], 0.f), 1.f));
}

namespace {

constexpr int K = 64;
constexpr double kShellSkip = 8;  // steps: the longest mirror shell a reflected ray skips
constexpr int kSurfaceExit = 8;   // steps: the deepest an opaque sample's own surface is left


// alpha for a step from the optical depth per Delta: -expm1(-tau * ratio); tau = inf
// gives 1, tau = 0 gives 0, never NaN.
inline float alphaOf(float tau, float ratio) {
  return tau > 0.f ? -std::expm1(-tau * ratio) : 0.f;
}  // samples evaluated per batch along a ray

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

// A ray's position among its non-empty spans.
struct Spans {
  SpanWalker* walker = nullptr;
  double end = -INFINITY;  // end of the current span
  void begin(SpanWalker* w, const Ray& ray, double t0, double t1) {
    walker = w;
    end = -INFINITY;
    w->begin(ray, t0, t1);
  }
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
  float x[K], y[K], z[K], t[K], op[K], w[K];
  float r[K], g[K], b[K], ka[K], kd[K], ks[K], shin[K], gx[K], gy[K], gz[K];
  float refl[K], refr[K], ior[K], recv[K];
  float sx[K], sy[K], sz[K], sop[K];
  int idx[K];
  // Listed samples that are opaque (alpha 1: a hard surface, such as a level set's
  // inside): lit from where their shadow ray leaves the matter they lie in.
  bool opaque[K];
  float lum[K];  // the illumination L at shaded samples (render/npr.h)
  std::unique_ptr<field::BatchEvaluator> npr[4];  // opacity, red, green, blue
  Counters n;
  ShadingBlock block() {
    std::fill(recv, recv + K, 1.f);  // sources without receives_shadows leave it
    return {r, g, b, ka, kd, ks, shin, gx, gy, gz, refl, refr, ior, recv};
  }
  SpanWalker* walker(int nest) {
    if (nest == 0) return walk.get();
    while (int(nested.size()) < nest) nested.push_back(makeWalker());
    return nested[size_t(nest - 1)].get();
  }
};

class Marcher {
 public:
  Marcher(const FieldSource& src, const OccupancyGrid& occ, const IntegratorSettings& s)
      : src_(src), occ_(occ), s_(s) {
    step_ = s.step > 0 ? s.step : src.defaultStep();
    delta_ = src.samplingDistance();
    origin_ = src.origin();
    ratio_ = float(step_ / delta_);
    shadowStep_ = step_ * std::max(1.0, s.shadowStepFactor);
    shadowRatio_ = float(shadowStep_ / delta_);
    const RayTreeLimits lim = src.rayTree();
    maxDepth_ = std::min(64, std::max(0, s.maxDepth >= 0 ? s.maxDepth : lim.maxDepth));
    minContribution_ = float(s.minContribution >= 0 ? s.minContribution : lim.minContribution);
    termAlpha_ = float(s.terminationAlpha >= 0 ? s.terminationAlpha : lim.terminationAlpha);
    // Reflected rays start this far out: two steps, or two of the source's own
    // resolution (a grid's voxel), whichever is larger.
    reflectOffset_ = 2 * std::max(step_, src.defaultStep());
    cacheSpread_ = float(s.shadowCacheSpread);
    for (const LightDesc& L : s.lights) toLight_.push_back(-glm::normalize(vec3(L.direction)));
    if (s.shadows && s.shadowCache && !occ.bounds().empty()) {
      double spacing = s.shadowCacheSpacing > 0 ? s.shadowCacheSpacing : shadowStep_;
      for (size_t l = 0; l < s.lights.size(); ++l)
        caches_.push_back(std::make_unique<LightCache>(occ.bounds(), spacing, size_t(1) << 24));
    }
  }

  double step() const { return step_; }

  // Transmittance from p towards the light through the whole source. `fromSurface`: p
  // lies just inside an opaque surface (a sample is up to a step inside it); the ray
  // starts where it leaves that matter, found at the primary step (at most kSurfaceExit
  // steps: further on, the object shadows itself). Counting the surface's own matter
  // would shade the lit side with its own shadow, as speckle where the jitter decides.
  float shadow(Context& c, const dvec3& p, const LightDesc& L, bool fromSurface = false) const {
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
      tStart = std::max(tStart, k * step_);
    }
    Spans sp;
    sp.begin(c.shadowWalk.get(), ray, tStart, t1);
    // Midpoint rule: sample k stands for [t0 + k h, t0 + (k + 1) h] (starting a whole
    // step out would drop the first half step of optical depth next to the point).
    double t = tStart + 0.5 * shadowStep_;
    int batch = 8;  // grows: dense media end a shadow ray after a few samples
    while (t < t1 && T > 1e-3f) {
      int m = gather(sp, ray, t, t1, shadowStep_, batch, c.sx, c.sy, c.sz, nullptr);
      if (!m) break;
      c.view[int(RayClass::Shadow)]->opticalDepth(c.sx, c.sy, c.sz, c.sop, m);
      c.n.shadow += m;
      float tau = 0.f;
      for (int i = 0; i < m; ++i) tau += c.sop[i];
      T *= std::exp(-tau * shadowRatio_);  // one exp per batch
      batch = std::min(K, batch * 2);
    }
    return T;
  }

  // Where a ray crosses the boundary of matter (a sample of alpha > 0) between `in` (in
  // matter) and `out` (empty): bisection to a 1/1024 of the segment. Returns the last
  // point found in matter; N (facing against dir) becomes the geometry normal there
  // when it has one. Refraction bends the ray at this point rather than at the sample
  // up to a step behind the surface (which offsets the refracted view systematically).
  dvec3 boundary(Context& c, FieldSampler& S, dvec3 in, dvec3 out, const dvec3& dir,
                 dvec3& N) const {
    auto local = [&](const dvec3& q, float* x, float* y, float* z) {
      *x = float(q.x - origin_.x);
      *y = float(q.y - origin_.y);
      *z = float(q.z - origin_.z);
    };
    float x, y, z, tau;
    for (int k = 0; k < 10; ++k) {
      const dvec3 mid = 0.5 * (in + out);
      local(mid, &x, &y, &z);
      S.opticalDepth(&x, &y, &z, &tau, 1);
      ++c.n.opacity;
      (alphaOf(tau, ratio_) > 0.f ? in : out) = mid;
    }
    local(in, &x, &y, &z);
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

  // Shade the samples listed in c.idx[0..m) (their attributes already in the block
  // arrays at the same list positions); writes RGB into r/g/b.
  void shade(Context& c, int m, const dvec3& viewDir) const {
    if (!s_.shading && !s_.npr) return;
    for (int q = 0; q < m; ++q) {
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
      if (lit) {
        for (const LightDesc& L : s_.lights) {
          const size_t li = size_t(&L - s_.lights.data());
          vec3 Ld = L.kind == LightDesc::Kind::Directional ? toLight_[li]
                                                           : glm::normalize(vec3(L.position - p));
          float T = 1.f;
          const bool surface = c.opaque[q] && hasN;
          if (surface && glm::dot(N, Ld) <= 0.f) continue;  // facing away: unlit
          if (s_.shadows) {
            // An opaque surface's own shadow ray (cached transmittance there would mix
            // in the dark vertices inside it).
            T = surface ? shadow(c, p, L, true)
                : caches_.empty()
                    ? shadow(c, p, L)
                    : caches_[li]->lookup(p, cacheSpread_, [&](const dvec3& v) { return shadow(c, v, L); });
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

  // Next batch of up to `batch` sample positions t, t + step, ... before tFar, inside
  // the ray's non-empty spans only: empty space is jumped over whole steps, so the
  // samples stay on the ray's lattice. Advances t (to +inf when no span is left).
  // `ts` (optional) receives the parameters.
  int gather(Spans& sp, const Ray& ray, double& t, double tFar, double step, int batch,
             float* xs, float* ys, float* zs, float* ts) const {
    int m = 0;
    while (m < batch && t < tFar) {
      if (t >= sp.end) {
        double a, b;
        bool found = false;
        while (sp.walker->next(a, b))
          if (b > t) {
            found = true;
            break;
          }
        if (!found) {
          t = INFINITY;
          break;
        }
        sp.end = b;
        if (t < a) t += std::ceil((a - t) / step) * step;
        continue;
      }
      dvec3 p = ray.origin + t * ray.dir;
      xs[m] = float(p.x - origin_.x);  // the samplers' local frame
      ys[m] = float(p.y - origin_.y);
      zs[m] = float(p.z - origin_.z);
      if (ts) ts[m] = float(t);
      ++m;
      t += step;
    }
    return m;
  }
  int gather(Context& c, Spans& sp, const Ray& ray, double& t, double tFar,
             int batch = K) const {
    return gather(sp, ray, t, tFar, step_, batch, c.x, c.y, c.z, c.t);
  }

  // dvr with the scene's tuple transfer function: every sample with non-zero opacity
  // is shaded first (npr needs its light), npr gives its final opacity and colour, then
  // the samples are composited front to back.
  void dvrNpr(Context& c, const Ray& ray, double tNear, double tFar, float jitter, float* out,
              float& depth) const {
    double t = tNear + jitter * step_;
    float A = 0.f, C[3] = {0, 0, 0};
    int batch = 8;
    Spans sp;
    sp.begin(c.walk.get(), ray, tNear, tFar);
    while (t < tFar && A < termAlpha_) {
      int m = gather(c, sp, ray, t, tFar, batch);
      batch = std::min(K, batch * 2);
      if (!m) break;
      c.sampler->opticalDepth(c.x, c.y, c.z, c.op, m);
      c.n.opacity += m;
      int cnt = 0;
      for (int i = 0; i < m; ++i)
        if (c.op[i] > 0.f) c.idx[cnt++] = i;
      if (!cnt) continue;
      float px[K], py[K], pz[K], O[K], res[4][K];
      for (int q = 0; q < cnt; ++q) {
        int i = c.idx[q];
        px[q] = c.x[i];
        py[q] = c.y[i];
        pz[q] = c.z[i];
        O[q] = -std::expm1(-c.op[i]);  // the opacity for Delta
        c.opaque[q] = std::isinf(c.op[i]);
      }
      ShadingBlock blk = c.block();
      c.sampler->shading(px, py, pz, cnt, blk);
      c.n.shading += cnt;
      shade(c, cnt, ray.dir);
      // vars: L, O, R, G, B (field::NprFunction)
      const float* vars[5] = {c.lum, O, c.r, c.g, c.b};
      for (int k = 0; k < 4; ++k) c.npr[k]->evalWithVars(px, py, pz, vars, res[k], size_t(cnt));
      for (int q = 0; q < cnt && A < termAlpha_; ++q) {
        float o = std::min(std::max(res[0][q], 0.f), 1.f);
        float a = o >= 1.f ? 1.f : -std::expm1(std::log1p(-o) * ratio_);
        if (!(a > 0.f)) continue;
        float w = (1.f - A) * a;
        if (depth == INFINITY && A + w > 0.5f) depth = c.t[c.idx[q]];
        A += w;
        for (int k = 0; k < 3; ++k) C[k] += w * res[1 + k][q];
      }
    }
    out[0] = C[0];
    out[1] = C[1];
    out[2] = C[2];
    out[3] = A;
  }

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
             bool leavesShell = false) const {
    double t = tNear + jitter * step_;
    // A reflected ray starts a little out from where it was reflected; matter right at
    // its start (contiguous from it, at most kShellSkip steps) is the reflecting
    // object's own shell, which the incoming ray has already composited: skipped, or a
    // mirror whose opacity ramp is thicker than the offset would see itself.
    double skipUntil = leavesShell ? tNear + kShellSkip * step_ : -INFINITY;
    double lastSkipped = tNear - step_;
    float T = 1.f, C[3] = {0, 0, 0}, bgSec = 0.f;
    const float Tend = float(1.0 - termAlpha_);
    int batch = 8;  // grows to K: opaque matter ends a ray after a few samples
    SpanWalker* walker = c.walker(nest);
    Spans sp;
    sp.begin(walker, ray, tNear, tFar);
    c.n.maxLevel = std::max(c.n.maxLevel, level);
    // The medium: index of the last sample's matter, and the last sample itself.
    float curIor = 1.f;
    bool inside = false, first = startsInside;
    double prevT = -INFINITY;
    dvec3 prevP(0), prevN(0);
    bool prevHasN = false;
    float prevRefr = 0.f;
    // Pending reflection run, and the secondary rays of this segment.
    struct Spawn {
      dvec3 o{0}, dir{0};
      double tStart = 0;
      float w = 0;
      vec3 local{0};  // the local colour (times w) used when the ray is not spawned
      bool refract = true;
      bool reflected = false;  // a reflected ray (skips its mirror's shell)
    };
    // (uninitialised storage: a Spawn is trivially copyable, and only the first ns exist)
    static_assert(std::is_trivially_copyable<Spawn>::value && std::is_trivially_destructible<Spawn>::value);
    alignas(Spawn) unsigned char spawnStore[8 * sizeof(Spawn)];
    Spawn* const spawns = reinterpret_cast<Spawn*>(spawnStore);
    int ns = 0;
    dvec3 runP(0), runN(0);
    float runW = 0.f;
    vec3 runCol(0);
    auto addSpawn = [&](const Spawn& s) {
      if (ns < 8) new (&spawns[ns++]) Spawn(s);
      else {  // (rare) merge into the last
        spawns[7].w += s.w;
        spawns[7].local += s.local;
      }
    };
    auto flushRun = [&](const dvec3& dir) {
      if (runW > 0.f) {
        Spawn s;
        s.o = runP / double(runW);
        dvec3 N = runN / double(runW);
        double nl = glm::length(N);
        s.w = runW;
        s.local = runCol;
        if (nl > 1e-6) {
          s.dir = reflectDirection(dir, N / nl);
          s.tStart = reflectOffset_;  // clear of the reflecting shell
          s.reflected = true;
          addSpawn(s);
        } else {
          for (int k = 0; k < 3; ++k) C[k] += runCol[k];
        }
      }
      runP = runN = dvec3(0);
      runW = 0.f;
      runCol = vec3(0);
    };
    auto runSpawns = [&] {
      for (int q = 0; q < ns; ++q) {
        const Spawn& s = spawns[q];
        const float sw = pathW * s.w;
        if (!(sw >= minContribution_) || sw <= 0.f) {
          for (int k = 0; k < 3; ++k) C[k] += s.local[k];
          continue;
        }
        Ray r{s.o, s.dir};
        float sub[4] = {0, 0, 0, 0};
        double t0, t1;
        ++c.n.secondary;
        if (intersect(r, occ_.bounds(), 0.0, std::numeric_limits<double>::infinity(), t0, t1) &&
            t1 > s.tStart)
          trace(c, r, std::max(t0, s.tStart), t1, 0.f, level + 1, nest + 1, sw, s.refract, false,
                sub, nullptr, s.reflected);
        for (int k = 0; k < 3; ++k) C[k] += s.w * sub[k];
        bgSec += s.w * (1.f - sub[3]);
      }
      ns = 0;
    };
    // A bend of the ray: from index n1 into n2 at normal N. Returns the new direction;
    // `tir` on total internal reflection.
    auto bend = [&](const dvec3& N, float n1, float n2, bool& tir) {
      dvec3 d;
      tir = !refractDirection(ray.dir, N, n1, n2, d);
      ++c.n.bends;
      return d;
    };
    // The part 1 - refr of the remaining weight goes on unbent, from o (when worth it).
    auto split = [&](const dvec3& o, float refr) {
      float ws = T * (1.f - refr);
      if (!(ws > 0.f) || level >= maxDepth_ || !(pathW * ws >= minContribution_)) return;
      Spawn s;
      s.o = o;
      s.dir = ray.dir;
      s.tStart = step_;
      s.w = ws;
      s.refract = false;
      addSpawn(s);
      T -= ws;
    };
    // Rays after a reflection or a bend see what secondary rays see (effect flags).
    auto sampler = [&] {
      return c.view[int(level > 0 ? RayClass::Secondary : RayClass::Primary)];
    };
    bool restart = false;
    dvec3 nextO(0), nextDir(0);
    // The ray leaves refracting matter (found at a gap or at the ray's end).
    auto exitEvent = [&]() -> bool {
      if (!(inside && refract && level < maxDepth_ && prevHasN && prevRefr > 0.f &&
            std::abs(curIor - 1.f) > 1e-4f))
        return false;
      flushRun(ray.dir);
      // The surface lies between the last sample and the next (empty) one.
      dvec3 Nb = prevN;
      const dvec3 pb = boundary(c, *sampler(), prevP, prevP + step_ * ray.dir, ray.dir, Nb);
      bool tir;
      nextDir = bend(Nb, curIor, 1.f, tir);
      nextO = pb;  // TIR: reflected back into the medium; else out of it
      if (!tir) {
        split(nextO, prevRefr);
        curIor = 1.f;
        inside = false;
      }
      return true;
    };
    for (;;) {
      int m = 0;
      if (t < tFar && T > Tend) {
        m = gather(c, sp, ray, t, tFar, batch);
        batch = std::min(K, batch * 2);
      }
      if (!m) {
        if (T > Tend && exitEvent()) restart = true;
        else {
          flushRun(ray.dir);
          runSpawns();
          break;
        }
      }
      int cnt = 0;
      FieldSampler* S = sampler();
      if (!restart) {
        S->opticalDepth(c.x, c.y, c.z, c.op, m);
        c.n.opacity += m;
        // Alphas first (front to back), so only samples before termination are shaded.
        float Tsim = T;
        for (int i = 0; i < m && Tsim > Tend; ++i) {
          float a = alphaOf(c.op[i], ratio_);
          if (skipUntil > -INFINITY) {
            if (a > 0.f && c.t[i] < skipUntil && c.t[i] - lastSkipped < 1.5 * step_) {
              lastSkipped = c.t[i];
              continue;
            }
            skipUntil = -INFINITY;
          }
          if (a <= 0.f) continue;
          Tsim *= 1.f - a;
          c.w[cnt] = a;
          c.opaque[cnt] = !(a < 1.f);
          c.idx[cnt++] = i;
        }
      }
      if (cnt) {
        float px[K], py[K], pz[K];
        for (int q = 0; q < cnt; ++q) {
          px[q] = c.x[c.idx[q]];
          py[q] = c.y[c.idx[q]];
          pz[q] = c.z[c.idx[q]];
        }
        ShadingBlock blk = c.block();
        S->shading(px, py, pz, cnt, blk);
        c.n.shading += cnt;
        shade(c, cnt, ray.dir);
      }
      for (int q = 0; q < cnt && T > Tend; ++q) {
        const int i = c.idx[q];
        const double ts = c.t[i];
        if (!(ts - prevT < 1.5 * step_)) {  // a gap: the previous run of matter ended
          if (exitEvent()) {
            restart = true;
            break;
          }
          flushRun(ray.dir);
          inside = false;
          curIor = 1.f;
        }
        const dvec3 p = origin_ + dvec3(c.x[i], c.y[i], c.z[i]);
        const vec3 col(c.r[q], c.g[q], c.b[q]);
        const dvec3 grad(c.gx[q], c.gy[q], c.gz[q]);
        const double gl = glm::length(grad);
        const bool hasN = gl > 1e-12 && std::isfinite(gl);
        dvec3 N = hasN ? -grad / gl : dvec3(0);
        if (hasN && glm::dot(N, ray.dir) > 0) N = -N;  // facing the ray
        const float refl = std::min(std::max(c.refl[q], 0.f), 1.f);
        const float refr = std::min(std::max(c.refr[q], 0.f), 1.f);
        const float n2 = std::isfinite(c.ior[q]) && c.ior[q] > 0.f ? c.ior[q] : 1.f;
        if (first) {  // a ray starting inside matter starts in its medium
          curIor = n2;
          first = false;
        }
        const float w = T * c.w[q];
        if (depth && *depth == INFINITY && 1.f - T + w > 0.5f) *depth = float(ts);
        if (refl > 0.f && hasN && level < maxDepth_) {
          const float wr = w * refl;
          for (int k = 0; k < 3; ++k) C[k] += (w - wr) * col[k];
          runP += double(wr) * p;
          runN += double(wr) * N;
          runW += wr;
          runCol += wr * col;
        } else {
          flushRun(ray.dir);
          for (int k = 0; k < 3; ++k) C[k] += w * col[k];
        }
        T *= 1.f - c.w[q];
        prevT = ts;
        prevP = p;
        prevN = N;
        prevHasN = hasN;
        prevRefr = refr;
        const bool entering = !inside;  // from empty space: the surface lies before p
        inside = true;
        if (refract && refr > 0.f && hasN && level < maxDepth_ && std::abs(n2 - curIor) > 1e-4f) {
          flushRun(ray.dir);
          dvec3 Nb = N;
          const dvec3 pb = entering ? boundary(c, *S, p, p - step_ * ray.dir, ray.dir, Nb) : p;
          bool tir;
          nextDir = bend(Nb, curIor, n2, tir);
          nextO = pb;
          if (!tir) {
            split(pb, refr);
            curIor = n2;
          }
          restart = true;
          break;
        }
        curIor = n2;
      }
      if (!restart) continue;
      // Secondary rays of the segment first (they clobber the batch arrays), then the
      // ray goes on from nextO in nextDir.
      runSpawns();
      restart = false;
      ray = Ray{nextO, glm::normalize(nextDir)};
      ++level;
      c.n.maxLevel = std::max(c.n.maxLevel, level);
      depth = nullptr;
      double t0, t1;
      if (!(T > Tend) ||
          !intersect(ray, occ_.bounds(), 0.0, std::numeric_limits<double>::infinity(), t0, t1))
        break;
      tNear = std::max(t0, 0.0);
      tFar = t1;
      sp.begin(walker, ray, tNear, tFar);
      t = tNear + step_;
      prevT = tNear;
      batch = 8;
    }
    out[0] = C[0];
    out[1] = C[1];
    out[2] = C[2];
    out[3] = std::min(std::max(1.f - T - bgSec, 0.f), 1.f);
  }

  void dvr(Context& c, const Ray& ray, double tNear, double tFar, float jitter, float* out,
           float& depth, bool startsInside) const {
    if (s_.npr) return dvrNpr(c, ray, tNear, tFar, jitter, out, depth);
    trace(c, ray, tNear, tFar, jitter, 0, 0, 1.f, true, startsInside, out, &depth);
  }

  void mip(Context& c, const Ray& ray, double tNear, double tFar, float jitter, float* out,
           float& depth) const {
    double t = tNear + jitter * step_;
    Spans sp;
    sp.begin(c.walk.get(), ray, tNear, tFar);
    float best = 0.f;
    float bx = 0, by = 0, bz = 0, bt = 0;
    while (t < tFar) {
      int m = gather(c, sp, ray, t, tFar);
      if (!m) break;
      c.sampler->opacity(c.x, c.y, c.z, c.op, m);
      c.n.opacity += m;
      for (int i = 0; i < m; ++i)
        if (c.op[i] > best) {
          best = c.op[i];
          bx = c.x[i];
          by = c.y[i];
          bz = c.z[i];
          bt = c.t[i];
        }
    }
    out[0] = out[1] = out[2] = out[3] = 0.f;
    if (best <= 0.f) return;
    ShadingBlock blk = c.block();
    c.sampler->shading(&bx, &by, &bz, 1, blk);
    c.n.shading += 1;
    out[0] = c.r[0] * best;
    out[1] = c.g[0] * best;
    out[2] = c.b[0] * best;
    out[3] = best;
    depth = bt;
  }

  void iso(Context& c, const Ray& ray, double tNear, double tFar, float jitter, float* out,
           float& depth) const {
    double t = tNear + jitter * step_;
    Spans sp;
    sp.begin(c.walk.get(), ray, tNear, tFar);
    float A = 0.f, C[3] = {0, 0, 0};
    bool havePrev = false;
    float prevS = 0, prevT = 0;
    float sv[K];
    while (t < tFar && A < termAlpha_) {
      int m = gather(c, sp, ray, t, tFar);
      if (!m) break;
      c.sampler->scalar(c.x, c.y, c.z, sv, m);
      c.n.opacity += m;
      // Crossings in ray order; a skipped (empty) region breaks the chain of
      // consecutive samples.
      float hx[K], hy[K], hz[K], ht[K];
      int nh = 0;
      for (int i = 0; i < m && nh < K; ++i) {
        if (havePrev && c.t[i] - prevT < 1.5f * float(step_)) {
          float s0 = prevS, s1 = sv[i];
          // levels crossed between s0 and s1, nearest first
          float lo = std::min(s0, s1), hi = std::max(s0, s1);
          float cand[16];
          int nc = 0;
          for (double L : s_.isoLevels)
            if (L > lo && L <= hi && nc < 16) cand[nc++] = float((L - s0) / (s1 - s0));
          std::sort(cand, cand + nc);
          for (int q = 0; q < nc && nh < K; ++q) {
            float tt = prevT + cand[q] * (c.t[i] - prevT);
            dvec3 p = ray.origin + double(tt) * ray.dir;
            hx[nh] = float(p.x - origin_.x);
            hy[nh] = float(p.y - origin_.y);
            hz[nh] = float(p.z - origin_.z);
            ht[nh++] = tt;
          }
        }
        havePrev = true;
        prevS = sv[i];
        prevT = c.t[i];
      }
      if (!nh) continue;
      for (int q = 0; q < nh; ++q) {
        c.x[q] = hx[q];
        c.y[q] = hy[q];
        c.z[q] = hz[q];
        c.idx[q] = q;
        c.opaque[q] = false;  // points on the iso-surface, not inside matter
      }
      ShadingBlock blk = c.block();
      c.sampler->shading(c.x, c.y, c.z, nh, blk);
      c.n.shading += nh;
      shade(c, nh, ray.dir);
      for (int q = 0; q < nh && A < termAlpha_; ++q) {
        float w = (1.f - A) * s_.isoAlpha;
        if (depth == INFINITY) depth = ht[q];
        C[0] += w * c.r[q];
        C[1] += w * c.g[q];
        C[2] += w * c.b[q];
        A += w;
      }
    }
    out[0] = C[0];
    out[1] = C[1];
    out[2] = C[2];
    out[3] = A;
  }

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
  std::vector<vec3> toLight_;  // per light: the unit direction towards a directional one
  std::vector<std::unique_ptr<LightCache>> caches_;
};

}  // namespace

fileio::Image renderImage(const FieldSource& source, const Camera& camera,
                  const IntegratorSettings& settings, RenderStats* stats) {
  auto start = std::chrono::steady_clock::now();
  fileio::Image img(settings.width, settings.height);
  if (settings.depth)
    img.depth.assign(size_t(settings.width) * settings.height, INFINITY);
  int threads = settings.threads > 0 ? settings.threads : tbb::this_task_arena::max_concurrency();
  tbb::task_arena arena(threads);
  std::unique_ptr<OccupancyGrid> occ;
  // Sources with their own empty-space skipping (grids: a hierarchical DDA over the
  // tree) need the uniform grid only for its bounds.
  const bool ownWalker = source.makeSpanWalker() != nullptr;
  arena.execute([&] {
    occ = ownWalker ? std::make_unique<OccupancyGrid>(source, OccupancyGrid::BoundsOnly())
                    : std::make_unique<OccupancyGrid>(source);
  });
  auto makeWalker = [&]() -> std::unique_ptr<SpanWalker> {
    if (ownWalker) return source.makeSpanWalker();
    return std::make_unique<OccupancyWalker>(*occ);
  };
  Marcher marcher(source, *occ, settings);
  tbb::enumerable_thread_specific<Context> contexts([&] {
    Context c;
    c.sampler = source.makeSampler();
    for (FieldSampler*& v : c.view) v = c.sampler.get();
    if (source.hasViews()) {
      c.ownViews[0] = source.makeSampler(RayClass::Secondary);
      c.ownViews[1] = source.makeSampler(RayClass::Shadow);
      c.view[int(RayClass::Secondary)] = c.ownViews[0].get();
      c.view[int(RayClass::Shadow)] = c.ownViews[1].get();
    }
    c.walk = makeWalker();
    c.shadowWalk = makeWalker();
    c.makeWalker = makeWalker;
    if (settings.npr)
      for (int k = 0; k < 4; ++k) c.npr[k] = std::make_unique<field::BatchEvaluator>(settings.npr->tape[k]);
    return c;
  });
  const bool composite = settings.background != dvec3(0);
  const float bg[3] = {float(settings.background.x), float(settings.background.y),
                       float(settings.background.z)};
  std::atomic<int> rowsDone{0};
  const int spp = std::max(1, settings.spp);
  const int sq = int(std::ceil(std::sqrt(double(spp))));
  int fx0, fy0, fx1, fy1;
  camera.footprint(occ->bounds(), fx0, fy0, fx1, fy1);
  arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range2d<int>(0, settings.height, 8, 0, settings.width, 8),
        [&](const tbb::blocked_range2d<int>& r) {
          Context& c = contexts.local();
          for (int y = r.rows().begin(); y < r.rows().end(); ++y) {
            for (int x = r.cols().begin(); x < r.cols().end(); ++x) {
              float acc[4] = {0, 0, 0, 0};
              float depth = INFINITY;
              uint32_t pix = uint32_t(y) * uint32_t(settings.width) + uint32_t(x);
              // Outside the bounds' footprint no ray meets them.
              const bool inFootprint = x >= fx0 && x < fx1 && y >= fy0 && y < fy1;
              if (!inFootprint) c.n.rays += uint64_t(spp);
              for (int s = 0; inFootprint && s < spp; ++s) {
                // Stratified sub-pixel position, jittered first sample along the ray.
                float jx = 0.5f, jy = 0.5f;
                if (spp > 1) {
                  jx = (float(s % sq) + uniform(pix, s, settings.seed)) / sq;
                  jy = (float((s / sq) % sq) + uniform(pix, s, settings.seed + 7)) / sq;
                }
                float jt = uniform(pix, s, settings.seed + 13);
                Ray ray = camera.ray(x + jx, y + jy);
                float out[4] = {0, 0, 0, 0};
                float d = INFINITY;
                double t0, t1;
                ++c.n.rays;
                if (!occ->bounds().empty() && intersect(ray, occ->bounds(), 0.0, std::numeric_limits<double>::infinity(), t0, t1)) {
                  switch (settings.mode) {
                    case RenderMode::Dvr: marcher.dvr(c, ray, t0, t1, jt, out, d, t0 <= 0.0); break;
                    case RenderMode::Mip: marcher.mip(c, ray, t0, t1, jt, out, d); break;
                    case RenderMode::Iso: marcher.iso(c, ray, t0, t1, jt, out, d); break;
                  }
                }
                for (int k = 0; k < 4; ++k) acc[k] += out[k];
                depth = std::min(depth, d);
              }
              float* p = img.px(x, y);
              for (int k = 0; k < 4; ++k) p[k] = acc[k] / spp;
              if (composite) {  // the background under the remaining transmittance
                const float T = 1.f - p[3];
                p[0] += bg[0] * T;
                p[1] += bg[1] * T;
                p[2] += bg[2] * T;
                p[3] = 1.f;
              }
              if (settings.depth) img.depth[pix] = depth;
            }
            if (r.cols().end() == settings.width) {
              int done = ++rowsDone;
              if (settings.progress) settings.progress(double(done) / settings.height);
            }
          }
        });
  });
  if (stats) {
    *stats = RenderStats();
    for (const Context& c : contexts) {
      stats->rays += c.n.rays;
      stats->opacitySamples += c.n.opacity;
      stats->shadingSamples += c.n.shading;
      stats->shadowSamples += c.n.shadow;
      stats->secondaryRays += c.n.secondary;
      stats->bends += c.n.bends;
      stats->maxLevel = std::max(stats->maxLevel, c.n.maxLevel);
    }
    stats->occupiedFraction = ownWalker ? source.occupiedFraction() : occ->fractionOccupied();
    stats->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return img;
}

dvec3 reflectDirection(const dvec3& d, const dvec3& n) { return d - 2.0 * glm::dot(d, n) * n; }

bool refractDirection(const dvec3& d, const dvec3& n, double n1, double n2, dvec3& out) {
  dvec3 N = glm::dot(n, d) > 0 ? -n : n;  // against the ray
  double cosi = -glm::dot(N, d);
  double eta = n1 / n2;
  double k = 1.0 - eta * eta * (1.0 - cosi * cosi);
  if (k < 0) {
    out = reflectDirection(d, N);
    return false;
  }
  out = glm::normalize(eta * d + (eta * cosi - std::sqrt(k)) * N);
  return true;
}

double transmittance(const FieldSource& source, const dvec3& from, const dvec3& to,
                     double step) {
  auto s = source.makeSampler();
  dvec3 d = to - from;
  double len = glm::length(d);
  if (!(len > 0)) return 1.0;
  double T = 1.0;
  int n = int(std::ceil(len / step));
  for (int i = 0; i < n; ++i) {
    double seg = std::min(step, len - i * step);
    dvec3 p = from + d * ((i * step + 0.5 * seg) / len) - source.origin();
    float x = float(p.x), y = float(p.y), z = float(p.z), o;
    s->opacity(&x, &y, &z, &o, 1);
    T *= 1.0 - field::correctOpacity(o, seg, source.samplingDistance());
  }
  return T;
}

}  // namespace render
