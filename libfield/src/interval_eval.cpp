#include "field/interval_eval.h"

#include <algorithm>
#include <cmath>

namespace field {

namespace {

// interval.cpp's mulI: 0 * inf = 0 keeps bounds finite-safe.
inline Interval mulInterval(const Interval& a, const Interval& b) {
  auto m = [](double x, double y) { return x == 0 || y == 0 ? 0.0 : x * y; };
  const double p0 = m(a.lo, b.lo), p1 = m(a.lo, b.hi), p2 = m(a.hi, b.lo), p3 = m(a.hi, b.hi);
  return {std::min(std::min(p0, p1), std::min(p2, p3)), std::max(std::max(p0, p1), std::max(p2, p3))};
}

// interval.cpp's boolI: 1 surely true, 0 surely false, else either.
inline Interval truth(bool surelyTrue, bool surelyFalse) {
  return surelyTrue ? Interval{1, 1} : surelyFalse ? Interval{0, 0} : Interval{0, 1};
}

}  // namespace

IntervalEvaluator::IntervalEvaluator(const Program& program)
    : program_(&program), slots_(program.size()), choices_(program.size(), Choice::Both) {}

void IntervalEvaluator::bind(const Program& program) {
  program_ = &program;
  if (slots_.size() < program.size()) {
    slots_.resize(program.size());
    choices_.resize(program.size(), Choice::Both);
  }
}

Interval IntervalEvaluator::eval(const Box& box) {
  return eval({box.lo[0], box.hi[0]}, {box.lo[1], box.hi[1]}, {box.lo[2], box.hi[2]});
}

Interval IntervalEvaluator::eval(const Interval& x, const Interval& y, const Interval& z) {
  const auto& ins = program_->instrs();
  const auto& levels = program_->levelSets();
  decided_ = 0;
  for (size_t i = 0; i < ins.size(); ++i) {
    const Instr& in = ins[i];
    Choice ch = Choice::Both;
    Interval r;
    switch (in.op) {
      case Op::X: r = x; break;
      case Op::Y: r = y; break;
      case Op::Z: r = z; break;
      case Op::Const: r = Interval(in.imm); break;
      // The most frequent operations inline (the same formulas as intervalOp's: the
      // call per instruction was a third of an interval evaluation).
      case Op::Add: {
        const Interval &a = slots_[in.a], &b = slots_[in.b];
        r = {a.lo + b.lo, a.hi + b.hi};
        break;
      }
      case Op::Sub: {
        const Interval &a = slots_[in.a], &b = slots_[in.b];
        r = {a.lo - b.hi, a.hi - b.lo};
        break;
      }
      case Op::Neg: {
        const Interval& a = slots_[in.a];
        r = {-a.hi, -a.lo};
        break;
      }
      case Op::Mul: r = mulInterval(slots_[in.a], slots_[in.b]); break;
      case Op::MulAdd: {
        const Interval m = mulInterval(slots_[in.a], slots_[in.b]);
        const Interval& c = slots_[in.c];
        r = {m.lo + c.lo, m.hi + c.hi};
        break;
      }
      case Op::Sqrt: {
        const Interval& a = slots_[in.a];
        r = {a.lo > 0 ? std::sqrt(a.lo) : 0.0, a.hi > 0 ? std::sqrt(a.hi) : 0.0};
        break;
      }
      case Op::Abs: {
        const Interval& a = slots_[in.a];
        if (a.lo >= 0) r = a;
        else if (a.hi <= 0) r = {-a.hi, -a.lo};
        else r = {0, std::max(-a.lo, a.hi)};
        break;
      }
      case Op::Lt: r = truth(slots_[in.a].hi < slots_[in.b].lo, slots_[in.a].lo >= slots_[in.b].hi); break;
      case Op::Le: r = truth(slots_[in.a].hi <= slots_[in.b].lo, slots_[in.a].lo > slots_[in.b].hi); break;
      case Op::Gt: r = truth(slots_[in.a].lo > slots_[in.b].hi, slots_[in.a].hi <= slots_[in.b].lo); break;
      case Op::Ge: r = truth(slots_[in.a].lo >= slots_[in.b].hi, slots_[in.a].hi < slots_[in.b].lo); break;
      case Op::Square: {
        const Interval& a = slots_[in.a];
        if (a.lo >= 0) r = {a.lo * a.lo, a.hi * a.hi};
        else if (a.hi <= 0) r = {a.hi * a.hi, a.lo * a.lo};
        else {
          const double m = std::max(-a.lo, a.hi);
          r = {0, m * m};
        }
        break;
      }
      case Op::Var: r = Interval::everything(); break;
      case Op::Sample:
        r = program_->datasets()[in.aux]->range(slots_[in.a], slots_[in.b], slots_[in.c]);
        break;
      case Op::Min: {
        const Interval &a = slots_[in.a], &b = slots_[in.b];
        if (a.hi <= b.lo) { ch = Choice::First; r = a; }
        else if (b.hi <= a.lo) { ch = Choice::Second; r = b; }
        else r = intervalOp(in.op, a, b, {}, 0, nullptr);
        break;
      }
      case Op::Max: {
        const Interval &a = slots_[in.a], &b = slots_[in.b];
        if (a.lo >= b.hi) { ch = Choice::First; r = a; }
        else if (b.lo >= a.hi) { ch = Choice::Second; r = b; }
        else r = intervalOp(in.op, a, b, {}, 0, nullptr);
        break;
      }
      case Op::Select: {
        const Interval& c = slots_[in.a];
        if (c.surelyTrue()) { ch = Choice::First; r = slots_[in.b]; }
        else if (c.surelyFalse()) { ch = Choice::Second; r = slots_[in.c]; }
        else r = hull(slots_[in.b], slots_[in.c]);
        break;
      }
      default: {
        int k = arity(in.op);
        static const Interval kNone;
        r = intervalOp(in.op, k >= 1 ? slots_[in.a] : kNone, k >= 2 ? slots_[in.b] : kNone,
                       k >= 3 ? slots_[in.c] : kNone, in.imm,
                       in.op == Op::Isoband ? &levels[in.aux] : nullptr);
      }
    }
    if (std::isnan(r.lo) || std::isnan(r.hi)) r = Interval::everything();
    slots_[i] = r;
    choices_[i] = ch;
    decided_ += ch != Choice::Both || (r.lo == r.hi && program_->saturates(i, slots_));
  }
  return slots_[program_->output()];
}

}  // namespace field
