#include "field/interval_eval.h"

#include <cmath>

namespace field {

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
  return run<true>(x, y, z);
}

Interval IntervalEvaluator::enclose(const Box& box) {
  return run<false>({box.lo[0], box.hi[0]}, {box.lo[1], box.hi[1]}, {box.lo[2], box.hi[2]});
}

template <bool kDecide>
Interval IntervalEvaluator::run(const Interval& x, const Interval& y, const Interval& z) {
  const auto& ins = program_->instrs();
  const auto& levels = program_->levelSets();
  if constexpr (kDecide) decided_ = 0;
  for (size_t i = 0; i < ins.size(); ++i) {
    const Instr& in = ins[i];
    Choice ch = Choice::Both;
    Interval r;
    switch (in.op) {
      case Op::X: r = x; break;
      case Op::Y: r = y; break;
      case Op::Z: r = z; break;
      case Op::Const: r = Interval(in.imm); break;
      // The most frequent operations inline, through interval.h's definitions where they
      // are not one line (intervalOp's own: the call per instruction through intervalOp
      // was a third of an interval evaluation).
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
      case Op::Mul: r = mulI(slots_[in.a], slots_[in.b]); break;
      case Op::MulAdd: {
        const Interval m = mulI(slots_[in.a], slots_[in.b]);
        const Interval& c = slots_[in.c];
        r = {m.lo + c.lo, m.hi + c.hi};
        break;
      }
      case Op::Sqrt: {
        const Interval& a = slots_[in.a];
        r = {a.lo > 0 ? std::sqrt(a.lo) : 0.0, a.hi > 0 ? std::sqrt(a.hi) : 0.0};
        break;
      }
      case Op::Abs: r = absI(slots_[in.a]); break;
      case Op::Lt: r = boolI(slots_[in.a].hi < slots_[in.b].lo, slots_[in.a].lo >= slots_[in.b].hi); break;
      case Op::Le: r = boolI(slots_[in.a].hi <= slots_[in.b].lo, slots_[in.a].lo > slots_[in.b].hi); break;
      case Op::Gt: r = boolI(slots_[in.a].lo > slots_[in.b].hi, slots_[in.a].hi <= slots_[in.b].lo); break;
      case Op::Ge: r = boolI(slots_[in.a].lo >= slots_[in.b].hi, slots_[in.a].hi < slots_[in.b].lo); break;
      case Op::Square: r = squareI(slots_[in.a]); break;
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
    if constexpr (kDecide) {
      choices_[i] = ch;
      decided_ += ch != Choice::Both || (r.lo == r.hi && program_->saturates(i, slots_));
    } else {
      (void)ch;
    }
  }
  return slots_[program_->output()];
}

}  // namespace field
