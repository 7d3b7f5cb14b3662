// dvr as a ray tree (section 4.3 of the paper), in the ray marcher (marcher.h):
// front-to-back compositing of one ray, reflected rays spawned from runs of reflecting
// samples, the ray bent by Snell's law where the refractive index changes, secondary
// rays under the ray-tree depth control.
#include "marcher.h"

#include <climits>
#include <limits>
#include <new>
#include <type_traits>

namespace render {
namespace detail {

void Marcher::trace(Context& c, Ray ray, double tNear, double tFar, float jitter, int level,
                    int nest, float pathW, bool refract, bool startsInside, float* out,
                    float* depth, bool leavesShell) const {
  const double t = tNear + jitter * step_;
  // A reflected ray starts a little out from where it was reflected; matter right at
  // its start (contiguous from it, at most kShellSkip steps) is the reflecting
  // object's own shell, which the incoming ray has already composited: skipped, or a
  // mirror whose opacity ramp is thicker than the offset would see itself.
  double skipUntil = leavesShell ? tNear + kShellSkip * step_ : -INFINITY;
  int lastSkipped = -1;  // seq of the last shell sample skipped
  float T = 1.f, C[3] = {0, 0, 0}, bgSec = 0.f;
  const float Tend = float(1.0 - termAlpha_);
  int batch = 8;  // grows to K: opaque matter ends a ray after a few samples
  SpanWalker* walker = c.walker(nest);
  SampleSchedule sched;
  beginSamples(sched, walker, c.view[int(level > 0 ? RayClass::Secondary : RayClass::Primary)],
               ray, t, tNear, tFar, true, step_, ratio_);
  c.n.maxLevel = std::max(c.n.maxLevel, level);
  // The medium: index of the last sample's matter, and the last sample itself.
  float curIor = 1.f;
  bool inside = false, first = startsInside;
  int prevSeq = INT_MIN;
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
  // The last sample seen (listed or not): where an opaque sample's surface is searched.
  double lastT = 0;
  int lastSeqSeen = INT_MIN;
  bool lastHard = false;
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
    if (T > Tend) {
      m = sched.next(batch, c.x, c.y, c.z, c.t, c.rat, c.seq);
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
        float a = alphaOf(c.op[i], c.rat[i]);
        // Opaque in the field itself (tau infinite) after a sample that was not, or
        // after empty space: shaded where the ray enters it (surfaceEntry). After empty
        // space the search starts at the piece's start (bisection: what lies before it
        // was empty), or at the lattice point before (fixed: the walker skipped it).
        const bool hard = std::isinf(c.op[i]);
        const bool entersHard = hard && !(c.seq[i] == lastSeqSeen + 1 && lastHard);
        const double tBefore = c.seq[i] == lastSeqSeen + 1
                                   ? lastT
                                   : c.t[i] - (intervals() ? 0.5 : 1.0) * double(c.rat[i]) * delta_;
        lastT = c.t[i];
        lastSeqSeen = c.seq[i];
        lastHard = hard;
        if (skipUntil > -INFINITY) {
          if (a > 0.f && c.t[i] < skipUntil && c.seq[i] == lastSkipped + 1) {
            lastSkipped = c.seq[i];
            continue;
          }
          skipUntil = -INFINITY;
        }
        if (a <= 0.f) continue;
        if (entersHard) {
          const dvec3 at = origin_ + dvec3(c.x[i], c.y[i], c.z[i]);
          const dvec3 q = surfaceEntry(c, *S, at - (c.t[i] - tBefore) * ray.dir, at);
          c.x[i] = float(q.x - origin_.x);
          c.y[i] = float(q.y - origin_.y);
          c.z[i] = float(q.z - origin_.z);
        }
        c.eyeW[cnt] = pathW * Tsim * a;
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
      if (intervals())  // the shading's error along each piece (shading_refinement.cpp)
        for (int q = 0; q < cnt; ++q)
          if (c.w[q] > 0.f) refineShading(c, *S, ray, q, c.eyeW[q] / c.w[q], level < maxDepth_);
    }
    for (int q = 0; q < cnt && T > Tend; ++q) {
      const int i = c.idx[q];
      const double ts = c.t[i];
      if (c.seq[i] != prevSeq + 1) {  // a gap: the previous run of matter ended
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
      prevSeq = c.seq[i];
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
    // (the fixed lattice: its first sample a step out stands for the ray from half a step)
    if (adaptive()) tNear += 0.5 * step_;
    beginSamples(sched, walker, sampler(), ray, tNear + step_, tNear, tFar, true, step_, ratio_);
    prevSeq = -1;
    lastSeqSeen = INT_MIN;
    batch = 8;
  }
  out[0] = C[0];
  out[1] = C[1];
  out[2] = C[2];
  out[3] = std::min(std::max(1.f - T - bgSec, 0.f), 1.f);
}

void Marcher::dvr(Context& c, const Ray& ray, double tNear, double tFar, float jitter,
                  float* out, float& depth, bool startsInside) const {
  if (s_.npr) return dvrNpr(c, ray, tNear, tFar, jitter, out, depth);
  trace(c, ray, tNear, tFar, jitter, 0, 0, 1.f, true, startsInside, out, &depth);
}

}  // namespace detail
}  // namespace render
