// A register-allocated tape: the executable form of a Program for the batch and
// gradient evaluators. Registers 0, 1, 2 are the inputs x, y, z; others are reused as
// soon as their value is dead. Binary ops with a constant operand become immediate
// variants, and a few common patterns are fused (k1*a + k2, k - k1*a, (a + k)^2,
// a^2 + b, (a + k)^2 + b, |a + k|) when the inner value has no other use. Where a
// tape would hold hundreds of registers, a value of x, y, z and constants alone that
// the program shares between uses far apart is computed again near each
// (Program::recomputeDistantInputTerms), so sharing cannot make a tape hold thousands.
#pragma once
#include "field/program.h"

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace field {

enum class TOp : uint8_t {
  // The first values mirror enum Op one to one (static_cast<TOp>(op)).
#define FIELD_TOP_ENUM(name, arity, comm) name,
  FIELD_OPS(FIELD_TOP_ENUM)
#undef FIELD_TOP_ENUM
  // Extras, past Op::Count:
  AddC,     // a + k
  MulC,     // a * k
  SubCX,    // k - a
  DivXC,    // a / k (k != 0)
  DivCX,    // k / a
  MinC, MaxC,
  LtC, LeC, GtC, GeC,  // a < k, ...
  MulAddC,  // a * k + k2
  SqDiffC,  // (a + k)^2
  SqAdd,    // a*a + b
  SqDiffAdd,  // (a + k)^2 + b
  AbsC,     // |a + k|
  Fill,     // register := k (constants that must be materialised)
};
static_assert(static_cast<int>(TOp::AddC) == static_cast<int>(Op::Count),
              "TOp must extend Op");

struct TapeInstr {
  TOp op;
  uint16_t out = 0, a = 0, b = 0, c = 0;
  float k = 0.f, k2 = 0.f;  // immediates
  uint32_t aux = 0;         // Isoband: level set index; Sample: dataset index
};

class Tape {
 public:
  static constexpr uint16_t kRegX = 0, kRegY = 1, kRegZ = 2;

  static Tape compile(const Program& program);
  // Where a tape would hold more than kMaxHeldRegisters, a value of x, y, z and
  // constants alone used more than kRecomputeWindow instructions after its last
  // computation is computed again (Program::recomputeDistantInputTerms).
  static constexpr size_t kMaxHeldRegisters = 256, kRecomputeWindow = 64;
  struct TooManyRegisters : std::length_error {
    using std::length_error::length_error;
  };

  const std::vector<TapeInstr>& instrs() const { return instrs_; }
  uint16_t numRegisters() const { return numRegs_; }
  // Extra inputs (Op::Var k lives in register 3 + k), 0 for fields of p alone.
  uint16_t numVars() const { return numVars_; }
  uint16_t outputRegister() const { return outReg_; }
  const std::vector<std::vector<float>>& levelSets() const { return levelSets_; }
  const std::vector<DatasetPtr>& datasets() const { return datasets_; }
  bool isConstant() const { return isConst_; }
  float constantValue() const { return constValue_; }
  std::string dump() const;

 private:
  static Tape compileAsIs(const Program& program);
  std::vector<TapeInstr> instrs_;
  uint16_t numRegs_ = 3;
  uint16_t numVars_ = 0;
  uint16_t outReg_ = 0;
  std::vector<std::vector<float>> levelSets_;
  std::vector<DatasetPtr> datasets_;
  bool isConst_ = false;
  float constValue_ = 0.f;
};

const char* topName(TOp op);

}  // namespace field
