// Reconstruction kernels shared by every discrete dataset (dense volumes, OpenVDB grids):
// nearest, trilinear and tricubic Catmull-Rom interpolation of samples at integer index
// positions, with the exact gradient of the reconstruction in index space, and the
// bound on tricubic overshoot used by the interval rules.
#pragma once
#include "field/dataset.h"

#include <algorithm>
#include <cmath>

namespace field {

// Catmull-Rom weights and their derivatives at t in [0, 1] for samples -1, 0, 1, 2.
inline void catmullRomWeights(double t, double w[4], double dw[4]) {
  double t2 = t * t, t3 = t2 * t;
  w[0] = 0.5 * (-t3 + 2 * t2 - t);
  w[1] = 0.5 * (3 * t3 - 5 * t2 + 2);
  w[2] = 0.5 * (-3 * t3 + 4 * t2 + t);
  w[3] = 0.5 * (t3 - t2);
  dw[0] = 0.5 * (-3 * t2 + 4 * t - 1);
  dw[1] = 0.5 * (9 * t2 - 10 * t);
  dw[2] = 0.5 * (-9 * t2 + 8 * t + 1);
  dw[3] = 0.5 * (3 * t2 - 2 * t);
}

// Sum of the negative tensor-product Catmull-Rom weights, maximised over t (t = 1/2):
// 3 P^2 N + N^3 with P = 9/8, N = 1/8. A tricubic value lies within
// [min - kTricubicOvershoot*(max-min), max + kTricubicOvershoot*(max-min)] of its 64
// samples.
constexpr double kTricubicOvershoot = 3 * (9.0 / 8) * (9.0 / 8) * (1.0 / 8) + 1.0 / 512 + 1e-9;

// Enclosure of every value the reconstruction takes from samples in [mn, mx]: the
// tricubic overshoot added, and a relative margin for the float evaluation's rounding
// (none for a constant region, which reconstructs exactly).
inline Interval reconstructionRange(Interpolation interp, double mn, double mx) {
  if (interp == Interpolation::Tricubic) {
    double w = (mx - mn) * kTricubicOvershoot;
    mn -= w;
    mx += w;
  }
  if (mn == mx) return {mn, mx};
  double eps = 1e-6 * std::max(std::fabs(mn), std::fabs(mx));
  return {mn - eps, mx + eps};
}

// The index-space box enclosing a world box under an affine world -> index map
// (`toIndex(x, y, z, idx)`), through the box's 8 corners.
template <class ToIndex>
inline void indexBoxOf(const Interval& x, const Interval& y, const Interval& z,
                       const ToIndex& toIndex, double lo[3], double hi[3]) {
  for (int k = 0; k < 3; ++k) {
    lo[k] = INFINITY;
    hi[k] = -INFINITY;
  }
  for (int c = 0; c < 8; ++c) {
    double idx[3];
    toIndex(c & 1 ? x.hi : x.lo, c & 2 ? y.hi : y.lo, c & 4 ? z.hi : z.lo, idx);
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], idx[k]);
      hi[k] = std::max(hi[k], idx[k]);
    }
  }
}

// Index-space support of the kernel around a continuous index c: samples
// floor(c) + lo .. floor(c) + hi are read (nearest: round(c)).
inline int kernelLo(Interpolation i) { return i == Interpolation::Tricubic ? -1 : 0; }
inline int kernelHi(Interpolation i) {
  return i == Interpolation::Tricubic ? 2 : (i == Interpolation::Trilinear ? 1 : 0);
}

// Reconstruct at continuous index idx; `at(i, j, k)` returns the sample (any value
// outside the data). gi (optional) receives the index-space gradient.
template <class Fetch>
inline double reconstruct(Interpolation interp, const double idx[3], const Fetch& at,
                          double* gi = nullptr) {
  if (gi) gi[0] = gi[1] = gi[2] = 0;
  switch (interp) {
    case Interpolation::Nearest:
      return at(std::lround(idx[0]), std::lround(idx[1]), std::lround(idx[2]));
    case Interpolation::Trilinear: {
      long i0[3];
      double f[3];
      for (int k = 0; k < 3; ++k) {
        double fl = std::floor(idx[k]);
        i0[k] = long(fl);
        f[k] = idx[k] - fl;
      }
      double c[2][2][2];
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b)
          for (int e = 0; e < 2; ++e) c[a][b][e] = at(i0[0] + a, i0[1] + b, i0[2] + e);
      double c00 = c[0][0][0] + (c[1][0][0] - c[0][0][0]) * f[0];
      double c10 = c[0][1][0] + (c[1][1][0] - c[0][1][0]) * f[0];
      double c01 = c[0][0][1] + (c[1][0][1] - c[0][0][1]) * f[0];
      double c11 = c[0][1][1] + (c[1][1][1] - c[0][1][1]) * f[0];
      double c0 = c00 + (c10 - c00) * f[1], c1 = c01 + (c11 - c01) * f[1];
      if (gi) {
        double dx00 = c[1][0][0] - c[0][0][0], dx10 = c[1][1][0] - c[0][1][0];
        double dx01 = c[1][0][1] - c[0][0][1], dx11 = c[1][1][1] - c[0][1][1];
        double dx0 = dx00 + (dx10 - dx00) * f[1], dx1 = dx01 + (dx11 - dx01) * f[1];
        gi[0] = dx0 + (dx1 - dx0) * f[2];
        double dy0 = c10 - c00, dy1 = c11 - c01;
        gi[1] = dy0 + (dy1 - dy0) * f[2];
        gi[2] = c1 - c0;
      }
      return c0 + (c1 - c0) * f[2];
    }
    case Interpolation::Tricubic: {
      long i0[3];
      double w[3][4], dw[3][4];
      for (int k = 0; k < 3; ++k) {
        double fl = std::floor(idx[k]);
        i0[k] = long(fl) - 1;
        catmullRomWeights(idx[k] - fl, w[k], dw[k]);
      }
      double v = 0, g[3] = {0, 0, 0};
      for (int c = 0; c < 4; ++c) {
        for (int b = 0; b < 4; ++b) {
          double rx = 0, rdx = 0;
          for (int a = 0; a < 4; ++a) {
            double s = at(i0[0] + a, i0[1] + b, i0[2] + c);
            rx += w[0][a] * s;
            rdx += dw[0][a] * s;
          }
          v += w[1][b] * w[2][c] * rx;
          g[0] += w[1][b] * w[2][c] * rdx;
          g[1] += dw[1][b] * w[2][c] * rx;
          g[2] += w[1][b] * dw[2][c] * rx;
        }
      }
      if (gi)
        for (int k = 0; k < 3; ++k) gi[k] = g[k];
      return v;
    }
  }
  return 0;
}

}  // namespace field
