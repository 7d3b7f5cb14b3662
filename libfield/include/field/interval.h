// Interval arithmetic in double precision with the documented numeric semantics of
// ops.h. Every function returns an enclosure of the op's exact range over the operand
// intervals; for monotone ops (add, sub, neg, sqrt, exp, log, atan, floor, ...) the
// enclosure is the exact range.
#pragma once
#include "field/ops.h"

#include <algorithm>
#include <limits>
#include <vector>

namespace field {

struct Interval {
  double lo = 0, hi = 0;
  Interval() = default;
  Interval(double v) : lo(v), hi(v) {}  // NOLINT: a point
  Interval(double l, double h) : lo(l), hi(h) {}
  bool contains(double v) const { return lo <= v && v <= hi; }
  bool isPoint() const { return lo == hi; }
  double width() const { return hi - lo; }
  // The boolean convention: any non-zero value is true.
  bool surelyTrue() const { return lo > 0 || hi < 0; }
  bool surelyFalse() const { return lo == 0 && hi == 0; }
  static Interval everything() {
    double inf = std::numeric_limits<double>::infinity();
    return {-inf, inf};
  }
};

inline Interval hull(const Interval& a, const Interval& b) {
  return {a.lo < b.lo ? a.lo : b.lo, a.hi > b.hi ? a.hi : b.hi};
}

// The operations the interval evaluator also runs inline (interval_eval.cpp): one
// definition each, so both give the same bits.
// x * y with 0 * inf = 0 (keeps bounds finite-safe).
inline Interval mulI(const Interval& a, const Interval& b) {
  auto m = [](double x, double y) { return x == 0 || y == 0 ? 0.0 : x * y; };
  const double p0 = m(a.lo, b.lo), p1 = m(a.lo, b.hi), p2 = m(a.hi, b.lo), p3 = m(a.hi, b.hi);
  return {std::min(std::min(p0, p1), std::min(p2, p3)), std::max(std::max(p0, p1), std::max(p2, p3))};
}
inline Interval squareI(const Interval& a) {
  if (a.lo >= 0) return {a.lo * a.lo, a.hi * a.hi};
  if (a.hi <= 0) return {a.hi * a.hi, a.lo * a.lo};
  const double m = std::max(-a.lo, a.hi);
  return {0, m * m};
}
inline Interval absI(const Interval& a) {
  if (a.lo >= 0) return a;
  if (a.hi <= 0) return {-a.hi, -a.lo};
  return {0, std::max(-a.lo, a.hi)};
}
// 1 surely true, 0 surely false, else either.
inline Interval boolI(bool surelyTrue, bool surelyFalse) {
  return surelyTrue ? Interval{1, 1} : surelyFalse ? Interval{0, 0} : Interval{0, 1};
}

// Apply one op. `levels` for Isoband, `imm` for PowI (exponent) and Isoband (half-width).
Interval intervalOp(Op op, const Interval& a, const Interval& b, const Interval& c,
                    double imm, const std::vector<double>* levels);

}  // namespace field
