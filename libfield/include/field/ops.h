// The op table shared by the DAG, the tape compiler and every evaluator.
//
// Numeric semantics (documented in docs/scene-language.md, "Defined results"):
//   a / 0        = 0
//   sqrt(x < 0)  = 0
//   log(x <= 0)  = log(FLT_MIN)  (about -87.34)
//   asin/acos    clamp their argument to [-1, 1]
//   mod(a, 0)    = 0;  mod(a, b) = a - b*floor(a/b)
//   pow(x < 0, y non-integer) = 0;  pow(0, y < 0) = 0 (x^-n = 1/x^n, division rule)
//   booleans are 0 or 1; select(c, a, b) takes a where c != 0
//   noise(x, y, z): Perlin's improved noise (field/noise.h); non-finite coordinates count as 0
//   var k: an extra input of the tape (a tuple transfer function's O, R, G, B, L), set by
//          the caller (BatchEvaluator::evalWithVars); 0 in the scalar reference without values
//   sample(x, y, z): a discrete dataset (field/dataset.h) reconstructed at the point;
//                    non-finite coordinates give the dataset's outside value
// Any NaN that still arises inside a tape (inf*0, inf-inf) is replaced by 0 at the
// tape's output, and infinities by +-FLT_MAX; evaluators count those replacements.
#pragma once
#include <cstdint>

namespace field {

// X-macro of every op: name, arity, commutative. The tape's TOp enum starts with the
// same list, so static_cast<TOp>(op) is valid for every Op.
#define FIELD_OPS(OP)                                                                  \
  OP(Const, 0, false) OP(X, 0, false) OP(Y, 0, false) OP(Z, 0, false) OP(Var, 0, false)   \
  OP(Neg, 1, false) OP(Abs, 1, false) OP(Square, 1, false) OP(Sqrt, 1, false)             \
  OP(Exp, 1, false) OP(Log, 1, false) OP(Sin, 1, false) OP(Cos, 1, false)                 \
  OP(Tan, 1, false) OP(Asin, 1, false) OP(Acos, 1, false) OP(Atan, 1, false)              \
  OP(Floor, 1, false) OP(Ceil, 1, false) OP(Not, 1, false) OP(Wyvill, 1, false)           \
  OP(Isoband, 1, false) OP(PowI, 1, false)                                              \
  OP(Add, 2, true) OP(Sub, 2, false) OP(Mul, 2, true) OP(Div, 2, false) OP(Pow, 2, false)  \
  OP(Min, 2, true) OP(Max, 2, true) OP(Atan2, 2, false) OP(Mod, 2, false)                 \
  OP(Lt, 2, false) OP(Le, 2, false) OP(Gt, 2, false) OP(Ge, 2, false) OP(Eq, 2, true)      \
  OP(Ne, 2, true) OP(And, 2, true) OP(Or, 2, true)                                       \
  OP(Select, 3, false) OP(Smoothstep, 3, false) OP(MulAdd, 3, false)                  \
  OP(Noise, 3, false) OP(Sample, 3, false)

enum class Op : uint8_t {
#define FIELD_OP_ENUM(name, arity, comm) name,
  FIELD_OPS(FIELD_OP_ENUM)
#undef FIELD_OP_ENUM
  Count
};

struct OpInfo {
  const char* name;
  int arity;         // number of node operands
  bool commutative;  // for canonical ordering in the DAG
};

const OpInfo& opInfo(Op op);
// Inline: the evaluators ask it per instruction.
inline constexpr int8_t kOpArity[] = {
#define FIELD_OP_ARITY(name, arity, comm) arity,
    FIELD_OPS(FIELD_OP_ARITY)
#undef FIELD_OP_ARITY
};
inline int arity(Op op) { return kOpArity[static_cast<int>(op)]; }
inline const char* opName(Op op) { return opInfo(op).name; }

// Wyvill's soft-object kernel as the paper writes it, made even in r:
//   C(r) = (-4 r^6 + 17 r^4 - 22 r^2 + 9) / 9  for |r| < 1, else 0.
// Monotone decreasing in |r| on [0, 1], C(0) = 1, C(1) = 0.
template <class T> inline T wyvillKernel(T r) {
  T r2 = r * r;
  if (!(r2 < T(1))) return T(0);
  return ((((T(-4) * r2) + T(17)) * r2 - T(22)) * r2 + T(9)) / T(9);
}
template <class T> inline T wyvillDerivative(T r) {
  T r2 = r * r;
  if (!(r2 < T(1))) return T(0);
  // d/dr of the polynomial: (-24 r^5 + 68 r^3 - 44 r) / 9
  return ((T(-24) * r2 + T(68)) * r2 - T(44)) * r / T(9);
}

}  // namespace field
