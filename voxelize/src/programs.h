// Programs as the voxeliser's workers use them (private to voxelize/src): a program
// with its tape compiled lazily once, the shortened program to use inside a box after an
// interval evaluation, and per-thread evaluators: batch ones for a few tapes at a time,
// one interval evaluator.
#pragma once
#include "field/batch_eval.h"
#include "field/interval_eval.h"
#include "field/program.h"
#include "field/tape.h"

#include <memory>
#include <mutex>

namespace voxel {

// A program and its tape (compiled lazily, once, by whichever thread needs it first).
struct CompiledProg {
  field::Program prog;
  std::once_flag once;
  std::unique_ptr<field::Tape> tape;
  explicit CompiledProg(field::Program p) : prog(std::move(p)) {}
  const field::Tape& getTape() {
    std::call_once(once, [this] { tape = std::make_unique<field::Tape>(field::Tape::compile(prog)); });
    return *tape;
  }
};
using ProgPtr = std::shared_ptr<CompiledProg>;

inline ProgPtr makeProg(field::Program p) { return std::make_shared<CompiledProg>(std::move(p)); }

// After an interval evaluation over a box: the program to use inside it.
inline ProgPtr maybeShorten(const field::IntervalEvaluator& ie, const ProgPtr& current, bool leafLevel) {
  if (ie.decided() == 0) return current;
  field::Program s = ie.shortened();
  if (leafLevel && s.size() * 4 > current->prog.size() * 3) return current;
  if (s.size() >= current->prog.size()) return current;
  return makeProg(std::move(s));
}

// Per-thread batch evaluators, a few tapes at a time. Slots own their program, so a
// freed program's address can never be mistaken for a live one.
struct EvalCache {
  struct Slot {
    ProgPtr prog;
    std::unique_ptr<field::BatchEvaluator> be;
  };
  Slot slots[8];
  unsigned next = 0;
  // A slot taken over by another program keeps its evaluator, bound to the new tape
  // (its register file is reused: per-leaf programs change at nearly every leaf).
  field::BatchEvaluator& get(const ProgPtr& p) {
    for (auto& s : slots)
      if (s.prog == p) return *s.be;
    Slot& s = slots[next++ % 8];
    s.prog = p;
    if (s.be) s.be->bind(p->getTape());
    else s.be = std::make_unique<field::BatchEvaluator>(p->getTape());
    return *s.be;
  }
  // One interval evaluator per thread, bound to `p` (no allocation per leaf).
  field::IntervalEvaluator& interval(const field::Program& p) {
    if (ie) ie->bind(p);
    else ie = std::make_unique<field::IntervalEvaluator>(p);
    return *ie;
  }
  std::unique_ptr<field::IntervalEvaluator> ie;
};

}  // namespace voxel
