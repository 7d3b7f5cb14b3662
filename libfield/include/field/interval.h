// Interval arithmetic in double precision with the documented numeric semantics of
// ops.h. Every function returns an enclosure of the op's exact range over the operand
// intervals; for monotone ops (add, sub, neg, sqrt, exp, log, atan, floor, ...) the
// enclosure is the exact range.
#pragma once
#include "field/ops.h"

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

// Apply one op. `levels` for Isoband, `imm` for PowI (exponent) and Isoband (half-width).
Interval intervalOp(Op op, const Interval& a, const Interval& b, const Interval& c,
                    double imm, const std::vector<double>* levels);

}  // namespace field
