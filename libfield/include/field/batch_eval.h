// The batch evaluator: runs a tape over blocks of points in structure-of-arrays form,
// one op over the whole block at a time, so every kernel is a plain loop GCC vectorises.
// This is how the voxeliser and the direct renderer evaluate fields.
#pragma once
#include "field/tape.h"

#include <cstddef>
#include <vector>

namespace field {

class BatchEvaluator {
 public:
  static constexpr size_t kLanes = 256;
  static constexpr size_t kPad = 16;  // the widest vector (AVX-512: 16 floats)

  explicit BatchEvaluator(const Tape& tape);
  // Unbound, with no register file yet: bind() before eval() (for callers that bind
  // region tapes only: a whole program's file can take megabytes).
  BatchEvaluator() = default;
  // Evaluate another tape from now on (the register file grows when it needs more).
  void bind(const Tape& tape);

  // Evaluates n points (any n; processed kLanes at a time) into out[0..n). A point's
  // value does not depend on n or on where in the batch it is: a block of fewer than
  // kLanes points is padded to a multiple of kPad, so every point goes through the
  // kernels' vector bodies (a loop's scalar remainder may round differently: fused
  // multiply-adds, another instruction set).
  // Non-finite results are replaced (NaN -> 0, +-inf -> +-FLT_MAX); returns how many.
  size_t eval(const float* x, const float* y, const float* z, float* out, size_t n);
  // The same for a tape with extra inputs (Op::Var): vars[k][0..n) is input k, for
  // k < tape.numVars(). eval() on such a tape throws std::logic_error.
  size_t evalWithVars(const float* x, const float* y, const float* z,
                      const float* const* vars, float* out, size_t n);

  const Tape& tape() const { return *tape_; }

 private:
  size_t evalBlock(const float* x, const float* y, const float* z, const float* const* vars,
                   size_t offset, float* out, size_t n);
  const Tape* tape_ = nullptr;
  std::vector<float> storage_;
  std::vector<float*> regs_;
  std::vector<float> padded_;  // a short block's inputs, padded (3 + vars) x kLanes
};

// Replace non-finite values in place (NaN -> 0, +-inf -> +-FLT_MAX); returns the count.
size_t sanitize(float* v, size_t n);

}  // namespace field
