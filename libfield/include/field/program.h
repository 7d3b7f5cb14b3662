// A FieldProgram: the sub-DAG of one field, flattened into a linear SSA instruction list
// (operands before users). The interval evaluator runs on it and reports which min/max/
// select branches a box decides; `shorten` then drops the undecided-away branches, and
// Tape::compile turns any program into a register-allocated tape for the batch and
// gradient evaluators.
#pragma once
#include "field/dag.h"

#include <cstdint>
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
  // `choices` has one entry per instruction. Dead code is removed.
  Program shorten(const std::vector<Choice>& choices) const;

 private:
  std::vector<Instr> instrs_;
  uint32_t output_ = 0;
  std::vector<std::vector<double>> levelSets_;
  std::vector<DatasetPtr> datasets_;
};

}  // namespace field
