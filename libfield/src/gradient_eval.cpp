#include "field/gradient_eval.h"

#include "field/batch_eval.h"
#include "field/noise.h"

#include <cfloat>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace field {

GradientEvaluator::GradientEvaluator(const Tape& tape) : tape_(&tape) { bind(tape); }

void GradientEvaluator::bind(const Tape& tape) {
  if (tape.numVars() > 0)
    throw std::logic_error("GradientEvaluator: tapes with extra inputs (Op::Var) are not supported");
  tape_ = &tape;
  const size_t need = size_t(tape.numRegisters()) * 4 * kLanes;
  if (storage_.size() < need) storage_.assign(need, 0.f);
}

size_t GradientEvaluator::eval(const float* x, const float* y, const float* z, float* value,
                               float* dx, float* dy, float* dz, size_t n) {
  size_t bad = 0;
  for (size_t i = 0; i < n; i += kLanes) {
    size_t m = n - i < kLanes ? n - i : kLanes;
    bad += evalBlock(x + i, y + i, z + i, value + i, dx + i, dy + i, dz + i, m);
  }
  return bad;
}

namespace {

// Register r: value at V(r), derivative d (0..2) at D(r, d).
struct Regs {
  float* base;
  float* V(size_t r) const { return base + r * 4 * GradientEvaluator::kLanes; }
  float* D(size_t r, int d) const {
    return base + (r * 4 + 1 + d) * GradientEvaluator::kLanes;
  }
};

}  // namespace

// For ops whose derivative is f'(a) * da: compute value v and factor s.
#define FV_CHAIN1(VALUE, SLOPE)                                           \
  for (size_t i = 0; i < n; ++i) {                                        \
    float av = a[i];                                                      \
    (void)av;                                                             \
    float v = (VALUE);                                                    \
    float s = (SLOPE);                                                    \
    o[i] = v;                                                             \
    for (int d = 0; d < 3; ++d) od[d][i] = s * ad[d][i];                  \
  }                                                                       \
  break

// For ops whose derivative is sa * da + sb * db.
#define FV_CHAIN2(VALUE, SA, SB)                                          \
  for (size_t i = 0; i < n; ++i) {                                        \
    float av = a[i], bv = b[i];                                           \
    float v = (VALUE);                                                    \
    float sa = (SA), sb = (SB);                                           \
    o[i] = v;                                                             \
    for (int d = 0; d < 3; ++d) od[d][i] = sa * ad[d][i] + sb * bd[d][i]; \
  }                                                                       \
  break

size_t GradientEvaluator::evalBlock(const float* x, const float* y, const float* z,
                                    float* value, float* gx, float* gy, float* gz,
                                    size_t n) {
  const Tape& t = *tape_;
  if (t.isConstant()) {
    for (size_t i = 0; i < n; ++i) {
      value[i] = t.constantValue();
      gx[i] = gy[i] = gz[i] = 0.f;
    }
    return sanitize(value, n);
  }
  Regs R{storage_.data()};
  // Inputs: copy coordinates and seed unit derivatives.
  const float* in[3] = {x, y, z};
  for (int r = 0; r < 3; ++r) {
    std::memcpy(R.V(r), in[r], n * sizeof(float));
    for (int d = 0; d < 3; ++d) {
      float s = d == r ? 1.f : 0.f;
      float* p = R.D(r, d);
      for (size_t i = 0; i < n; ++i) p[i] = s;
    }
  }
  for (const TapeInstr& ti : t.instrs()) {
    float* o = R.V(ti.out);
    float* od[3] = {R.D(ti.out, 0), R.D(ti.out, 1), R.D(ti.out, 2)};
    const float* a = R.V(ti.a);
    const float* b = R.V(ti.b);
    const float* c = R.V(ti.c);
    const float* ad[3] = {R.D(ti.a, 0), R.D(ti.a, 1), R.D(ti.a, 2)};
    const float* bd[3] = {R.D(ti.b, 0), R.D(ti.b, 1), R.D(ti.b, 2)};
    const float* cd[3] = {R.D(ti.c, 0), R.D(ti.c, 1), R.D(ti.c, 2)};
    const float k = ti.k, k2 = ti.k2;
    switch (ti.op) {
      case TOp::Neg: FV_CHAIN1(-av, -1.f);
      case TOp::Abs: FV_CHAIN1(std::fabs(av), av > 0 ? 1.f : (av < 0 ? -1.f : 0.f));
      case TOp::Square: FV_CHAIN1(av * av, 2.f * av);
      case TOp::Sqrt: FV_CHAIN1(av > 0 ? std::sqrt(av) : 0.f, av > 0 ? 0.5f / std::sqrt(av) : 0.f);
      case TOp::Exp: FV_CHAIN1(std::exp(av), v);
      case TOp::Log:
        FV_CHAIN1(std::log(av > FLT_MIN ? av : FLT_MIN), av > FLT_MIN ? 1.f / av : 0.f);
      case TOp::Sin: FV_CHAIN1(std::sin(av), std::cos(av));
      case TOp::Cos: FV_CHAIN1(std::cos(av), -std::sin(av));
      case TOp::Tan: FV_CHAIN1(std::tan(av), 1.f + v * v);
      case TOp::Asin:
        FV_CHAIN1(std::asin(av < -1.f ? -1.f : (av > 1.f ? 1.f : av)),
                  std::fabs(av) < 1.f ? 1.f / std::sqrt(1.f - av * av) : 0.f);
      case TOp::Acos:
        FV_CHAIN1(std::acos(av < -1.f ? -1.f : (av > 1.f ? 1.f : av)),
                  std::fabs(av) < 1.f ? -1.f / std::sqrt(1.f - av * av) : 0.f);
      case TOp::Atan: FV_CHAIN1(std::atan(av), 1.f / (1.f + av * av));
      case TOp::Floor: FV_CHAIN1(std::floor(av), 0.f);
      case TOp::Ceil: FV_CHAIN1(std::ceil(av), 0.f);
      case TOp::Not: FV_CHAIN1(av == 0.f ? 1.f : 0.f, 0.f);
      case TOp::Wyvill: FV_CHAIN1(wyvillKernel(av), wyvillDerivative(av));
      case TOp::Isoband: {
        const std::vector<float>& lv = t.levelSets()[ti.aux];
        for (size_t i = 0; i < n; ++i) {
          float r = 0.f;
          for (float l : lv) r = std::fabs(a[i] - l) <= k ? 1.f : r;
          o[i] = r;
          od[0][i] = od[1][i] = od[2][i] = 0.f;
        }
        break;
      }
      case TOp::PowI: {
        int e = static_cast<int>(k);
        FV_CHAIN1((e < 0 && av == 0.f) ? 0.f : std::pow(av, float(e)),
                  (e == 0 || (e < 0 && av == 0.f)) ? 0.f : float(e) * std::pow(av, float(e - 1)));
      }
      case TOp::Add: FV_CHAIN2(av + bv, 1.f, 1.f);
      case TOp::Sub: FV_CHAIN2(av - bv, 1.f, -1.f);
      case TOp::Mul: FV_CHAIN2(av * bv, bv, av);
      case TOp::Div:
        FV_CHAIN2(bv == 0.f ? 0.f : av / bv, bv == 0.f ? 0.f : 1.f / bv,
                  bv == 0.f ? 0.f : -av / (bv * bv));
      case TOp::Pow: {
        for (size_t i = 0; i < n; ++i) {
          float av = a[i], bv = b[i];
          bool bad = (av < 0.f && std::floor(bv) != bv) || (av == 0.f && bv < 0.f);
          float v = bad ? 0.f : std::pow(av, bv);
          float sa = bad || (av == 0.f && bv < 1.f) ? 0.f : bv * std::pow(av, bv - 1.f);
          float sb = av > 0.f ? std::log(av) * v : 0.f;
          o[i] = v;
          for (int d = 0; d < 3; ++d) od[d][i] = sa * ad[d][i] + sb * bd[d][i];
        }
        break;
      }
      case TOp::Min: FV_CHAIN2(av < bv ? av : bv, av < bv ? 1.f : 0.f, av < bv ? 0.f : 1.f);
      case TOp::Max: FV_CHAIN2(av > bv ? av : bv, av > bv ? 1.f : 0.f, av > bv ? 0.f : 1.f);
      case TOp::Atan2: {
        for (size_t i = 0; i < n; ++i) {
          float yv = a[i], xv = b[i], r2 = xv * xv + yv * yv;
          o[i] = std::atan2(yv, xv);
          float sy = r2 > 0 ? xv / r2 : 0.f, sx = r2 > 0 ? -yv / r2 : 0.f;
          for (int d = 0; d < 3; ++d) od[d][i] = sy * ad[d][i] + sx * bd[d][i];
        }
        break;
      }
      case TOp::Mod:
        FV_CHAIN2(bv == 0.f ? 0.f : av - bv * std::floor(av / bv), bv == 0.f ? 0.f : 1.f,
                  bv == 0.f ? 0.f : -std::floor(av / bv));
      case TOp::Lt: FV_CHAIN2(av < bv ? 1.f : 0.f, 0.f, 0.f);
      case TOp::Le: FV_CHAIN2(av <= bv ? 1.f : 0.f, 0.f, 0.f);
      case TOp::Gt: FV_CHAIN2(av > bv ? 1.f : 0.f, 0.f, 0.f);
      case TOp::Ge: FV_CHAIN2(av >= bv ? 1.f : 0.f, 0.f, 0.f);
      case TOp::Eq: FV_CHAIN2(av == bv ? 1.f : 0.f, 0.f, 0.f);
      case TOp::Ne: FV_CHAIN2(av != bv ? 1.f : 0.f, 0.f, 0.f);
      case TOp::And: FV_CHAIN2((av != 0.f && bv != 0.f) ? 1.f : 0.f, 0.f, 0.f);
      case TOp::Or: FV_CHAIN2((av != 0.f || bv != 0.f) ? 1.f : 0.f, 0.f, 0.f);
      case TOp::Select:
        for (size_t i = 0; i < n; ++i) {
          bool tk = a[i] != 0.f;
          o[i] = tk ? b[i] : c[i];
          for (int d = 0; d < 3; ++d) od[d][i] = tk ? bd[d][i] : cd[d][i];
        }
        break;
      case TOp::Smoothstep:
        for (size_t i = 0; i < n; ++i) {
          float e0 = a[i], w = b[i] - a[i], v = c[i];
          float tt = w == 0.f ? (v < e0 ? 0.f : 1.f) : (v - e0) / w;
          bool inside = w != 0.f && tt > 0.f && tt < 1.f;
          tt = tt < 0.f ? 0.f : (tt > 1.f ? 1.f : tt);
          o[i] = tt * tt * (3.f - 2.f * tt);
          float ds = inside ? 6.f * tt * (1.f - tt) : 0.f;
          for (int d = 0; d < 3; ++d) {
            float dt = inside ? ((cd[d][i] - ad[d][i]) * w - (v - e0) * (bd[d][i] - ad[d][i])) /
                                    (w * w)
                              : 0.f;
            od[d][i] = ds * dt;
          }
        }
        break;
      case TOp::MulAdd:
        for (size_t i = 0; i < n; ++i) {
          o[i] = a[i] * b[i] + c[i];
          for (int d = 0; d < 3; ++d) od[d][i] = b[i] * ad[d][i] + a[i] * bd[d][i] + cd[d][i];
        }
        break;
      case TOp::Noise:
        for (size_t i = 0; i < n; ++i) {
          float g[3];
          o[i] = perlinNoise(a[i], b[i], c[i], g);
          for (int d = 0; d < 3; ++d)
            od[d][i] = g[0] * ad[d][i] + g[1] * bd[d][i] + g[2] * cd[d][i];
        }
        break;
      case TOp::Sample: {
        const Dataset& ds = *t.datasets()[ti.aux];
        for (size_t i = 0; i < n; ++i) {
          double g[3];
          o[i] = static_cast<float>(ds.sample(a[i], b[i], c[i], g));
          for (int d = 0; d < 3; ++d)
            od[d][i] = float(g[0]) * ad[d][i] + float(g[1]) * bd[d][i] + float(g[2]) * cd[d][i];
        }
        break;
      }
      case TOp::AddC: FV_CHAIN1(av + k, 1.f);
      case TOp::MulC: FV_CHAIN1(av * k, k);
      case TOp::SubCX: FV_CHAIN1(k - av, -1.f);
      case TOp::DivXC: FV_CHAIN1(av / k, 1.f / k);
      case TOp::DivCX: FV_CHAIN1(av == 0.f ? 0.f : k / av, av == 0.f ? 0.f : -k / (av * av));
      case TOp::MinC: FV_CHAIN1(av < k ? av : k, av < k ? 1.f : 0.f);
      case TOp::MaxC: FV_CHAIN1(av > k ? av : k, av > k ? 1.f : 0.f);
      case TOp::LtC: FV_CHAIN1(av < k ? 1.f : 0.f, 0.f);
      case TOp::LeC: FV_CHAIN1(av <= k ? 1.f : 0.f, 0.f);
      case TOp::GtC: FV_CHAIN1(av > k ? 1.f : 0.f, 0.f);
      case TOp::GeC: FV_CHAIN1(av >= k ? 1.f : 0.f, 0.f);
      case TOp::MulAddC: FV_CHAIN1(av * k + k2, k);
      case TOp::SqDiffC: FV_CHAIN1((av + k) * (av + k), 2.f * (av + k));
      case TOp::SqAdd: FV_CHAIN2(av * av + bv, 2.f * av, 1.f);
      case TOp::SqDiffAdd: FV_CHAIN2((av + k) * (av + k) + bv, 2.f * (av + k), 1.f);
      case TOp::AbsC:
        FV_CHAIN1(std::fabs(av + k), av + k > 0 ? 1.f : (av + k < 0 ? -1.f : 0.f));
      case TOp::Fill:
        for (size_t i = 0; i < n; ++i) {
          o[i] = k;
          od[0][i] = od[1][i] = od[2][i] = 0.f;
        }
        break;
      case TOp::Const: case TOp::X: case TOp::Y: case TOp::Z: case TOp::Var:
        break;
    }
  }
  uint16_t r = t.outputRegister();
  std::memcpy(value, R.V(r), n * sizeof(float));
  std::memcpy(gx, R.D(r, 0), n * sizeof(float));
  std::memcpy(gy, R.D(r, 1), n * sizeof(float));
  std::memcpy(gz, R.D(r, 2), n * sizeof(float));
  size_t bad = sanitize(value, n);
  sanitize(gx, n);
  sanitize(gy, n);
  sanitize(gz, n);
  return bad;
}

#undef FV_CHAIN1
#undef FV_CHAIN2

}  // namespace field
