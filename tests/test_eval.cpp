// Evaluators against the scalar reference: batch values (the same bits for any batch
// size), interval enclosures (with tape shortening) and forward-mode gradients, on
// hand-picked and random expressions.
#include "field/batch_eval.h"
#include "field/dag.h"
#include "field/dense_volume.h"
#include "field/gradient_eval.h"
#include "field/interval_eval.h"
#include "field/program.h"
#include "field/region_programs.h"
#include "field/tape.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <memory>
#include <random>

using namespace field;

namespace {

// Relative-plus-absolute tolerance for float evaluation against the double reference.
bool close(double a, double b, double tol = 2e-5) {
  return std::fabs(a - b) <= tol * (1.0 + std::fabs(b));
}

struct Points {
  std::vector<float> x, y, z;
  explicit Points(size_t n, uint32_t seed, double lo = -2, double hi = 2) : x(n), y(n), z(n) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(static_cast<float>(lo), static_cast<float>(hi));
    for (size_t i = 0; i < n; ++i) {
      x[i] = u(rng);
      y[i] = u(rng);
      z[i] = u(rng);
    }
  }
};

// Random smooth-ish expression generator over the op set.
class RandomExpr {
 public:
  RandomExpr(Dag& d, uint32_t seed) : d_(d), rng_(seed) {}
  NodeId gen(int depth) {
    std::uniform_int_distribution<int> pick(0, depth <= 0 ? 3 : 27);
    int k = pick(rng_);
    std::uniform_real_distribution<double> cst(-2, 2);
    switch (k) {
      case 0: return d_.x();
      case 1: return d_.y();
      case 2: return d_.z();
      case 3: return d_.constant(std::round(cst(rng_) * 8) / 8);
      case 4: return d_.add(gen(depth - 1), gen(depth - 1));
      case 5: return d_.sub(gen(depth - 1), gen(depth - 1));
      case 6: return d_.mul(gen(depth - 1), gen(depth - 1));
      case 7: return d_.div(gen(depth - 1), d_.add(d_.make(Op::Square, gen(depth - 1)), d_.constant(0.5)));
      case 8: return d_.min(gen(depth - 1), gen(depth - 1));
      case 9: return d_.max(gen(depth - 1), gen(depth - 1));
      case 10: return d_.make(Op::Abs, gen(depth - 1));
      case 11: return d_.make(Op::Square, gen(depth - 1));
      case 12: return d_.make(Op::Sqrt, d_.make(Op::Abs, gen(depth - 1)));
      case 13: return d_.make(Op::Sin, gen(depth - 1));
      case 14: return d_.make(Op::Cos, gen(depth - 1));
      case 15: return d_.make(Op::Exp, d_.mul(d_.constant(0.25), gen(depth - 1)));
      case 16: return d_.make(Op::Log, d_.add(d_.make(Op::Square, gen(depth - 1)), d_.constant(0.1)));
      case 17: return d_.make(Op::Wyvill, gen(depth - 1));
      case 18: return d_.select(d_.make(Op::Lt, gen(depth - 1), gen(depth - 1)), gen(depth - 1), gen(depth - 1));
      case 19: return d_.make(Op::Atan, gen(depth - 1));
      case 20: return d_.make(Op::PowI, gen(depth - 1), kNoNode, kNoNode, 3);
      case 21: return d_.make(Op::Neg, gen(depth - 1));
      case 22: return d_.make(Op::Smoothstep, d_.constant(-0.5), d_.constant(0.5), gen(depth - 1));
      case 23: return d_.make(Op::Tan, d_.mul(d_.constant(0.3), gen(depth - 1)));
      case 24: return d_.make(Op::Atan2, gen(depth - 1), gen(depth - 1));
      case 25: return d_.make(Op::Asin, d_.mul(d_.constant(0.4), gen(depth - 1)));
      case 26: return d_.add(d_.mul(gen(depth - 1), d_.constant(1.5)), d_.constant(0.25));
      default: return d_.make(Op::Square, d_.add(gen(depth - 1), d_.constant(-0.75)));
    }
  }

 private:
  Dag& d_;
  std::mt19937 rng_;
};

NodeId sphereField(Dag& d, double cx, double cy, double cz, double r) {
  NodeId dx = d.sub(d.x(), d.constant(cx)), dy = d.sub(d.y(), d.constant(cy)),
         dz = d.sub(d.z(), d.constant(cz));
  NodeId len = d.make(Op::Sqrt, d.add(d.add(d.make(Op::Square, dx), d.make(Op::Square, dy)),
                                      d.make(Op::Square, dz)));
  return d.sub(d.constant(1), d.mul(d.constant(1.0 / r), len));
}

void expectBatchMatchesReference(const Dag& d, NodeId root, const Points& pts, double tol = 2e-5) {
  Program prog = Program::compile(d, root);
  Tape tape = Tape::compile(prog);
  BatchEvaluator be(tape);
  std::vector<float> out(pts.x.size());
  be.eval(pts.x.data(), pts.y.data(), pts.z.data(), out.data(), out.size());
  for (size_t i = 0; i < out.size(); ++i) {
    double ref = d.evalReference(root, pts.x[i], pts.y[i], pts.z[i]);
    ASSERT_TRUE(close(out[i], ref, tol))
        << "point " << i << " (" << pts.x[i] << "," << pts.y[i] << "," << pts.z[i]
        << "): batch " << out[i] << " reference " << ref << "\n" << tape.dump();
  }
}

}  // namespace

TEST(Dag, HashConsingSharesSubexpressions) {
  Dag d;
  NodeId a = d.add(d.x(), d.constant(1));
  NodeId b = d.add(d.constant(1), d.x());  // commutative: same node
  EXPECT_EQ(a, b);
  size_t before = d.size();
  sphereField(d, 0.25, 0, 0, 0.5);
  size_t once = d.size();
  sphereField(d, 0.25, 0, 0, 0.5);
  EXPECT_EQ(d.size(), once);
  EXPECT_GT(once, before);
}

TEST(Dag, ConstantFoldingAndIdentities) {
  Dag d;
  EXPECT_TRUE(d.isConst(d.add(d.constant(2), d.constant(3)), 5));
  EXPECT_EQ(d.add(d.x(), d.constant(0)), d.x());
  EXPECT_EQ(d.mul(d.x(), d.constant(1)), d.x());
  EXPECT_TRUE(d.isConst(d.mul(d.y(), d.constant(0)), 0));
  EXPECT_EQ(d.min(d.z(), d.z()), d.z());
  EXPECT_EQ(d.select(d.constant(1), d.x(), d.y()), d.x());
  EXPECT_EQ(d.select(d.constant(0), d.x(), d.y()), d.y());
  EXPECT_TRUE(d.isConst(d.div(d.constant(1), d.constant(0)), 0));   // a / 0 = 0
  EXPECT_TRUE(d.isConst(d.make(Op::Sqrt, d.constant(-4)), 0));       // sqrt(<0) = 0
  EXPECT_EQ(d.node(d.pow(d.x(), d.constant(2))).op, Op::Square);
  EXPECT_EQ(d.node(d.pow(d.x(), d.constant(6))).op, Op::PowI);
}

TEST(Tape, RegistersAreReused) {
  Dag d;
  // A long chain of independent terms summed: live values stay few.
  NodeId acc = d.constant(0);
  for (int i = 0; i < 50; ++i)
    acc = d.add(acc, d.make(Op::Sin, d.add(d.x(), d.constant(i * 0.1))));
  Program prog = Program::compile(d, acc);
  Tape tape = Tape::compile(prog);
  EXPECT_LT(tape.numRegisters(), 10) << tape.dump();
  EXPECT_GT(prog.size(), 100u);
}

TEST(Tape, SharedInputTermsFarApartAreComputedAgainNotHeld) {
  // 3000 blobs whose centres' coordinates come from 400 values a side (a particle export
  // at few decimals): CSE shares each x - c and its square between blobs all over the
  // balanced sum. Held in registers, every one would live from its first use to its last.
  Dag d;
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> q(0, 399);
  auto coord = [&] { return d.constant(-1 + 2 * (q(rng) + 0.5) / 400); };
  std::vector<NodeId> terms;
  for (int i = 0; i < 3000; ++i) {
    NodeId dx = d.sub(d.x(), coord()), dy = d.sub(d.y(), coord()), dz = d.sub(d.z(), coord());
    NodeId r = d.make(Op::Sqrt, d.add(d.add(d.make(Op::Square, dx), d.make(Op::Square, dy)),
                                      d.make(Op::Square, dz)));
    terms.push_back(d.make(Op::Wyvill, d.mul(r, d.constant(1 / 0.3))));
  }
  const NodeId one = terms[0];
  while (terms.size() > 1) {
    std::vector<NodeId> next;
    for (size_t i = 0; i + 1 < terms.size(); i += 2) next.push_back(d.add(terms[i], terms[i + 1]));
    if (terms.size() % 2) next.push_back(terms.back());
    terms.swap(next);
  }
  Program prog = Program::compile(d, terms[0]);
  ASSERT_TRUE(prog.recomputeDistantInputTerms(Tape::kRecomputeWindow).has_value());
  Tape tape = Tape::compile(prog);
  EXPECT_LT(tape.numRegisters(), 64);
  EXPECT_LT(tape.instrs().size(), prog.size() * 11 / 10) << "recomputing should cost little";
  expectBatchMatchesReference(d, terms[0], Points(200, 4, -1.2, 1.2), 1e-4);
  // A program shorter than the window, or without such values, is left as it is.
  EXPECT_FALSE(Program::compile(d, one).recomputeDistantInputTerms(Tape::kRecomputeWindow));
}

TEST(Batch, SphereMatchesReference) {
  Dag d;
  NodeId f = sphereField(d, 0.25, -0.1, 0.3, 0.5);
  expectBatchMatchesReference(d, f, Points(1000, 1));
}

TEST(Batch, EveryOpMatchesReference) {
  Dag d;
  NodeId x = d.x(), y = d.y(), z = d.z();
  std::vector<NodeId> roots;
  for (int op = static_cast<int>(Op::Neg); op < static_cast<int>(Op::Count); ++op) {
    Op o = static_cast<Op>(op);
    if (o == Op::Isoband) roots.push_back(d.isoband(x, {0.2, 0.35, 0.5}, 0.05));
    else if (o == Op::Sample) {
      // A small tricubic volume of a smooth function (its own tests: test_datasets.cpp).
      VolumeData v;
      v.geometry.dims = {8, 8, 8};
      v.geometry.origin = {-3, -3, -3};
      v.geometry.axis = {{{6.0 / 7, 0, 0}, {0, 6.0 / 7, 0}, {0, 0, 6.0 / 7}}};
      for (int i = 0; i < 512; ++i) v.values.push_back(std::sin(0.1f * i));
      roots.push_back(d.sample(std::make_shared<DenseVolume>(v, Interpolation::Tricubic), x, y, z));
    } else if (o == Op::PowI) {
      for (int e : {-3, -2, 3, 4, 5}) roots.push_back(d.make(Op::PowI, x, kNoNode, kNoNode, e));
    } else if (arity(o) == 1) roots.push_back(d.make(o, x));
    else if (arity(o) == 2) {
      roots.push_back(d.make(o, x, y));
      roots.push_back(d.make(o, x, d.constant(0.75)));   // immediate variants
      roots.push_back(d.make(o, d.constant(0.75), y));
    } else roots.push_back(d.make(o, x, y, z));
  }
  Points pts(512, 7, -3, 3);
  // Exact zeros and integers exercise the defined results (x / 0, sqrt(0), floor).
  for (size_t i = 0; i < 32; ++i) {
    pts.x[i] = static_cast<float>(int(i % 7) - 3);
    pts.y[i] = static_cast<float>(int(i % 5) - 2);
  }
  for (NodeId r : roots) {
    SCOPED_TRACE(opName(d.node(r).op));
    // Division near zero amplifies float rounding of the inputs: relax there.
    double tol = (d.node(r).op == Op::Pow || d.node(r).op == Op::Tan) ? 1e-4 : 2e-5;
    expectBatchMatchesReference(d, r, pts, tol);
  }
}

TEST(Batch, NoNaNLeaks) {
  Dag d;
  // inf - inf inside the tape: exp overflows in float.
  NodeId e = d.make(Op::Exp, d.mul(d.x(), d.constant(1000)));
  NodeId bad = d.sub(e, e);  // folded to 0 by the DAG (a - a)
  EXPECT_TRUE(d.isConst(bad, 0));
  NodeId bad2 = d.mul(e, d.y());  // inf * 0 at y = 0
  Program prog = Program::compile(d, bad2);
  Tape tape = Tape::compile(prog);
  BatchEvaluator be(tape);
  float xs[2] = {1, 1}, ys[2] = {0, 1}, zs[2] = {0, 0}, out[2];
  size_t replaced = be.eval(xs, ys, zs, out, 2);
  EXPECT_EQ(replaced, 2u);
  EXPECT_EQ(out[0], 0.f);       // NaN -> 0
  EXPECT_EQ(out[1], FLT_MAX);   // inf -> FLT_MAX
}

TEST(Batch, APointsValueDoesNotDependOnTheBatch) {
  // The same points evaluated whole and in short, odd batches: the same bits. (A short
  // block used to run through the kernels' scalar remainders, which round differently
  // from the vector bodies where FMA contracts a product and a sum: 1 ulp in 0.1% of
  // length(p) - r on an AVX-512 machine.)
  for (uint32_t seed = 0; seed < 40; ++seed) {
    Dag d;
    RandomExpr gen(d, seed);
    NodeId root = d.sub(sphereField(d, 0.1, -0.2, 0.3, 0.7), gen.gen(4));
    Program prog = Program::compile(d, root);
    Tape tape = Tape::compile(prog);
    BatchEvaluator be(tape);
    Points pts(2048, seed);
    std::vector<float> whole(2048), parts(2048);
    be.eval(pts.x.data(), pts.y.data(), pts.z.data(), whole.data(), whole.size());
    for (size_t i = 0, k = 1; i < 2048; k = k % 37 + 1) {
      const size_t m = std::min<size_t>(k, 2048 - i);
      be.eval(pts.x.data() + i, pts.y.data() + i, pts.z.data() + i, parts.data() + i, m);
      i += m;
    }
    size_t differ = 0;
    for (size_t i = 0; i < whole.size(); ++i)
      differ += std::memcmp(&whole[i], &parts[i], sizeof(float)) != 0;
    EXPECT_EQ(differ, 0u) << "seed " << seed;
  }
}

TEST(Batch, RandomExpressionsMatchReference) {
  for (uint32_t seed = 0; seed < 200; ++seed) {
    Dag d;
    RandomExpr gen(d, seed);
    NodeId root = gen.gen(5);
    SCOPED_TRACE("seed " + std::to_string(seed));
    Points pts(300, seed + 1000, -1.5, 1.5);
    Program prog = Program::compile(d, root);
    Tape tape = Tape::compile(prog);
    BatchEvaluator be(tape);
    std::vector<float> out(pts.x.size());
    be.eval(pts.x.data(), pts.y.data(), pts.z.data(), out.data(), out.size());
    size_t mismatches = 0;
    for (size_t i = 0; i < out.size(); ++i) {
      double ref = d.evalReference(root, pts.x[i], pts.y[i], pts.z[i]);
      // Discontinuous ops (select on a comparison) may flip on float rounding of an
      // input that sits within an ulp of the threshold: allow a rare mismatch.
      if (!close(out[i], ref, 1e-3)) ++mismatches;
    }
    EXPECT_LE(mismatches, 1u) << tape.dump();
  }
}

// ---- interval evaluation ----

namespace {

void expectEnclosure(const Dag& d, NodeId root, uint32_t seed, int boxes, double span) {
  Program prog = Program::compile(d, root);
  IntervalEvaluator ie(prog);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> c(-1.5, 1.5), w(0.0, span);
  for (int b = 0; b < boxes; ++b) {
    Box box;
    for (int k = 0; k < 3; ++k) {
      double lo = c(rng), wd = w(rng);
      box.lo[k] = lo;
      box.hi[k] = lo + wd;
    }
    Interval r = ie.eval(box);
    Program shorter = ie.shortened();
    Tape st = Tape::compile(shorter);
    BatchEvaluator be(st);
    // Samples inside the box, corners included.
    std::vector<float> xs, ys, zs;
    std::uniform_real_distribution<double> t(0, 1);
    for (int s = 0; s < 64; ++s) {
      double u[3];
      for (int k = 0; k < 3; ++k)
        u[k] = s < 8 ? ((s >> k) & 1) : t(rng);
      xs.push_back(static_cast<float>(box.lo[0] + u[0] * (box.hi[0] - box.lo[0])));
      ys.push_back(static_cast<float>(box.lo[1] + u[1] * (box.hi[1] - box.lo[1])));
      zs.push_back(static_cast<float>(box.lo[2] + u[2] * (box.hi[2] - box.lo[2])));
    }
    std::vector<float> out(xs.size());
    be.eval(xs.data(), ys.data(), zs.data(), out.data(), out.size());
    for (size_t i = 0; i < xs.size(); ++i) {
      // Clamp the float sample back into the box (float rounding of the coordinate).
      double px = std::min(std::max<double>(xs[i], box.lo[0]), box.hi[0]);
      double py = std::min(std::max<double>(ys[i], box.lo[1]), box.hi[1]);
      double pz = std::min(std::max<double>(zs[i], box.lo[2]), box.hi[2]);
      double ref = d.evalReference(root, px, py, pz);
      double eps = 1e-9 * (1 + std::fabs(ref));
      ASSERT_GE(ref, r.lo - eps) << "box " << b;
      ASSERT_LE(ref, r.hi + eps) << "box " << b;
      // The shortened tape computes the same field inside its box.
      ASSERT_TRUE(close(out[i], ref, 1e-3))
          << "shortened tape differs inside its box: " << out[i] << " vs " << ref;
    }
  }
}

}  // namespace

TEST(Interval, RandomExpressionsEncloseSamples) {
  for (uint32_t seed = 0; seed < 150; ++seed) {
    Dag d;
    RandomExpr gen(d, seed * 7 + 3);
    NodeId root = gen.gen(4);
    SCOPED_TRACE("seed " + std::to_string(seed));
    expectEnclosure(d, root, seed, 20, 0.6);
  }
}

TEST(Interval, TheEvaluatorsInlineOpsAreIntervalOpsBitForBit) {
  // IntervalEvaluator runs the frequent operations inline (add, sub, mul, square, sqrt,
  // abs, comparisons, ...); every instruction's enclosure must be intervalOp's exactly,
  // so renders stay bit-identical. Reference: intervalOp per instruction, with the
  // evaluator's own rules for min/max/select decisions and NaN bounds.
  size_t checked = 0;
  for (uint32_t seed = 0; seed < 200; ++seed) {
    Dag d;
    RandomExpr gen(d, seed * 5 + 1);
    NodeId root = gen.gen(5);
    Program prog = Program::compile(d, root);
    IntervalEvaluator ie(prog);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> c(-2, 2), w(0, 1.5);
    for (int b = 0; b < 8; ++b) {
      Box box;
      for (int k = 0; k < 3; ++k) box.lo[k] = c(rng), box.hi[k] = box.lo[k] + (b == 0 ? 0 : w(rng));
      ie.eval(box);
      std::vector<Interval> ref(prog.size());
      for (size_t i = 0; i < prog.size(); ++i) {
        const Instr& in = prog.instrs()[i];
        Interval r;
        switch (in.op) {
          case Op::X: r = {box.lo[0], box.hi[0]}; break;
          case Op::Y: r = {box.lo[1], box.hi[1]}; break;
          case Op::Z: r = {box.lo[2], box.hi[2]}; break;
          case Op::Const: r = Interval(in.imm); break;
          case Op::Min: case Op::Max: case Op::Select: case Op::Var: case Op::Sample:
            r = ie.values()[i];  // decided by the evaluator's own rules: not checked here
            break;
          default: {
            const int k = arity(in.op);
            const Interval none;
            r = intervalOp(in.op, k >= 1 ? ref[in.a] : none, k >= 2 ? ref[in.b] : none,
                           k >= 3 ? ref[in.c] : none, in.imm,
                           in.op == Op::Isoband ? &prog.levelSets()[in.aux] : nullptr);
          }
        }
        if (std::isnan(r.lo) || std::isnan(r.hi)) r = Interval::everything();
        ref[i] = r;
        const Interval got = ie.values()[i];
        ASSERT_TRUE(std::memcmp(&got, &r, sizeof r) == 0)
            << "seed " << seed << " box " << b << " instruction " << i << " op " << int(in.op)
            << ": [" << got.lo << ", " << got.hi << "] against [" << r.lo << ", " << r.hi << "]";
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 10000u);
}

TEST(Interval, ExactForMonotoneOps) {
  Dag d;
  struct Case { Op op; double lo, hi; };
  const Case cases[] = {{Op::Sqrt, 0.25, 4}, {Op::Exp, -1, 2}, {Op::Log, 0.5, 3},
                        {Op::Atan, -2, 1},   {Op::Neg, -1, 3}, {Op::Floor, -1.5, 2.5},
                        {Op::Ceil, -1.5, 2.5}, {Op::Asin, -0.5, 0.7}, {Op::Acos, -0.5, 0.7}};
  for (const Case& c : cases) {
    NodeId f = d.make(c.op, d.x());
    Program prog = Program::compile(d, f);
    IntervalEvaluator ie(prog);
    Interval r = ie.eval({c.lo, c.hi}, {0, 0}, {0, 0});
    double a = d.evalReference(f, c.lo, 0, 0), b = d.evalReference(f, c.hi, 0, 0);
    EXPECT_DOUBLE_EQ(r.lo, std::min(a, b)) << opName(c.op);
    EXPECT_DOUBLE_EQ(r.hi, std::max(a, b)) << opName(c.op);
  }
  // Sums of monotone terms in separate variables: x + 2y - z is exact too.
  NodeId lin = d.sub(d.add(d.x(), d.mul(d.constant(2), d.y())), d.z());
  Program prog = Program::compile(d, lin);
  IntervalEvaluator ie(prog);
  Interval r = ie.eval({0, 1}, {-1, 1}, {2, 3});
  EXPECT_DOUBLE_EQ(r.lo, 0 - 2 - 3);
  EXPECT_DOUBLE_EQ(r.hi, 1 + 2 - 2);
  // Squares and abs straddling zero are exact.
  NodeId sq = d.make(Op::Square, d.x());
  Program ps = Program::compile(d, sq);
  IntervalEvaluator is(ps);
  Interval rs = is.eval({-3, 2}, {0, 0}, {0, 0});
  EXPECT_DOUBLE_EQ(rs.lo, 0);
  EXPECT_DOUBLE_EQ(rs.hi, 9);
}

TEST(Interval, WyvillAndIsobandAreExact) {
  Dag d;
  NodeId c = d.make(Op::Wyvill, d.x());
  Program pc = Program::compile(d, c);
  IntervalEvaluator ic(pc);
  Interval r = ic.eval({0.2, 0.6}, {0, 0}, {0, 0});
  EXPECT_DOUBLE_EQ(r.lo, wyvillKernel(0.6));
  EXPECT_DOUBLE_EQ(r.hi, wyvillKernel(0.2));
  r = ic.eval({-0.5, 2}, {0, 0}, {0, 0});
  EXPECT_DOUBLE_EQ(r.lo, 0);
  EXPECT_DOUBLE_EQ(r.hi, 1);
  r = ic.eval({1, 3}, {0, 0}, {0, 0});
  EXPECT_EQ(r.lo, 0);
  EXPECT_EQ(r.hi, 0);

  NodeId b = d.isoband(d.x(), {0.2, 0.5}, 0.01);
  Program pb = Program::compile(d, b);
  IntervalEvaluator ib(pb);
  Interval in = ib.eval({0.195, 0.205}, {0, 0}, {0, 0});
  EXPECT_EQ(in.lo, 1);
  Interval out = ib.eval({0.25, 0.45}, {0, 0}, {0, 0});
  EXPECT_EQ(out.lo, 0);
  EXPECT_EQ(out.hi, 0);
  Interval part = ib.eval({0.15, 0.3}, {0, 0}, {0, 0});
  EXPECT_EQ(part.lo, 0);
  EXPECT_EQ(part.hi, 1);
}

TEST(Interval, SingularitiesStayConservative) {
  Dag d;
  // 1/x around 0, sqrt and log at 0, large powers: bounds must still enclose samples.
  std::vector<NodeId> roots = {
      d.div(d.constant(1), d.x()),
      d.div(d.y(), d.sub(d.x(), d.constant(0.1))),
      d.make(Op::Sqrt, d.x()),
      d.make(Op::Log, d.x()),
      d.make(Op::PowI, d.x(), kNoNode, kNoNode, 31),
      d.make(Op::PowI, d.x(), kNoNode, kNoNode, -4),
      d.make(Op::Pow, d.make(Op::Abs, d.x()), d.y()),
      d.make(Op::Pow, d.x(), d.constant(0.5)),
      d.make(Op::Tan, d.mul(d.x(), d.constant(3))),
      d.make(Op::Mod, d.x(), d.constant(0.3)),
      d.make(Op::Mod, d.x(), d.y()),
  };
  for (NodeId r : roots) {
    SCOPED_TRACE(opName(d.node(r).op));
    expectEnclosure(d, r, 99, 200, 1.0);
  }
}

TEST(Interval, ShorteningDropsDecidedBranches) {
  Dag d;
  // union of two spheres far apart: over a box around the first, max picks it.
  NodeId s1 = sphereField(d, -1, 0, 0, 0.5), s2 = sphereField(d, 1, 0, 0, 0.5);
  NodeId u = d.max(s1, s2);
  Program prog = Program::compile(d, u);
  IntervalEvaluator ie(prog);
  ie.eval({-1.2, -0.8}, {-0.2, 0.2}, {-0.2, 0.2});
  EXPECT_EQ(ie.decided(), 1u);
  Program shorter = ie.shortened();
  EXPECT_LT(shorter.size(), prog.size());
  // The shortened program is exactly the first sphere's program.
  EXPECT_EQ(shorter.size(), Program::compile(d, s1).size());
  // Undecided box keeps everything.
  ie.eval({-1.5, 1.5}, {-0.2, 0.2}, {-0.2, 0.2});
  EXPECT_EQ(ie.decided(), 0u);
  EXPECT_EQ(ie.shortened().size(), prog.size());
}

TEST(Interval, ShorteningFoldsCompactKernelsFarFromTheBox) {
  // A sum of 40 Wyvill blobs along x, 0.5 apart, radius 0.3: a box around one centre is
  // reached by that blob alone, so the shortened program is that one kernel (the other
  // 39 are 0 over the box, and the sum's + 0 steps go with them).
  Dag d;
  auto blob = [&](double cx) {
    NodeId dx = d.sub(d.x(), d.constant(cx));
    NodeId r = d.make(Op::Sqrt, d.add(d.add(d.make(Op::Square, dx), d.make(Op::Square, d.y())),
                                         d.make(Op::Square, d.z())));
    return d.make(Op::Wyvill, d.mul(r, d.constant(1 / 0.3)));
  };
  NodeId sum = d.constant(0);
  for (int i = 0; i < 40; ++i) sum = d.add(sum, blob(0.5 * i));
  Program prog = Program::compile(d, sum);
  Program one = Program::compile(d, blob(5.0));
  IntervalEvaluator ie(prog);
  const Box box{{4.9, -0.1, -0.1}, {5.1, 0.1, 0.1}};
  ie.eval(box);
  EXPECT_GE(ie.decided(), 39u);
  Program shorter = ie.shortened();
  EXPECT_EQ(shorter.size(), one.size()) << "the other kernels were not folded away";
  // The same values as the whole sum inside the box.
  Tape wholeTape = Tape::compile(prog), partTape = Tape::compile(shorter);
  BatchEvaluator whole(wholeTape), part(partTape);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<float> xs(64), ys(64), zs(64), a(64), b(64);
  for (int i = 0; i < 64; ++i) {
    xs[i] = float(box.lo[0] + u(rng) * 0.2);
    ys[i] = float(box.lo[1] + u(rng) * 0.2);
    zs[i] = float(box.lo[2] + u(rng) * 0.2);
  }
  whole.eval(xs.data(), ys.data(), zs.data(), a.data(), 64);
  part.eval(xs.data(), ys.data(), zs.data(), b.data(), 64);
  for (int i = 0; i < 64; ++i) EXPECT_NEAR(a[i], b[i], 1e-6f) << i;
  // Between two blobs, reached by none: the program is the constant 0.
  ie.eval(Box{{5.22, 0.35, -0.05}, {5.28, 0.4, 0.05}});
  Program none = ie.shortened();
  EXPECT_TRUE(none.isConstant());
  EXPECT_EQ(none.constantValue(), 0.0);
}

TEST(Interval, ShorteningFoldsSaturatedClampsButNotPointBoxes) {
  Dag d;
  // clamp(x, 0, 1) * y over x in [2, 3]: the clamp is 1 there, the product is y.
  NodeId f = d.mul(d.clamp(d.x(), d.constant(0), d.constant(1)), d.y());
  Program prog = Program::compile(d, f);
  IntervalEvaluator ie(prog);
  ie.eval({2, 3}, {-1, 1}, {0, 1});
  Program s = ie.shortened();
  ASSERT_EQ(s.size(), 1u);  // just y
  EXPECT_EQ(s.instrs()[s.output()].op, Op::Y);
  // A box flat in x: x is one value there, but x * 2 is not folded into a double-
  // precision constant (only saturated ops and ops of constants are).
  NodeId g = d.mul(d.x(), d.constant(2));
  Program pg = Program::compile(d, g);
  IntervalEvaluator ig(pg);
  ig.eval({0.1, 0.1}, {0, 1}, {0, 1});
  EXPECT_EQ(ig.decided(), 0u);
  EXPECT_EQ(ig.shortened().size(), pg.size());
}

namespace {

// The sum of n Wyvill blobs of `radius` at random in [-1, 1]^3 (centres drawn from rng).
NodeId blobSum(Dag& d, int n, double radius, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  NodeId sum = d.constant(0);
  for (int i = 0; i < n; ++i) {
    NodeId dx = d.sub(d.x(), d.constant(u(rng))), dy = d.sub(d.y(), d.constant(u(rng))),
           dz = d.sub(d.z(), d.constant(u(rng)));
    NodeId r = d.make(Op::Sqrt, d.add(d.add(d.make(Op::Square, dx), d.make(Op::Square, dy)),
                                      d.make(Op::Square, dz)));
    sum = d.add(sum, d.make(Op::Wyvill, d.mul(r, d.constant(1 / radius))));
  }
  return sum;
}

// 300 blobs of radius 0.15 (blobSum), their program, and the box an octree covers.
struct Blobs300 {
  Dag d;
  Program prog;
  Box whole{{-1.2, -1.2, -1.2}, {1.2, 1.2, 1.2}};
  explicit Blobs300(std::mt19937& rng) : prog(Program::compile(d, blobSum(d, 300, 0.15, rng))) {}
};

}  // namespace

TEST(RegionPrograms, RegionsEncloseLikeTheWholeProgramAtTheCostOfWhatReachesThem) {
  // 64 blobs of radius 0.3 at random in [-1, 1]^3, summed.
  Dag d;
  std::mt19937 rng(11);
  const NodeId sum = blobSum(d, 64, 0.3, rng);
  Program prog = Program::compile(d, sum);
  const Box whole{{-1.3, -1.3, -1.3}, {1.3, 1.3, 1.3}};
  RegionPrograms rp(prog, whole, 4);
  EXPECT_EQ(&rp.whole(), &rp.find(Box{{-2, 0, 0}, {0, 0, 0}}))
      << "a box outside the octree gets the whole program";
  // A point outside (a grid sampler asks the live fields anywhere): the whole tape.
  ASSERT_NE(rp.at(5.f, 0.f, 0.f).tape, nullptr);
  EXPECT_EQ(&rp.at(5.f, 0.f, 0.f), &rp.whole());
  // Points in the loose margin outside the box, and anywhere inside: a region with a tape.
  for (int i = 0; i < 4000; ++i) {
    std::uniform_real_distribution<float> m(-1.6f, 1.6f);
    ASSERT_NE(rp.at(m(rng), m(rng), m(rng)).tape, nullptr) << i;
  }
  // at() looks a point's leaf up in a table: the leaf find() reaches by descending (a
  // point on a cell's face may get the neighbour's, which holds there too: below).
  for (int i = 0; i < 4000; ++i) {
    std::uniform_real_distribution<float> m(-1.29f, 1.29f);
    const float x = m(rng), y = m(rng), z = m(rng);
    ASSERT_EQ(&rp.at(x, y, z), &rp.find(Box{{x, y, z}, {x, y, z}})) << x << " " << y << " " << z;
  }
  {
    Tape wholeTape = Tape::compile(prog);
    BatchEvaluator we(wholeTape), re(wholeTape);
    for (int k = 0; k <= 16; ++k) {  // the faces of the 16^3 cells, and the core's
      const float f = float(-1.3 + 2.6 * k / 16);
      for (float g : {-0.77f, 0.1f, 0.93f}) {
        float x = f, y = g, z = f, vw, vr;
        we.eval(&x, &y, &z, &vw, 1);
        re.bind(*rp.at(x, y, z).tape);
        re.eval(&x, &y, &z, &vr, 1);
        ASSERT_EQ(vr, vw) << "face point " << f << " " << g;
      }
    }
  }
  EXPECT_LT(rp.meanLeafSize(), 0.25 * double(prog.size()));
  IntervalEvaluator full(prog), part(prog);
  Tape fullTape = Tape::compile(prog);
  BatchEvaluator fullEval(fullTape), partEval(fullTape);
  std::uniform_real_distribution<double> c(-1.3, 1.3), w(0, 0.2);
  size_t smaller = 0;
  for (int b = 0; b < 2000; ++b) {
    Box box;
    for (int k = 0; k < 3; ++k) {
      box.lo[k] = c(rng);
      box.hi[k] = std::min(1.3, box.lo[k] + w(rng));
    }
    const RegionPrograms::Region& reg = rp.find(box);
    smaller += reg.program.size() < prog.size();
    Interval a = full.eval(box);
    part.bind(reg.program);
    Interval p = part.eval(box);
    // The same enclosure (decisions and constants over the region hold in the box).
    ASSERT_NEAR(p.lo, a.lo, 1e-12 * (1 + std::fabs(a.lo))) << "box " << b;
    ASSERT_NEAR(p.hi, a.hi, 1e-12 * (1 + std::fabs(a.hi))) << "box " << b;
    // Points: the region of a point inside the box computes the whole field there.
    float x = float(box.lo[0]), y = float(box.lo[1]), z = float(box.lo[2]), vf, vp;
    fullEval.eval(&x, &y, &z, &vf, 1);
    partEval.bind(*rp.at(x, y, z).tape);
    partEval.eval(&x, &y, &z, &vp, 1);
    ASSERT_NEAR(vp, vf, 1e-6f) << "box " << b;
  }
  EXPECT_GT(smaller, 1800u) << "most small boxes should find a shortened program";
}

TEST(RegionPrograms, TheOctreeIsTheSameForAnyThreadCount) {
  // A level's nodes are shortened in parallel: one thread and all of them must give the
  // same nodes and programs (instruction for instruction), so renders do not depend on
  // the thread count.
  std::mt19937 rng(5);
  const Blobs300 blobs(rng);
  const Program& prog = blobs.prog;
  const Box& whole = blobs.whole;
  std::unique_ptr<RegionPrograms> one;
  {
    tbb::global_control serial(tbb::global_control::max_allowed_parallelism, 1);
    one = std::make_unique<RegionPrograms>(prog, whole, 5);
  }
  tbb::global_control wide(tbb::global_control::max_allowed_parallelism, 4);
  RegionPrograms many(prog, whole, 5);
  ASSERT_EQ(one->nodeCount(), many.nodeCount());
  EXPECT_EQ(one->meanLeafSize(), many.meanLeafSize());
  EXPECT_LT(many.meanLeafSize(), 0.1 * double(prog.size()));
  auto same = [](const Program& a, const Program& b) {
    if (a.size() != b.size() || a.output() != b.output()) return false;
    for (size_t i = 0; i < a.size(); ++i) {
      const Instr &x = a.instrs()[i], &y = b.instrs()[i];
      if (x.op != y.op || x.a != y.a || x.b != y.b || x.c != y.c || x.aux != y.aux ||
          std::memcmp(&x.imm, &y.imm, sizeof x.imm) != 0)
        return false;
    }
    return true;
  };
  std::uniform_real_distribution<float> m(-1.3f, 1.3f);
  for (int i = 0; i < 3000; ++i) {
    const float x = m(rng), y = m(rng), z = m(rng);
    ASSERT_TRUE(same(one->at(x, y, z).program, many.at(x, y, z).program)) << x << " " << y << " " << z;
    const Box b{{x, y, z}, {x + 0.05, y + 0.05, z + 0.05}};
    ASSERT_TRUE(same(one->find(b).program, many.find(b).program)) << "box at " << x << " " << y << " " << z;
  }
}

TEST(RegionPrograms, ACapOnTheInstructionsStoredStopsTheOctreeEarly) {
  // A caller's share of a budget (the renderer's, shared by a scene's octrees) stops the
  // octree a level early; a share of nothing leaves the root alone. The regions still
  // compute the whole field.
  std::mt19937 rng(21);
  const Blobs300 blobs(rng);
  const Program& prog = blobs.prog;
  const Box& whole = blobs.whole;
  const auto boxes = RegionPrograms::Queries::PointsAndBoxes;
  RegionPrograms full(prog, whole, 5);
  RegionPrograms capped(prog, whole, 5, nullptr, boxes, full.instructionsStored() / 4);
  RegionPrograms none(prog, whole, 5, nullptr, boxes, 0);
  EXPECT_GT(full.instructionsStored(), 8 * prog.size());
  EXPECT_LT(capped.nodeCount(), full.nodeCount());
  EXPECT_LT(capped.instructionsStored(), full.instructionsStored() / 2);
  EXPECT_EQ(none.nodeCount(), 1u);
  Tape wholeTape = Tape::compile(prog);
  BatchEvaluator we(wholeTape), re;
  std::uniform_real_distribution<float> m(-1.19f, 1.19f);
  for (int i = 0; i < 500; ++i) {
    const float x = m(rng), y = m(rng), z = m(rng);
    float vw, vr;
    we.eval(&x, &y, &z, &vw, 1);
    re.bind(*capped.at(x, y, z).tape);
    re.eval(&x, &y, &z, &vr, 1);
    ASSERT_NEAR(vr, vw, 1e-5f) << x << " " << y << " " << z;
  }
}

TEST(RegionPrograms, AnOctreeForPointsKeepsTapesOnlyAndSamplesTheSame) {
  // A colour's octree (Queries::Points) splits like the opacity's and gives every point
  // the same tape, but releases the programs (find() falls back to the root's).
  std::mt19937 rng(9);
  const Blobs300 blobs(rng);
  const Program& prog = blobs.prog;
  const Box& whole = blobs.whole;
  RegionPrograms boxes(prog, whole, 5);
  RegionPrograms points(prog, whole, 5, nullptr, RegionPrograms::Queries::Points);
  ASSERT_EQ(points.nodeCount(), boxes.nodeCount());
  EXPECT_EQ(points.meanLeafSize(), boxes.meanLeafSize());
  ASSERT_LT(boxes.meanLeafSize(), 0.1 * double(prog.size()));
  EXPECT_EQ(&points.find(Box{{0, 0, 0}, {0.01, 0.01, 0.01}}), &points.whole());
  EXPECT_EQ(points.whole().program.size(), prog.size());
  // One evaluator bound to the whole tape, then to the leaves' (a register file sized for
  // the longer tape), against one bound to each leaf afresh.
  Tape wholeTape = Tape::compile(prog);
  BatchEvaluator shared(wholeTape);
  std::uniform_real_distribution<float> m(-1.19f, 1.19f);
  size_t released = 0;
  for (int i = 0; i < 2000; ++i) {
    const float x = m(rng), y = m(rng), z = m(rng);
    const RegionPrograms::Region &rb = boxes.at(x, y, z), &rp = points.at(x, y, z);
    ASSERT_NE(rp.tape, nullptr);
    released += &rp != &points.whole() && rp.program.size() == 0;
    float vw, vb, vp;
    shared.bind(wholeTape);
    shared.eval(&x, &y, &z, &vw, 1);
    BatchEvaluator fresh(*rb.tape);
    fresh.eval(&x, &y, &z, &vb, 1);
    shared.bind(*rp.tape);
    shared.eval(&x, &y, &z, &vp, 1);
    ASSERT_EQ(vp, vb) << x << " " << y << " " << z;
    ASSERT_NEAR(vp, vw, 1e-5f) << x << " " << y << " " << z;
  }
  EXPECT_GT(released, 1900u) << "the leaves' programs should be released";
}

// ---- gradients ----

TEST(Gradient, MatchesCentralDifferences) {
  for (uint32_t seed = 0; seed < 120; ++seed) {
    Dag d;
    RandomExpr gen(d, seed * 13 + 5);
    NodeId root = gen.gen(4);
    SCOPED_TRACE("seed " + std::to_string(seed));
    Program prog = Program::compile(d, root);
    Tape tape = Tape::compile(prog);
    GradientEvaluator ge(tape);
    Points pts(100, seed, -1.2, 1.2);
    size_t n = pts.x.size();
    std::vector<float> v(n), gx(n), gy(n), gz(n);
    ge.eval(pts.x.data(), pts.y.data(), pts.z.data(), v.data(), gx.data(), gy.data(),
            gz.data(), n);
    size_t bad = 0;
    for (size_t i = 0; i < n; ++i) {
      const double h = 1e-5;
      double p[3] = {pts.x[i], pts.y[i], pts.z[i]};
      double g[3] = {gx[i], gy[i], gz[i]};
      for (int k = 0; k < 3; ++k) {
        double a[3] = {p[0], p[1], p[2]}, b[3] = {p[0], p[1], p[2]};
        a[k] += h;
        b[k] -= h;
        double fa = d.evalReference(root, a[0], a[1], a[2]);
        double fb = d.evalReference(root, b[0], b[1], b[2]);
        double fd = (fa - fb) / (2 * h);
        // A kink or jump between p-h and p+h makes the difference meaningless: only
        // count points where the reference is smooth (second difference small).
        double f0 = d.evalReference(root, p[0], p[1], p[2]);
        double curv = std::fabs(fa - 2 * f0 + fb) / (h * h);
        if (curv > 1e4 || std::fabs(fd) > 1e4) continue;
        if (std::fabs(fd - g[k]) > 2e-2 * (1 + std::fabs(fd))) ++bad;
      }
      EXPECT_TRUE(close(v[i], d.evalReference(root, p[0], p[1], p[2]), 1e-3));
    }
    EXPECT_LE(bad, 2u) << tape.dump();
  }
}

TEST(Gradient, SphereGradientIsRadial) {
  Dag d;
  NodeId f = sphereField(d, 0, 0, 0, 1);  // 1 - |p|
  Tape tape = Tape::compile(Program::compile(d, f));
  GradientEvaluator ge(tape);
  float x[2] = {0.6f, 0.f}, y[2] = {0.8f, 0.f}, z[2] = {0.f, 0.f}, v[2], gx[2], gy[2], gz[2];
  ge.eval(x, y, z, v, gx, gy, gz, 2);
  EXPECT_NEAR(gx[0], -0.6, 1e-6);
  EXPECT_NEAR(gy[0], -0.8, 1e-6);
  EXPECT_NEAR(gz[0], 0, 1e-6);
  // At the centre sqrt has no derivative: defined as 0, never NaN.
  EXPECT_EQ(gx[1], 0.f);
  EXPECT_FALSE(std::isnan(gy[1]));
}
