#include "field/batch_eval.h"
#include "field/noise.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace field {

namespace {

inline float safeDiv(float a, float b) { return b == 0.f ? 0.f : a / b; }
inline float floorf_(float v) { return std::floor(v); }

// pow with the documented rules: x < 0 with a non-integer exponent gives 0.
inline float safePow(float a, float b) {
  if (a < 0.f && std::floor(b) != b) return 0.f;
  if (a == 0.f && b < 0.f) return 0.f;
  return std::pow(a, b);
}

inline float powi(float a, int e) {
  bool inv = e < 0;
  unsigned n = static_cast<unsigned>(inv ? -e : e);
  float r = 1.f, base = a;
  while (n) {
    if (n & 1u) r *= base;
    base *= base;
    n >>= 1;
  }
  return inv ? safeDiv(1.f, r) : r;
}

}  // namespace

size_t sanitize(float* v, size_t n) {
  size_t bad = 0;
  for (size_t i = 0; i < n; ++i) bad += !std::isfinite(v[i]);
  if (!bad) return 0;
  for (size_t i = 0; i < n; ++i) {
    if (std::isnan(v[i])) v[i] = 0.f;
    else if (v[i] == INFINITY) v[i] = FLT_MAX;
    else if (v[i] == -INFINITY) v[i] = -FLT_MAX;
  }
  return bad;
}

BatchEvaluator::BatchEvaluator(const Tape& tape) : tape_(&tape) { bind(tape); }

void BatchEvaluator::bind(const Tape& tape) {
  tape_ = &tape;
  // (The pointers are reset even when the file is big enough: evalBlock points the
  // registers of a tape's vars at the caller's arrays.)
  if (tape.numRegisters() > regs_.size()) {
    storage_.assign(size_t(tape.numRegisters()) * kLanes + 16, 0.f);
    regs_.assign(tape.numRegisters(), nullptr);
  }
  // 64-byte align the register file.
  float* base = storage_.data();
  auto addr = reinterpret_cast<uintptr_t>(base);
  base += ((64 - addr % 64) % 64) / sizeof(float);
  // (Only this tape's registers: the file may be sized for a far longer tape, a whole
  // program whose regions are bound one after another.)
  for (size_t r = 3; r < tape.numRegisters(); ++r) regs_[r] = base + r * kLanes;
}

size_t BatchEvaluator::eval(const float* x, const float* y, const float* z, float* out,
                            size_t n) {
  if (tape_->numVars() > 0)
    throw std::logic_error("BatchEvaluator::eval: the tape has extra inputs (use evalWithVars)");
  return evalWithVars(x, y, z, nullptr, out, n);
}

size_t BatchEvaluator::evalWithVars(const float* x, const float* y, const float* z,
                                    const float* const* vars, float* out, size_t n) {
  size_t bad = 0;
  for (size_t i = 0; i < n; i += kLanes) {
    size_t m = n - i < kLanes ? n - i : kLanes;
    bad += evalBlock(x + i, y + i, z + i, vars, i, out + i, m);
  }
  return bad;
}

#define FV_LOOP(expr)                      \
  for (size_t i = 0; i < n; ++i) o[i] = (expr); \
  break

namespace {

// The interpreter loop. Compiled twice and chosen at load time (GCC function
// multi-versioning): for AVX2 CPUs (8 lanes) and for the baseline x86-64 (SSE2, 4
// lanes), so a portable build still runs the wide kernels where it can.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(FIELDVOL_NO_MULTIVERSION)
__attribute__((target_clones("avx512f", "avx2", "default")))
#endif
void runTape(const Tape& t, float** R, size_t n) {
  for (const TapeInstr& in : t.instrs()) {
    float* __restrict o = R[in.out];
    const float* __restrict a = R[in.a];
    const float* __restrict b = R[in.b];
    const float* __restrict c = R[in.c];
    const float k = in.k, k2 = in.k2;
    // The tape never makes an output register alias an operand register.
    switch (in.op) {
      case TOp::Neg: FV_LOOP(-a[i]);
      case TOp::Abs: FV_LOOP(std::fabs(a[i]));
      case TOp::Square: FV_LOOP(a[i] * a[i]);
      case TOp::Sqrt: FV_LOOP(std::sqrt(a[i] > 0.f ? a[i] : 0.f));
      case TOp::Exp: FV_LOOP(std::exp(a[i]));
      case TOp::Log: FV_LOOP(std::log(a[i] > FLT_MIN ? a[i] : FLT_MIN));
      case TOp::Sin: FV_LOOP(std::sin(a[i]));
      case TOp::Cos: FV_LOOP(std::cos(a[i]));
      case TOp::Tan: FV_LOOP(std::tan(a[i]));
      case TOp::Asin: FV_LOOP(std::asin(a[i] < -1.f ? -1.f : (a[i] > 1.f ? 1.f : a[i])));
      case TOp::Acos: FV_LOOP(std::acos(a[i] < -1.f ? -1.f : (a[i] > 1.f ? 1.f : a[i])));
      case TOp::Atan: FV_LOOP(std::atan(a[i]));
      case TOp::Floor: FV_LOOP(floorf_(a[i]));
      case TOp::Ceil: FV_LOOP(std::ceil(a[i]));
      case TOp::Not: FV_LOOP(a[i] == 0.f ? 1.f : 0.f);
      case TOp::Wyvill:
        for (size_t i = 0; i < n; ++i) {  // branch-free so it vectorises
          float r2 = a[i] * a[i];
          float v = ((((-4.f * r2) + 17.f) * r2 - 22.f) * r2 + 9.f) * (1.f / 9.f);
          o[i] = r2 < 1.f ? v : 0.f;
        }
        break;
      case TOp::Isoband: {
        const std::vector<float>& lv = t.levelSets()[in.aux];
        for (size_t i = 0; i < n; ++i) o[i] = 0.f;
        for (float l : lv)  // levels outside, lanes inside: vectorises
          for (size_t i = 0; i < n; ++i) o[i] = std::fabs(a[i] - l) <= k ? 1.f : o[i];
        break;
      }
      case TOp::PowI: {
        int e = static_cast<int>(k);
        if (e == 3) { FV_LOOP(a[i] * a[i] * a[i]); }
        if (e == 4) { for (size_t i = 0; i < n; ++i) { float s = a[i] * a[i]; o[i] = s * s; } break; }
        FV_LOOP(powi(a[i], e));
      }
      case TOp::Add: FV_LOOP(a[i] + b[i]);
      case TOp::Sub: FV_LOOP(a[i] - b[i]);
      case TOp::Mul: FV_LOOP(a[i] * b[i]);
      case TOp::Div:
        for (size_t i = 0; i < n; ++i) {
          float av = a[i], bv = b[i];
          float q = av / (bv == 0.f ? 1.f : bv);
          o[i] = bv == 0.f ? 0.f : q;
        }
        break;
      case TOp::Pow: FV_LOOP(safePow(a[i], b[i]));
      case TOp::Min: FV_LOOP(a[i] < b[i] ? a[i] : b[i]);
      case TOp::Max: FV_LOOP(a[i] > b[i] ? a[i] : b[i]);
      case TOp::Atan2: FV_LOOP(std::atan2(a[i], b[i]));
      case TOp::Mod:
        for (size_t i = 0; i < n; ++i) {
          float av = a[i], bv = b[i], d = bv == 0.f ? 1.f : bv;
          float m = av - d * floorf_(av / d);
          o[i] = bv == 0.f ? 0.f : m;
        }
        break;
      case TOp::Lt: FV_LOOP(a[i] < b[i] ? 1.f : 0.f);
      case TOp::Le: FV_LOOP(a[i] <= b[i] ? 1.f : 0.f);
      case TOp::Gt: FV_LOOP(a[i] > b[i] ? 1.f : 0.f);
      case TOp::Ge: FV_LOOP(a[i] >= b[i] ? 1.f : 0.f);
      case TOp::Eq: FV_LOOP(a[i] == b[i] ? 1.f : 0.f);
      case TOp::Ne: FV_LOOP(a[i] != b[i] ? 1.f : 0.f);
      case TOp::And: FV_LOOP(((a[i] != 0.f) & (b[i] != 0.f)) ? 1.f : 0.f);
      case TOp::Or: FV_LOOP(((a[i] != 0.f) | (b[i] != 0.f)) ? 1.f : 0.f);
      case TOp::Select:
        for (size_t i = 0; i < n; ++i) {
          float bv = b[i], cv = c[i];
          o[i] = a[i] != 0.f ? bv : cv;
        }
        break;
      case TOp::Smoothstep:
        for (size_t i = 0; i < n; ++i) {
          float w = b[i] - a[i];
          float tt = w == 0.f ? (c[i] < a[i] ? 0.f : 1.f) : (c[i] - a[i]) / w;
          tt = tt < 0.f ? 0.f : (tt > 1.f ? 1.f : tt);
          o[i] = tt * tt * (3.f - 2.f * tt);
        }
        break;
      case TOp::MulAdd: FV_LOOP(a[i] * b[i] + c[i]);
      case TOp::Noise: FV_LOOP(perlinNoise(a[i], b[i], c[i]));  // table lookups: per lane
      case TOp::Sample: t.datasets()[in.aux]->sample(a, b, c, o, n); break;
      case TOp::AddC: FV_LOOP(a[i] + k);
      case TOp::MulC: FV_LOOP(a[i] * k);
      case TOp::SubCX: FV_LOOP(k - a[i]);
      case TOp::DivXC: FV_LOOP(a[i] / k);
      case TOp::DivCX:
        for (size_t i = 0; i < n; ++i) {
          float av = a[i];
          float q = k / (av == 0.f ? 1.f : av);
          o[i] = av == 0.f ? 0.f : q;
        }
        break;
      case TOp::MinC: FV_LOOP(a[i] < k ? a[i] : k);
      case TOp::MaxC: FV_LOOP(a[i] > k ? a[i] : k);
      case TOp::LtC: FV_LOOP(a[i] < k ? 1.f : 0.f);
      case TOp::LeC: FV_LOOP(a[i] <= k ? 1.f : 0.f);
      case TOp::GtC: FV_LOOP(a[i] > k ? 1.f : 0.f);
      case TOp::GeC: FV_LOOP(a[i] >= k ? 1.f : 0.f);
      case TOp::MulAddC: FV_LOOP(a[i] * k + k2);
      case TOp::SqDiffC:
        for (size_t i = 0; i < n; ++i) { float d = a[i] + k; o[i] = d * d; }
        break;
      case TOp::SqAdd: FV_LOOP(a[i] * a[i] + b[i]);
      case TOp::SqDiffAdd:
        for (size_t i = 0; i < n; ++i) { float d = a[i] + k; o[i] = d * d + b[i]; }
        break;
      case TOp::AbsC: FV_LOOP(std::fabs(a[i] + k));
      case TOp::Fill: FV_LOOP(k);
      case TOp::Const: case TOp::X: case TOp::Y: case TOp::Z: case TOp::Var:
        break;  // never emitted
    }
  }
}

}  // namespace

size_t BatchEvaluator::evalBlock(const float* x, const float* y, const float* z,
                                 const float* const* vars, size_t offset, float* out,
                                 size_t n) {
  const Tape& t = *tape_;
  if (t.isConstant()) {
    for (size_t i = 0; i < n; ++i) out[i] = t.constantValue();
    return sanitize(out, n);
  }
  float** R = regs_.data();
  R[0] = const_cast<float*>(x);
  R[1] = const_cast<float*>(y);
  R[2] = const_cast<float*>(z);
  for (uint16_t k = 0; k < t.numVars(); ++k) R[3 + k] = const_cast<float*>(vars[k] + offset);
  size_t run = n;
  if (n % kPad != 0) {
    // The inputs copied and padded with their last point (n <= kLanes here).
    run = (n + kPad - 1) / kPad * kPad;
    const size_t inputs = 3 + t.numVars();
    if (padded_.size() < inputs * kLanes) padded_.assign(inputs * kLanes, 0.f);
    for (size_t r = 0; r < inputs; ++r) {
      float* p = padded_.data() + r * kLanes;
      std::memcpy(p, R[r], n * sizeof(float));
      std::fill(p + n, p + run, R[r][n - 1]);
      R[r] = p;
    }
  }
  runTape(t, R, run);
  std::memcpy(out, R[t.outputRegister()], n * sizeof(float));
  return sanitize(out, n);
}

#undef FV_LOOP

}  // namespace field
