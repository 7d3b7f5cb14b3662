// The ray marcher's other modes (marcher.h): dvr with the scene's tuple transfer
// function (npr, render/npr.h; its colour refined along each piece as dvr's is,
// shading_refinement.cpp), maximum intensity projection, and multiple semi-transparent
// iso-surfaces.
#include "marcher.h"

#include <algorithm>
#include <cmath>

namespace render {
namespace detail {

void Marcher::dvrNpr(Context& c, const Ray& ray, double tNear, double tFar, float jitter,
                     float* out, float& depth) const {
  float A = 0.f, C[3] = {0, 0, 0};
  int batch = 8;
  SampleSchedule sched;
  beginSamples(sched, c.walk.get(), c.sampler.get(), ray, tNear + jitter * step_, tNear, tFar, true,
               step_, ratio_);
  while (A < termAlpha_) {
    int m = sched.next(batch, c.x, c.y, c.z, c.t, c.rat, c.seq);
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
      // npr may raise any opacity to 1 (and threshold the light), so a sample can weigh
      // all the ray has left.
      c.eyeW[q] = 1.f - A;
    }
    ShadingBlock blk = c.block();
    c.sampler->shading(px, py, pz, cnt, blk);
    c.n.shading += cnt;
    shade(c, cnt, ray.dir);
    // vars: L, O, R, G, B (field::NprFunction)
    const float* vars[5] = {c.lum, O, c.r, c.g, c.b};
    for (int k = 0; k < 4; ++k) c.npr[k]->evalWithVars(px, py, pz, vars, res[k], size_t(cnt));
    // The npr colour's error along a piece (shading_refinement.cpp): npr's pair is
    // the same chain (optical depth, shading, lights, the tuple transfer function).
    auto pair = [&](Context& c, float ratio, float reach, vec3* col, float* alpha) {
      c.sampler->opticalDepth(c.x + K, c.y + K, c.z + K, c.op + K, 2);
      ShadingBlock pb = c.block(K);
      c.sampler->shading(c.x + K, c.y + K, c.z + K, 2, pb);
      c.n.opacity += 2;
      c.n.shading += 2;
      float O2[2], res2[4][2];
      for (int k = 0; k < 2; ++k) {
        O2[k] = -std::expm1(-c.op[K + k]);
        c.opaque[K + k] = std::isinf(c.op[K + k]);
        c.eyeW[K + k] = reach;
      }
      shade(c, 2, ray.dir, K);
      const float* vars2[5] = {c.lum + K, O2, c.r + K, c.g + K, c.b + K};
      for (int k = 0; k < 4; ++k) c.npr[k]->evalWithVars(c.x + K, c.y + K, c.z + K, vars2, res2[k], 2);
      for (int k = 0; k < 2; ++k) {
        const float o = std::min(std::max(res2[0][k], 0.f), 1.f);
        alpha[k] = o >= 1.f ? 1.f : -std::expm1(std::log1p(-o) * ratio);
        col[k] = vec3(res2[1][k], res2[2][k], res2[3][k]);
      }
    };
    for (int q = 0; q < cnt && A < termAlpha_; ++q) {
      float o = std::min(std::max(res[0][q], 0.f), 1.f);
      float a = o >= 1.f ? 1.f : -std::expm1(std::log1p(-o) * c.rat[c.idx[q]]);
      if (!(a > 0.f)) continue;
      // npr's opacity is the transfer function's, not the field's, and it may threshold
      // or saturate along the piece the opacity test accepted (the skin of fig2d:
      // min(1, 6 O)): its alpha is refined with the colour, and so is a piece npr made
      // opaque (its front half may not be). On the cell walk too (grids): a sample
      // stands for its cell piece's half there, refined over the piece centred on it.
      if (adaptive() && !c.opaque[q]) {
        const int i = c.idx[q];
        const vec3 col = refinedColour(c, ray, origin_ + dvec3(c.x[i], c.y[i], c.z[i]),
                                       double(c.rat[i]) * delta_,
                                       vec3(res[1][q], res[2][q], res[3][q]), a, 1.f - A, pair, &a);
        for (int k = 0; k < 3; ++k) res[1 + k][q] = col[k];
      }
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

void Marcher::mip(Context& c, const Ray& ray, double tNear, double tFar, float jitter,
                  float* out, float& depth) const {
  SampleSchedule sched;  // the fixed lattice: mip wants the maximum, not an integral
  sched.beginFixed(c.walk.get(), ray, tNear + jitter * step_, tNear, tFar, step_, ratio_, origin_);
  float best = 0.f;
  float bx = 0, by = 0, bz = 0, bt = 0;
  for (;;) {
    int m = sched.next(K, c.x, c.y, c.z, c.t, c.rat, c.seq);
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

void Marcher::iso(Context& c, const Ray& ray, double tNear, double tFar, float jitter,
                  float* out, float& depth) const {
  SampleSchedule sched;  // the fixed lattice: crossings between consecutive samples
  sched.beginFixed(c.walk.get(), ray, tNear + jitter * step_, tNear, tFar, step_, ratio_, origin_);
  float A = 0.f, C[3] = {0, 0, 0};
  bool havePrev = false;
  float prevS = 0, prevT = 0;
  float sv[K];
  while (A < termAlpha_) {
    int m = sched.next(K, c.x, c.y, c.z, c.t, c.rat, c.seq);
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
      c.eyeW[q] = 0.f;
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

}  // namespace detail
}  // namespace render
