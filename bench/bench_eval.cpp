// Batch evaluation in ns per point: the tape interpreter against hand-written C++ of the
// same function, in the same binary, on the same SoA blocks of 256 points.
//   (1) a sphere, (2) a CVG union of three primitives, (3) the Figure 1(a) field F.
#include "field/batch_eval.h"
#include "field/cvg.h"
#include "field/dag.h"
#include "field/program.h"
#include "field/tape.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

using namespace field;

namespace {

constexpr size_t kPoints = 1 << 16;

struct Pts {
  std::vector<float> x, y, z, out;
  Pts() : x(kPoints), y(kPoints), z(kPoints), out(kPoints) {
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(-1, 1);
    for (size_t i = 0; i < kPoints; ++i) {
      x[i] = u(rng);
      y[i] = u(rng);
      z[i] = u(rng);
    }
  }
};
Pts& pts() {
  static Pts p;
  return p;
}

NodeId len3(Dag& d, NodeId a, NodeId b, NodeId c) {
  return d.make(Op::Sqrt, d.add(d.add(d.make(Op::Square, a), d.make(Op::Square, b)),
                                d.make(Op::Square, c)));
}
NodeId sphere(Dag& d, double cx, double r) {
  NodeId l = len3(d, d.sub(d.x(), d.constant(cx)), d.y(), d.z());
  return d.max(d.constant(0), d.sub(d.constant(1), d.mul(d.constant(1 / r), l)));
}
NodeId box(Dag& d, double cx, double s) {
  NodeId ax = d.make(Op::Abs, d.sub(d.x(), d.constant(cx)));
  NodeId m = d.max(ax, d.max(d.make(Op::Abs, d.y()), d.make(Op::Abs, d.z())));
  return d.max(d.constant(0), d.sub(d.constant(1), d.mul(d.constant(1 / s), m)));
}
NodeId cylinder(Dag& d, double cz, double r, double h) {
  NodeId dz = d.sub(d.z(), d.constant(cz));
  NodeId rad = d.make(Op::Sqrt, d.add(d.make(Op::Square, d.x()), d.make(Op::Square, dz)));
  NodeId m = d.max(d.mul(d.constant(1 / r), rad), d.mul(d.constant(1 / h), d.make(Op::Abs, d.y())));
  return d.max(d.constant(0), d.sub(d.constant(1), m));
}
SpatialObject obj(NodeId o) {
  SpatialObject s;
  s.opacity = o;
  return s;
}
// F(p) = C(1 - F1) + C(1 - F2), Fi = 1 - 2|p - (+-a, 0, 0)|, a = 0.25
NodeId figure1aF(Dag& d) {
  const double a = 0.25;
  NodeId F1 = d.sub(d.constant(1), d.mul(d.constant(2), len3(d, d.add(d.x(), d.constant(a)), d.y(), d.z())));
  NodeId F2 = d.sub(d.constant(1), d.mul(d.constant(2), len3(d, d.sub(d.x(), d.constant(a)), d.y(), d.z())));
  return d.add(d.make(Op::Wyvill, d.sub(d.constant(1), F1)),
               d.make(Op::Wyvill, d.sub(d.constant(1), F2)));
}

void runTape(benchmark::State& state, const Dag& d, NodeId root) {
  Program prog = Program::compile(d, root);
  Tape tape = Tape::compile(prog);
  BatchEvaluator be(tape);
  Pts& p = pts();
  for (auto _ : state) {
    for (size_t i = 0; i < kPoints; i += BatchEvaluator::kLanes)
      be.eval(&p.x[i], &p.y[i], &p.z[i], &p.out[i], BatchEvaluator::kLanes);
    benchmark::DoNotOptimize(p.out.data());
    benchmark::ClobberMemory();
  }
  state.counters["ns/pt"] = benchmark::Counter(
      double(state.iterations()) * kPoints, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["tape_len"] = static_cast<double>(tape.instrs().size());
  state.counters["regs"] = static_cast<double>(tape.numRegisters());
}

template <class F>
void runNative(benchmark::State& state, F f) {
  Pts& p = pts();
  for (auto _ : state) {
    for (size_t i0 = 0; i0 < kPoints; i0 += BatchEvaluator::kLanes) {
      const float* __restrict x = &p.x[i0];
      const float* __restrict y = &p.y[i0];
      const float* __restrict z = &p.z[i0];
      float* __restrict o = &p.out[i0];
      for (size_t i = 0; i < BatchEvaluator::kLanes; ++i) o[i] = f(x[i], y[i], z[i]);
    }
    benchmark::DoNotOptimize(p.out.data());
    benchmark::ClobberMemory();
  }
  state.counters["ns/pt"] = benchmark::Counter(
      double(state.iterations()) * kPoints, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

inline float nSphere(float x, float y, float z, float cx, float invr) {
  float dx = x - cx;
  return std::max(0.f, 1.f - invr * std::sqrt(dx * dx + y * y + z * z));
}
inline float nBox(float x, float y, float z, float cx, float invs) {
  float m = std::max(std::fabs(x - cx), std::max(std::fabs(y), std::fabs(z)));
  return std::max(0.f, 1.f - invs * m);
}
inline float nCyl(float x, float y, float z, float cz, float invr, float invh) {
  float dz = z - cz;
  float m = std::max(invr * std::sqrt(x * x + dz * dz), invh * std::fabs(y));
  return std::max(0.f, 1.f - m);
}
inline float nWyvill(float r) {
  float r2 = r * r;
  if (!(r2 < 1.f)) return 0.f;
  return ((((-4.f * r2) + 17.f) * r2 - 22.f) * r2 + 9.f) / 9.f;
}

void BM_Sphere_Tape(benchmark::State& s) {
  Dag d;
  runTape(s, d, sphere(d, 0.1, 0.8));
}
void BM_Sphere_Native(benchmark::State& s) {
  runNative(s, [](float x, float y, float z) { return nSphere(x, y, z, 0.1f, 1.f / 0.8f); });
}
void BM_Cvg3_Tape(benchmark::State& s) {
  Dag d;
  SpatialObject u = cvgCombine(d, CvgOp::Union, obj(sphere(d, -0.4, 0.5)), obj(box(d, 0.4, 0.4)));
  u = cvgCombine(d, CvgOp::Union, u, obj(cylinder(d, 0.3, 0.3, 0.8)));
  runTape(s, d, u.opacity);
}
void BM_Cvg3_Native(benchmark::State& s) {
  runNative(s, [](float x, float y, float z) {
    float a = nSphere(x, y, z, -0.4f, 1.f / 0.5f), b = nBox(x, y, z, 0.4f, 1.f / 0.4f),
          c = nCyl(x, y, z, 0.3f, 1.f / 0.3f, 1.f / 0.8f);
    return std::max(std::max(a, b), c);
  });
}
void BM_Fig1aF_Tape(benchmark::State& s) {
  Dag d;
  runTape(s, d, figure1aF(d));
}
void BM_Fig1aF_Native(benchmark::State& s) {
  runNative(s, [](float x, float y, float z) {
    const float a = 0.25f;
    float l1 = std::sqrt((x + a) * (x + a) + y * y + z * z);
    float l2 = std::sqrt((x - a) * (x - a) + y * y + z * z);
    float F1 = 1.f - 2.f * l1, F2 = 1.f - 2.f * l2;
    return nWyvill(1.f - F1) + nWyvill(1.f - F2);
  });
}

}  // namespace

BENCHMARK(BM_Sphere_Tape);
BENCHMARK(BM_Sphere_Native);
BENCHMARK(BM_Cvg3_Tape);
BENCHMARK(BM_Cvg3_Native);
BENCHMARK(BM_Fig1aF_Tape);
BENCHMARK(BM_Fig1aF_Native);
BENCHMARK_MAIN();
