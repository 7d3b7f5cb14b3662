#include "field/interval.h"
#include "field/noise.h"

#include <algorithm>
#include <cfloat>
#include <cmath>

namespace field {

double applyOpPoint(double e0, double e1, double v);

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Interval mono(double (*f)(double), const Interval& a) { return {f(a.lo), f(a.hi)}; }

Interval divI(const Interval& a, const Interval& b) {
  if (b.lo == 0 && b.hi == 0) return {0, 0};  // x / 0 = 0
  if (b.lo > 0 || b.hi < 0) {
    Interval inv{1.0 / b.hi, 1.0 / b.lo};
    return mulI(a, inv);
  }
  // Denominator reaches 0: the quotient is unbounded near it (and 0 at it).
  if (a.lo == 0 && a.hi == 0) return {0, 0};
  return Interval::everything();
}

Interval powiI(const Interval& a, double e) {
  int n = static_cast<int>(e);
  if (n == 0) return {1, 1};
  auto pw = [n](double v) { return std::pow(v, std::abs(n)); };
  Interval p;  // a^|n|
  if (std::abs(n) % 2 == 1) {
    p = {pw(a.lo), pw(a.hi)};
  } else {
    Interval m = absI(a);
    p = {pw(m.lo), pw(m.hi)};
  }
  if (n > 0) return p;
  return divI(Interval(1.0), p);
}

// sin over [lo, hi]: endpoints plus any interior extremum at pi/2 + k pi.
Interval sinI(const Interval& a) {
  if (!(a.width() < 2 * M_PI)) return {-1, 1};
  double lo = std::min(std::sin(a.lo), std::sin(a.hi));
  double hi = std::max(std::sin(a.lo), std::sin(a.hi));
  // maxima at pi/2 + 2k pi, minima at -pi/2 + 2k pi
  double kmax = std::ceil((a.lo - M_PI / 2) / (2 * M_PI));
  if (M_PI / 2 + kmax * 2 * M_PI <= a.hi) hi = 1;
  double kmin = std::ceil((a.lo + M_PI / 2) / (2 * M_PI));
  if (-M_PI / 2 + kmin * 2 * M_PI <= a.hi) lo = -1;
  return {lo, hi};
}

Interval cosI(const Interval& a) { return sinI({a.lo + M_PI / 2, a.hi + M_PI / 2}); }

Interval tanI(const Interval& a) {
  if (!(a.width() < M_PI)) return Interval::everything();
  // poles at pi/2 + k pi
  double k = std::ceil((a.lo - M_PI / 2) / M_PI);
  if (M_PI / 2 + k * M_PI <= a.hi) return Interval::everything();
  return {std::tan(a.lo), std::tan(a.hi)};
}

double clamp1(double v) { return v < -1 ? -1 : (v > 1 ? 1 : v); }

Interval wyvillI(const Interval& a) {
  Interval m = absI(a);  // C is even in r and decreasing in |r| on [0, 1]
  double lo = m.hi >= 1 ? 0.0 : wyvillKernel(m.hi);
  double hi = m.lo >= 1 ? 0.0 : wyvillKernel(m.lo);
  return {lo, hi};
}

Interval isobandI(const Interval& a, double half, const std::vector<double>& levels) {
  bool any = false, all = false;
  for (double l : levels) {
    double lo = l - half, hi = l + half;
    if (a.hi >= lo && a.lo <= hi) any = true;
    if (a.lo >= lo && a.hi <= hi) all = true;
  }
  if (all) return {1, 1};
  if (!any) return {0, 0};
  return {0, 1};
}

Interval powI(const Interval& a, const Interval& b) {
  if (a.lo >= 0) {
    // Monotone in each argument separately: extremes at the corners.
    // Near x = 0 a negative exponent is unbounded (and 0 at x = 0 exactly, by the
    // division rule): corners at x = 0 use the limit +inf, then 0 is added.
    auto p = [](double x, double y) {
      if (x == 0 && y < 0) return kInf;
      return std::pow(x, y);
    };
    double v[4] = {p(a.lo, b.lo), p(a.lo, b.hi), p(a.hi, b.lo), p(a.hi, b.hi)};
    Interval r{*std::min_element(v, v + 4), *std::max_element(v, v + 4)};
    if (a.lo == 0 && b.lo < 0) r = hull(r, Interval(0.0));
    // pow(x, y) is not monotone in y across x = 1 only in direction, corners still
    // bound it; x in [lo, hi] containing 1 gives 1 for every y.
    if (a.contains(1.0)) r = hull(r, Interval(1.0));
    return r;
  }
  if (b.isPoint() && std::floor(b.lo) != b.lo) {  // x < 0, non-integer y: 0
    Interval pos = a.hi > 0 ? powI({0, a.hi}, b) : Interval(0.0);
    return hull(pos, Interval(0.0));
  }
  return Interval::everything();
}

Interval atan2I(const Interval& y, const Interval& x) {
  if (x.lo > 0) {
    double v[4] = {std::atan2(y.lo, x.lo), std::atan2(y.lo, x.hi), std::atan2(y.hi, x.lo),
                   std::atan2(y.hi, x.hi)};
    return {*std::min_element(v, v + 4), *std::max_element(v, v + 4)};
  }
  return {-M_PI, M_PI};
}

Interval modI(const Interval& a, const Interval& b) {
  if (b.isPoint() && b.lo != 0) {
    double k = b.lo;
    double f0 = std::floor(a.lo / k), f1 = std::floor(a.hi / k);
    if (f0 == f1 && std::isfinite(f0)) {
      double r0 = a.lo - k * f0, r1 = a.hi - k * f1;
      return {std::min(r0, r1), std::max(r0, r1)};
    }
    return k > 0 ? Interval(0, k) : Interval(k, 0);
  }
  if (b.lo > 0) return {0, b.hi};
  if (b.hi < 0) return {b.lo, 0};
  return hull(hull(Interval(b.lo, 0), Interval(0, b.hi)), Interval(0.0));
}

Interval smoothstepI(const Interval& e0, const Interval& e1, const Interval& v) {
  if (!(e0.isPoint() && e1.isPoint())) return {0, 1};
  double s0 = applyOpPoint(e0.lo, e1.lo, v.lo), s1 = applyOpPoint(e0.lo, e1.lo, v.hi);
  return {std::min(s0, s1), std::max(s0, s1)};
}

// Perlin noise over a box: around the centre value with the per-axis slope bound
// (|noise(p) - noise(c)| <= kNoiseSlope * sum of half-widths), never wider than the
// global bound [-kNoiseBound, kNoiseBound]. Both constants are proven in noise.h.
Interval noiseI(const Interval& x, const Interval& y, const Interval& z) {
  const Interval all{-kNoiseBound, kNoiseBound};
  const Interval* in[3] = {&x, &y, &z};
  double c[3], r = 0;
  for (int k = 0; k < 3; ++k) {
    if (!(std::isfinite(in[k]->lo) && std::isfinite(in[k]->hi))) return all;
    c[k] = 0.5 * (in[k]->lo + in[k]->hi);
    r += 0.5 * (in[k]->hi - in[k]->lo);
  }
  if (!(kNoiseSlope * r < kNoiseBound)) return all;  // the slope bound cannot beat B
  double v = perlinNoise(c[0], c[1], c[2]);
  double rad = kNoiseSlope * r + 1e-12;  // + rounding of the double evaluation
  return {std::max(v - rad, -kNoiseBound), std::min(v + rad, kNoiseBound)};
}

}  // namespace

Interval intervalOp(Op op, const Interval& a, const Interval& b, const Interval& c,
                    double imm, const std::vector<double>* levels) {
  switch (op) {
    case Op::Const: return {imm, imm};
    case Op::X: case Op::Y: case Op::Z: return a;
    case Op::Neg: return {-a.hi, -a.lo};
    case Op::Abs: return absI(a);
    case Op::Square: return squareI(a);
    case Op::Sqrt: return {a.lo > 0 ? std::sqrt(a.lo) : 0.0, a.hi > 0 ? std::sqrt(a.hi) : 0.0};
    case Op::Exp: return mono(std::exp, a);
    case Op::Log: {
      auto lg = [](double v) { return std::log(v > double(FLT_MIN) ? v : double(FLT_MIN)); };
      return {lg(a.lo), lg(a.hi)};
    }
    case Op::Sin: return sinI(a);
    case Op::Cos: return cosI(a);
    case Op::Tan: return tanI(a);
    case Op::Asin: return {std::asin(clamp1(a.lo)), std::asin(clamp1(a.hi))};
    case Op::Acos: return {std::acos(clamp1(a.hi)), std::acos(clamp1(a.lo))};
    case Op::Atan: return mono(std::atan, a);
    case Op::Floor: return mono(std::floor, a);
    case Op::Ceil: return mono(std::ceil, a);
    case Op::Not: return boolI(a.surelyFalse(), a.surelyTrue());
    case Op::Wyvill: return wyvillI(a);
    case Op::Isoband: return isobandI(a, imm, *levels);
    case Op::PowI: return powiI(a, imm);
    case Op::Add: return {a.lo + b.lo, a.hi + b.hi};
    case Op::Sub: return {a.lo - b.hi, a.hi - b.lo};
    case Op::Mul: return mulI(a, b);
    case Op::Div: return divI(a, b);
    case Op::Pow: return powI(a, b);
    case Op::Min: return {std::min(a.lo, b.lo), std::min(a.hi, b.hi)};
    case Op::Max: return {std::max(a.lo, b.lo), std::max(a.hi, b.hi)};
    case Op::Atan2: return atan2I(a, b);
    case Op::Mod: return modI(a, b);
    case Op::Lt: return boolI(a.hi < b.lo, a.lo >= b.hi);
    case Op::Le: return boolI(a.hi <= b.lo, a.lo > b.hi);
    case Op::Gt: return boolI(a.lo > b.hi, a.hi <= b.lo);
    case Op::Ge: return boolI(a.lo >= b.hi, a.hi < b.lo);
    case Op::Eq:
      return boolI(a.isPoint() && b.isPoint() && a.lo == b.lo, a.hi < b.lo || b.hi < a.lo);
    case Op::Ne:
      return boolI(a.hi < b.lo || b.hi < a.lo, a.isPoint() && b.isPoint() && a.lo == b.lo);
    case Op::And:
      return boolI(a.surelyTrue() && b.surelyTrue(), a.surelyFalse() || b.surelyFalse());
    case Op::Or:
      return boolI(a.surelyTrue() || b.surelyTrue(), a.surelyFalse() && b.surelyFalse());
    case Op::Select:
      if (a.surelyTrue()) return b;
      if (a.surelyFalse()) return c;
      return hull(b, c);
    case Op::Smoothstep: return smoothstepI(a, b, c);
    case Op::MulAdd: {
      Interval m = mulI(a, b);
      return {m.lo + c.lo, m.hi + c.hi};
    }
    case Op::Noise: return noiseI(a, b, c);
    case Op::Sample: case Op::Var: return Interval::everything();  // the evaluator asks the dataset
    case Op::Count: break;
  }
  return Interval::everything();
}

double applyOpPoint(double e0, double e1, double v) {
  double w = e1 - e0;
  double t = w == 0 ? (v < e0 ? 0.0 : 1.0) : (v - e0) / w;
  t = t < 0 ? 0 : (t > 1 ? 1 : t);
  return t * t * (3 - 2 * t);
}

}  // namespace field
