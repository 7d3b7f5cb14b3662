// Where a ray is sampled and what each sample stands for: the ray marcher's quadrature
// (private to librender, used through marcher.h). Every sample carries its position,
// its ray parameter, `ratio` = the length it stands for / Delta (the exponent of the
// opacity correction, alpha = 1 - exp(-tau * ratio)) and `seq`, which is one more than
// the previous sample's exactly when the two stand for adjoining pieces of the ray (a
// run of matter ends where it is not).
//
// Two schedules:
//  - Fixed: the lattice t0 + k * step inside the ray's non-empty spans (empty space is
//    jumped over whole steps, so samples stay on the lattice), ratio = step / Delta;
//    `seq` = k. The first sample's offset t0 is the caller's (a jitter, or none).
//  - Cells: for sources whose optical depth is trilinear on a lattice (CellLattice,
//    grids): the ray is cut where it crosses the lattice's unit cells (between voxel
//    centres), and each piece is integrated with two-point Gauss-Legendre, exact for
//    the cubic the optical depth is along a ray inside one cell (Marchesin and de
//    Verdiere 2009), so transmittance is exact for the trilinear model whatever the
//    step. Per 8^3 block of cells the sampler's range of tau says more: all zero, the
//    block is skipped; one value, a shadow ray takes the block's whole chord as one
//    sample and a primary ray one sample per cell (both exact for a constant), placed
//    at the centroid of the cell's emission weight (exact for a source linear along the
//    piece). Elsewhere primary rays cut every cell into parts of optical depth at most
//    kTauMax (from the block's upper bound), so the emission of a dense cell is resolved
//    where it comes from, at its front, instead of at a point deep inside it.
//  - Intervals: for sources that bound tau over a box (FieldSampler::tauRange: live
//    fields through the interval evaluator): the ray in pieces of the lattice step H
//    (t0 + k H, the same pieces for every ray start inside a span), each bisected while
//    the bounds of tau over the piece's box could change its optical depth by more than
//    `tolTau` ((hi - lo) * length / Delta), down to H / 2^kMaxDepth; each accepted piece
//    is one midpoint sample, and a piece whose bound is 0 none. Thin shells and hard
//    edges between two lattice points are found by the bounds, not by where a jittered
//    sample happens to fall.
#pragma once
#include "render/field_source.h"

#include <algorithm>
#include <climits>
#include <cmath>

namespace render {
namespace detail {

class SampleSchedule {
 public:
  // The largest optical depth one primary-ray sample of the cell walk stands for.
  static constexpr double kTauMax = 1.0;

  // Fixed lattice: samples at t, t + step, ... within [., tFar] and the walker's spans.
  void beginFixed(SpanWalker* w, const Ray& ray, double t, double tSpanStart, double tFar,
                  double step, float ratio, const dvec3& origin) {
    cells_ = intervals_ = false;
    common(w, ray, tSpanStart, tFar, origin);
    t_ = t;
    step_ = step;
    ratio_ = ratio;
    k_ = 0;
  }
  // Cell walk from t over [t, tFar] (and the walker's spans) on `lat`, sampled by `S`
  // (its blockTauRange); delta: the source's Delta; primary: emission is integrated
  // too (kTauMax parts), else only transmittance (shadow rays).
  void beginCells(SpanWalker* w, const Ray& ray, double t, double tFar, const CellLattice& lat,
                  FieldSampler* S, double delta, bool primary, const dvec3& origin) {
    cells_ = true;
    intervals_ = false;
    beginPieces(w, ray, t, tFar, S, delta, origin);
    primary_ = primary;
    haveBlock_ = false;
    const dvec3 lo = ray.origin - origin;  // the ray in index space: io + t id
    for (int r = 0; r < 3; ++r) {
      io_[r] = lat.A[r][0] * lo.x + lat.A[r][1] * lo.y + lat.A[r][2] * lo.z + lat.b[r];
      id_[r] = lat.A[r][0] * ray.dir.x + lat.A[r][1] * ray.dir.y + lat.A[r][2] * ray.dir.z;
    }
    double maxd = std::max(std::fabs(id_[0]), std::max(std::fabs(id_[1]), std::fabs(id_[2])));
    eps_ = maxd > 0 ? 1e-7 / maxd : 1e-12;
  }

  // Interval bisection of the lattice pieces [t0 + k H, t0 + (k + 1) H] from tStart.
  void beginIntervals(SpanWalker* w, const Ray& ray, double tStart, double tFar, double H,
                      FieldSampler* S, double delta, double tolTau, int maxDepth,
                      const dvec3& origin) {
    maxDepth_ = std::min(maxDepth, kMaxDepth);
    cells_ = false;
    intervals_ = true;
    beginPieces(w, ray, tStart, tFar, S, delta, origin);
    t0_ = tStart;
    step_ = H;
    tolTau_ = tolTau;
  }

  // Up to `batch` samples into the arrays; 0 when the ray has none left.
  int next(int batch, float* xs, float* ys, float* zs, float* ts, float* ratios, int* seqs) {
    return cells_       ? nextCells(batch, xs, ys, zs, ts, ratios, seqs)
           : intervals_ ? nextIntervals(batch, xs, ys, zs, ts, ratios, seqs)
                        : nextFixed(batch, xs, ys, zs, ts, ratios, seqs);
  }

 private:
  void common(SpanWalker* w, const Ray& ray, double t0, double tFar, const dvec3& origin) {
    walker_ = w;
    ray_ = ray;
    tFar_ = tFar;
    origin_ = origin;
    spanEnd_ = -INFINITY;
    w->begin(ray, t0, tFar);
  }
  // The pieces schedules' common start: from t, sampled by S, nothing queued yet.
  void beginPieces(SpanWalker* w, const Ray& ray, double t, double tFar, FieldSampler* S,
                   double delta, const dvec3& origin) {
    common(w, ray, t, tFar, origin);
    t_ = t;
    S_ = S;
    invDelta_ = 1.0 / delta;
    seq_ = 0;
    np_ = qp_ = 0;
  }
  // The next span ending after t: false when there is none.
  bool nextSpan(double t, double& a, double& b) {
    while (walker_->next(a, b))
      if (b > t) return true;
    return false;
  }
  void put(double t, float ratio, int seq, int m, float* xs, float* ys, float* zs, float* ts,
           float* ratios, int* seqs) const {
    const dvec3 p = ray_.origin + t * ray_.dir;
    xs[m] = float(p.x - origin_.x);  // the samplers' local frame
    ys[m] = float(p.y - origin_.y);
    zs[m] = float(p.z - origin_.z);
    ts[m] = float(t);
    ratios[m] = ratio;
    seqs[m] = seq;
  }

  int nextFixed(int batch, float* xs, float* ys, float* zs, float* ts, float* ratios, int* seqs) {
    int m = 0;
    while (m < batch && t_ < tFar_) {
      if (t_ >= spanEnd_) {
        double a, b;
        if (!nextSpan(t_, a, b)) {
          t_ = INFINITY;
          break;
        }
        spanEnd_ = b;
        if (t_ < a) {
          const double k = std::ceil((a - t_) / step_);
          t_ += k * step_;
          k_ += int(std::min(k, double(INT_MAX / 4)));
        }
        continue;
      }
      put(t_, ratio_, k_, m++, xs, ys, zs, ts, ratios, seqs);
      ++k_;
      t_ += step_;
    }
    return m;
  }

  // The cell of the lattice that r(t) lies in just past t, and the parameter at which
  // the ray leaves it (and, at block scale s = 8, the block).
  void cellAt(double t, int c[3]) const {
    const double te = t + eps_;
    for (int r = 0; r < 3; ++r) c[r] = int(std::floor(io_[r] + te * id_[r]));
  }
  double exitOf(const int c[3], int size) const {
    double e = INFINITY;
    for (int r = 0; r < 3; ++r) {
      if (id_[r] > 0) e = std::min(e, ((c[r] + 1) * double(size) - io_[r]) / id_[r]);
      else if (id_[r] < 0) e = std::min(e, (c[r] * double(size) - io_[r]) / id_[r]);
    }
    return e;
  }
  // One sample for the piece [a, b] of constant optical depth tau per Delta, at the
  // centroid of its emission weight tau e^(-tau s / Delta) (exact for a source linear
  // along the piece; the midpoint where the piece is thin).
  void queueConstant(double a, double b, double tau) {
    const double h = b - a, x = tau * h * invDelta_;  // the piece's optical depth
    double c = 0.5;  // centroid / h = 1/x - e^-x / (1 - e^-x)
    if (x > 1e-3) c = 1.0 / x - 1.0 / std::expm1(x);
    pend_[np_++] = {a + c * h, float(h * invDelta_), seq_++};
  }
  // Queue the samples of the piece [a, b]: `gauss` two Gauss-Legendre points (else the
  // midpoint), in `parts` equal parts.
  void queue(double a, double b, bool gauss, int parts) {
    const double h = (b - a) / parts;
    const float ratio = float((gauss ? 0.5 * h : h) * invDelta_);
    constexpr double g = 0.21132486540518713;  // (1 - 1/sqrt(3)) / 2
    for (int p = 0; p < parts; ++p) {
      const double s = a + p * h;
      if (gauss) {
        pend_[np_++] = {s + g * h, ratio, seq_++};
        pend_[np_++] = {s + (1 - g) * h, ratio, seq_++};
      } else {
        pend_[np_++] = {s + 0.5 * h, ratio, seq_++};
      }
    }
  }

  // The pieces schedules (cells, intervals): emit the queued samples, step over the gaps
  // between spans, and have `piece` queue the samples of the next piece from t_ (and
  // advance t_ past it).
  template <class Piece>
  int nextPieces(int batch, float* xs, float* ys, float* zs, float* ts, float* ratios, int* seqs,
                 Piece&& piece) {
    int m = 0;
    for (;;) {
      while (qp_ < np_ && m < batch) {
        const Pending& q = pend_[qp_++];
        put(q.t, q.ratio, q.seq, m++, xs, ys, zs, ts, ratios, seqs);
      }
      if (qp_ < np_ || m == batch) return m;
      np_ = qp_ = 0;
      if (!(t_ < tFar_)) return m;
      if (t_ >= spanEnd_) {
        double a, b;
        if (!nextSpan(t_, a, b)) {
          t_ = INFINITY;
          return m;
        }
        spanEnd_ = std::min(b, tFar_);
        if (t_ < a) {
          t_ = a;
          seq_ += 2;  // a gap: empty space between the spans
        }
        continue;
      }
      piece();
    }
  }

  int nextCells(int batch, float* xs, float* ys, float* zs, float* ts, float* ratios, int* seqs) {
    return nextPieces(batch, xs, ys, zs, ts, ratios, seqs, [this] { cellPiece(); });
  }
  int nextIntervals(int batch, float* xs, float* ys, float* zs, float* ts, float* ratios,
                    int* seqs) {
    return nextPieces(batch, xs, ys, zs, ts, ratios, seqs, [this] { intervalPiece(); });
  }

  // The cell holding t_ (or the whole block, or nothing, by the block's range).
  void cellPiece() {
    int c[3];
    cellAt(t_, c);
    const int B[3] = {c[0] >> 3, c[1] >> 3, c[2] >> 3};
    if (!haveBlock_ || B[0] != blk_[0] || B[1] != blk_[1] || B[2] != blk_[2]) {
      haveBlock_ = true;
      std::copy(B, B + 3, blk_);
      if (!S_->blockTauRange(B[0], B[1], B[2], lo_, hi_)) {
        lo_ = 0.f;
        hi_ = INFINITY;
      }
    }
    const double limit = spanEnd_;
    if (!(hi_ > 0.f)) {  // nothing visible in the block: skip it
      t_ = std::max(std::min(exitOf(B, 8), limit), t_ + eps_);
      seq_ += 2;
      return;
    }
    const bool constant = lo_ == hi_;
    if (constant && !primary_) {  // one sample for the block's whole chord: exact
      const double e = std::max(std::min(exitOf(B, 8), limit), t_ + eps_);
      queue(t_, e, false, 1);
      t_ = e;
      return;
    }
    const double e = std::max(std::min(exitOf(c, 1), limit), t_ + eps_);
    float clo = lo_, chi = hi_;  // the cell's own range (its corners), where known
    if (!constant && !S_->cellTauRange(c[0], c[1], c[2], clo, chi)) {
      clo = lo_;
      chi = hi_;
    }
    if (!(chi > 0.f)) {  // an empty cell
      t_ = e;
      seq_ += 2;
      return;
    }
    if (clo == chi) {  // constant: one sample, exact; primary: where its light comes from
      if (primary_)
        queueConstant(t_, e, chi);
      else
        queue(t_, e, false, 1);
      t_ = e;
      return;
    }
    int parts = 1;
    if (primary_) {
      const double tau = double(chi) * (e - t_) * invDelta_;
      parts = int(std::min(kMaxParts, std::max(1.0, std::ceil(tau / kTauMax))));
    }
    queue(t_, e, true, parts);
    t_ = e;
  }

  // The lattice piece holding t_, clipped to the span, bisected.
  void intervalPiece() {
    const double k = std::floor((t_ - t0_) / step_ + 1e-9);
    const double e = std::max(std::min(t0_ + (k + 1) * step_, spanEnd_), t_ + 1e-12 * step_);
    bisect(t_, e);
    t_ = e;
  }

  // Queue the accepted pieces of [a, b] in ray order (depth-first, left first). A piece
  // is accepted when its bounds cannot change its optical depth by more than tolTau, or
  // when they shrank to at most kSmooth of its parent's: tau is Lipschitz there (no edge
  // inside), and the midpoint rule's error is of second order in the piece's length.
  // Where an edge or a thin shell lies in the piece, the bounds do not shrink and it is
  // bisected on, down to maxDepth_: the half away from the feature shrinks, the half
  // holding it does not. When neither half shrinks, two levels down, the bounds are
  // loose rather than localising anything (noise: fBm's interval is nearly its whole
  // range over any box), and both halves are accepted, provided neither leaves more than
  // kLooseTau of optical depth unsettled (else two faces of a hard surface, one in each
  // half, would pass for noise).
  struct Bound {
    bool known;
    float lo, hi;
  };
  Bound boundOf(double a, double b) {
    Aabb box;
    box.extend(ray_.origin + a * ray_.dir - origin_);
    box.extend(ray_.origin + b * ray_.dir - origin_);
    Bound B{false, 0.f, INFINITY};
    B.known = S_->tauRange(box, B.lo, B.hi);
    return B;
  }
  static bool emptyBound(const Bound& B) { return B.known && !(B.hi > 0.f); }
  bool fine(const Bound& B, double len, float parentWidth) const {
    if (!B.known) return false;
    const float width = B.hi - B.lo;
    // (An unbounded width, opacity 1's, never shrank: inf <= 0.6 * inf would accept it.)
    return B.lo == B.hi || double(width) * len * invDelta_ <= tolTau_ ||
           (std::isfinite(width) && width <= kSmooth * parentWidth);
  }
  // Whether a piece's bounds leave at most kLooseTau of optical depth unsettled: only
  // then may loose bounds accept it. A hard surface's are as loose as noise's, but
  // settle up to the largest optical depth there is: a midpoint there can miss an opaque
  // chord (a slab's corner clipped at grazing incidence) whole.
  bool smallUncertainty(const Bound& B, double len) const {
    return B.known && double(B.hi - B.lo) * len * invDelta_ <= kLooseTau;
  }
  void accept(double a, double b) {
    pend_[np_++] = {0.5 * (a + b), float((b - a) * invDelta_), seq_++};
  }
  void bisect(double a, double b) {
    const Bound B = boundOf(a, b);
    if (emptyBound(B)) {
      seq_ += 2;
      return;
    }
    if (fine(B, b - a, NAN) || maxDepth_ == 0) accept(a, b);
    else refine(a, b, B, 0);
  }
  // [a, b] (at `depth`, not accepted): its halves decide.
  void refine(double a, double b, const Bound& B, int depth) {
    const double m = 0.5 * (a + b), half = 0.5 * (b - a);
    const float w = B.known ? B.hi - B.lo : INFINITY;
    const Bound H[2] = {boundOf(a, m), boundOf(m, b)};
    bool ok[2];
    for (int i = 0; i < 2; ++i) ok[i] = emptyBound(H[i]) || fine(H[i], half, w);
    const bool loose = depth >= 1 && !ok[0] && !ok[1] && smallUncertainty(H[0], half) &&
                       smallUncertainty(H[1], half);
    for (int i = 0; i < 2; ++i) {
      const double ha = i ? m : a, hb = i ? b : m;
      if (emptyBound(H[i])) seq_ += 2;
      else if (ok[i] || loose || depth + 1 >= maxDepth_) accept(ha, hb);
      else refine(ha, hb, H[i], depth + 1);
    }
  }

  struct Pending {
    double t;
    float ratio;
    int seq;
  };
  static constexpr int kMaxDepth = 4;  // pieces down to H / 16
  static constexpr float kSmooth = 0.6f;  // bounds of a half at most this of the whole
  static constexpr double kLooseTau = 0.25;  // loose bounds accepted up to this optical depth
  static constexpr double kMaxParts = 32;

  SpanWalker* walker_ = nullptr;
  Ray ray_{};
  dvec3 origin_{0};
  double t_ = 0, tFar_ = 0, spanEnd_ = -INFINITY;
  bool cells_ = false, intervals_ = false;
  double t0_ = 0, tolTau_ = 0;
  int maxDepth_ = kMaxDepth;
  // fixed
  double step_ = 0;
  float ratio_ = 0;
  int k_ = 0;
  // cells
  FieldSampler* S_ = nullptr;
  double invDelta_ = 1, eps_ = 0;
  double io_[3] = {0, 0, 0}, id_[3] = {0, 0, 0};
  bool primary_ = true, haveBlock_ = false;
  int blk_[3] = {0, 0, 0};
  float lo_ = 0, hi_ = 0;
  int seq_ = 0;
  Pending pend_[2 * 32];
  int np_ = 0, qp_ = 0;
};

}  // namespace detail
}  // namespace render
