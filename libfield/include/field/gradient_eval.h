// The gradient evaluator: forward-mode automatic differentiation over a tape. Every
// register carries a value and its three partial derivatives, so normals of live fields
// are exact (no extra samples). Piecewise-constant ops (floor, comparisons, isoband)
// have zero derivative; min/max/select/abs take the derivative of the active branch.
#pragma once
#include "field/tape.h"

#include <cstddef>
#include <vector>

namespace field {

class GradientEvaluator {
 public:
  static constexpr size_t kLanes = 64;

  explicit GradientEvaluator(const Tape& tape);
  GradientEvaluator() = default;  // unbound: bind() before eval()
  // Evaluate another tape from now on (the scratch grows when it needs more).
  void bind(const Tape& tape);

  // Values and gradients at n points (any n). Returns the number of non-finite
  // results replaced (as BatchEvaluator does).
  size_t eval(const float* x, const float* y, const float* z, float* value, float* dx,
              float* dy, float* dz, size_t n);

 private:
  size_t evalBlock(const float* x, const float* y, const float* z, float* value, float* dx,
                   float* dy, float* dz, size_t n);
  const Tape* tape_ = nullptr;
  std::vector<float> storage_;  // per register: v, dx, dy, dz blocks of kLanes
};

}  // namespace field
