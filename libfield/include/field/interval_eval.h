// The interval evaluator: runs a Program over an axis-aligned box and returns a
// conservative enclosure of the field's values there. It also records which min/max/
// select branches the box decides and keeps every instruction's enclosure, so the
// caller can shorten the program for that box (Program::shorten: decided branches
// dropped, values that are one constant over the box folded) before sampling inside it.
#pragma once
#include "field/interval.h"
#include "field/program.h"

#include <vector>

namespace field {

struct Box {
  double lo[3], hi[3];
};

class IntervalEvaluator {
 public:
  explicit IntervalEvaluator(const Program& program);
  // Unbound, with no scratch yet: bind() before eval(). (For callers that evaluate
  // region programs only: sizing the scratch for a whole program of a million
  // instructions costs megabytes per evaluator.)
  IntervalEvaluator() = default;
  // Evaluate another program from now on (reusing the scratch space).
  void bind(const Program& program);

  Interval eval(const Box& box);
  Interval eval(const Interval& x, const Interval& y, const Interval& z);
  // The enclosure alone, for callers that only bound (the renderer's interval bisection
  // and empty-space grid): the same result as eval(), but choices() and decided() are
  // not brought up to date.
  Interval enclose(const Box& box);

  // After eval(): the branch decisions, one per instruction of the program.
  const std::vector<Choice>& choices() const { return choices_; }
  // Number of branch ops decided, plus saturated ops (one value over the box, from
  // operands that are not), in the last eval(): 0 means shortening changes nothing.
  size_t decided() const { return decided_; }
  // After eval(): every instruction's enclosure over the box.
  const std::vector<Interval>& values() const { return slots_; }
  // Convenience: the program shortened by the last eval()'s decisions and constants.
  Program shortened() const { return program_->shorten(choices_, &slots_); }

 private:
  template <bool kDecide>
  Interval run(const Interval& x, const Interval& y, const Interval& z);
  const Program* program_ = nullptr;
  std::vector<Interval> slots_;
  std::vector<Choice> choices_;
  size_t decided_ = 0;
};

}  // namespace field
