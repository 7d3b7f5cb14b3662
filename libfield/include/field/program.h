// A FieldProgram: the sub-DAG of one field, flattened into a linear SSA instruction list
// (operands before users). The interval evaluator runs on it and reports which min/max/
// select branches a box decides and which values are one constant over the box;
// `shorten` then drops the decided-away branches, folds those constants (a compact
// kernel far from its centre, a clamp past its bound, an empty dataset region) and the
// identities they leave (x + 0, x * 1), and Tape::compile turns any program into a
// register-allocated tape for the batch and gradient evaluators.
#pragma once
#include "field/dag.h"
#include "field/interval.h"

#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

namespace field {

struct Instr {
  Op op;
  uint32_t a = 0, b = 0, c = 0;  // operand instruction indices (by arity)
  double imm = 0.0;              // Const value, PowI exponent, Isoband half-width
  uint32_t aux = 0;              // Isoband: Program::levelSets; Sample: Program::datasets
};

// Per-instruction branch decision from interval evaluation.
enum class Choice : uint8_t { Both = 0, First = 1, Second = 2 };

class Program {
 public:
  static Program compile(const Dag& dag, NodeId root);

  const std::vector<Instr>& instrs() const { return instrs_; }
  uint32_t output() const { return output_; }
  size_t size() const { return instrs_.size(); }
  const std::vector<std::vector<double>>& levelSets() const { return levelSets_; }
  const std::vector<DatasetPtr>& datasets() const { return datasets_; }
  // The program is one constant (after shortening, say).
  bool isConstant() const { return instrs_[output_].op == Op::Const; }
  double constantValue() const { return instrs_[output_].imm; }

  // Min/Max: First = a, Second = b. Select: First = then (b), Second = else (c).
  // `choices` has one entry per instruction. Dead code is removed. With `values` (the
  // interval evaluator's enclosure of every instruction over the same box), an
  // instruction whose enclosure is one finite value v becomes the constant v when the
  // op saturates there (some operand is not one value: the exact function is v at every
  // point of the box) or when all its operands are constants after folding; then
  // x + 0, 0 + x, x - 0, x * 1, 1 * x and x / 1 become x.
  Program shorten(const std::vector<Choice>& choices,
                  const std::vector<Interval>* values = nullptr) const;

  // The same function with the values computed from x, y, z and constants alone, in at
  // most kRecomputeCost operations, computed again where they are used more than
  // `window` instructions after their last computation, instead of being kept for the
  // later use: CSE shares such a value between terms far apart (100 000 blobs at 4 or 5
  // decimals share `x - c` between blobs across the whole sum), and a tape would keep
  // every one in a register (47 585 registers, or more than a tape has). Tape::compile
  // applies it where a tape would hold too many. Nothing (no value) when no value is
  // used that far from where it is.
  static constexpr int kRecomputeCost = 3;
  std::optional<Program> recomputeDistantInputTerms(size_t window) const;

  // Whether shorten(choices, &values) would fold instruction i because its op
  // saturates over the box (the interval evaluator counts these as decisions).
  bool saturates(size_t i, const std::vector<Interval>& values) const {
    const Instr& in = instrs_[i];
    const int k = arity(in.op);
    const Interval& v = values[i];
    if (k == 0 || !(v.lo == v.hi) || !std::isfinite(v.lo)) return false;
    return !values[in.a].isPoint() || (k >= 2 && !values[in.b].isPoint()) ||
           (k >= 3 && !values[in.c].isPoint());
  }

 private:
  std::vector<Instr> instrs_;
  uint32_t output_ = 0;
  std::vector<std::vector<double>> levelSets_;
  std::vector<DatasetPtr> datasets_;
};

}  // namespace field
