// Procedural fields: Perlin's improved noise (Op::Noise) in every evaluator, its proven
// bounds, and the scene-language builtins built on it (fbm, turbulence, bias, gain,
// solid textures) and the value transfer functions ramp and lut.
#include "field/batch_eval.h"
#include "field/dag.h"
#include "field/gradient_eval.h"
#include "field/interval_eval.h"
#include "field/noise.h"
#include "field/program.h"
#include "field/scene.h"
#include "field/tape.h"

#include <gtest/gtest.h>

#include "support/scene_errors.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

using namespace field;

namespace {

double noise(double x, double y, double z) { return perlinNoise(x, y, z); }

struct Pts {
  std::vector<float> x, y, z;
  Pts(size_t n, uint32_t seed, double lo, double hi) : x(n), y(n), z(n) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(static_cast<float>(lo), static_cast<float>(hi));
    for (size_t i = 0; i < n; ++i) {
      x[i] = u(rng);
      y[i] = u(rng);
      z[i] = u(rng);
    }
  }
};

// Batch output of `root` at `pts` against the double reference (absolute tolerance).
void expectBatch(const Dag& d, NodeId root, const Pts& pts, double tol) {
  Tape tape = Tape::compile(Program::compile(d, root));
  BatchEvaluator be(tape);
  std::vector<float> out(pts.x.size());
  be.eval(pts.x.data(), pts.y.data(), pts.z.data(), out.data(), out.size());
  for (size_t i = 0; i < out.size(); ++i) {
    double ref = d.evalReference(root, pts.x[i], pts.y[i], pts.z[i]);
    ASSERT_NEAR(out[i], ref, tol) << "at (" << pts.x[i] << ", " << pts.y[i] << ", " << pts.z[i]
                                  << ")";
  }
}

// Interval of `root` over random boxes (centres in [-c, c], widths up to `span`) must
// enclose the reference at corners and random samples.
void expectEnclosure(const Dag& d, NodeId root, uint32_t seed, int boxes, double c,
                       double span) {
  Program prog = Program::compile(d, root);
  IntervalEvaluator ie(prog);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> cu(-c, c), wu(0.0, span), t(0, 1);
  for (int b = 0; b < boxes; ++b) {
    Box box;
    for (int k = 0; k < 3; ++k) {
      box.lo[k] = cu(rng);
      box.hi[k] = box.lo[k] + wu(rng);
    }
    Interval r = ie.eval(box);
    for (int s = 0; s < 40; ++s) {
      double p[3];
      for (int k = 0; k < 3; ++k) {
        double u = s < 8 ? ((s >> k) & 1) : t(rng);
        p[k] = box.lo[k] + u * (box.hi[k] - box.lo[k]);
      }
      double v = d.evalReference(root, p[0], p[1], p[2]);
      ASSERT_GE(v, r.lo - 1e-9) << "box " << b;
      ASSERT_LE(v, r.hi + 1e-9) << "box " << b;
    }
  }
}

Scene parse(const std::string& fields) {
  return parseScene("t.cvg", fields + "\nobject o { opacity = 1 }\n");
}

double fieldAt(const Scene& s, const std::string& name, double x, double y, double z) {
  return s.dag->evalReference(s.fields.at(name), x, y, z);
}

}  // namespace

// ---- the noise function itself ----

TEST(Noise, MatchesPerlinsReferenceImplementation) {
  // The value Perlin's Java reference ImprovedNoise.noise(3.14, 42, 7) prints.
  EXPECT_NEAR(noise(3.14, 42, 7), 0.13691995878400012, 1e-15);
  // The table is a permutation of 0..255.
  std::vector<int> seen(256, 0);
  for (int v : noise_detail::kPerm) ++seen[v];
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), 256);
  // Zero on the lattice, period 256 on every axis, non-finite coordinates count as 0.
  EXPECT_EQ(noise(0, 0, 0), 0.0);
  EXPECT_EQ(noise(17, -3, 250), 0.0);
  EXPECT_NEAR(noise(0.3, 1.7, -2.2), noise(256.3, 1.7 - 512, -2.2 + 256), 1e-12);
  EXPECT_EQ(noise(NAN, INFINITY, 0.5), noise(0, 0, 0.5));
}

TEST(Noise, StatisticsAsDocumented) {
  // 10^6 uniform points over one period: mean 0 within 0.003 (sampling sd ~3e-4),
  // standard deviation 0.27 +- 0.01, every value inside the proven bound, and the
  // range reaches at least +-0.85 (so the bound is not far from the real range).
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0, 256);
  const int n = 1000000;
  double s = 0, s2 = 0, lo = 0, hi = 0;
  for (int i = 0; i < n; ++i) {
    double v = noise(u(rng), u(rng), u(rng));
    s += v;
    s2 += v * v;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  double mean = s / n, sd = std::sqrt(s2 / n - mean * mean);
  EXPECT_LT(std::fabs(mean), 3e-3);
  EXPECT_NEAR(sd, 0.27, 0.01);
  EXPECT_LE(hi, kNoiseBound);
  EXPECT_GE(lo, -kNoiseBound);
  EXPECT_GT(hi, 0.85);
  EXPECT_LT(lo, -0.85);
}

TEST(Noise, BoundsProvenBySubcellIntervals) {
  // Inside a cell, noise = sum over the 8 corners i of W_i(t) * g_i . (t - c_i), with
  // W_i products of fade weights. For every subcell of a 128^3 grid of the cell (only
  // [0, 0.5]^3: mirroring an axis maps the set of gradients onto itself) bound each
  // corner's term by interval arithmetic, for the worst of the 12 gradients, so the
  // result holds for any permutation table. The x-derivative is
  // sum_i W_i g_ix + f'(tx) (+-1) Wyz_i (g_i . d_i); y and z follow by axis symmetry.
  struct I { double lo, hi; };
  auto mul = [](I a, I b) {
    double p[4] = {a.lo * b.lo, a.lo * b.hi, a.hi * b.lo, a.hi * b.hi};
    return I{*std::min_element(p, p + 4), *std::max_element(p, p + 4)};
  };
  auto add = [](I a, I b) { return I{a.lo + b.lo, a.hi + b.hi}; };
  auto scl = [](double s, I a) { return s >= 0 ? I{s * a.lo, s * a.hi} : I{s * a.hi, s * a.lo}; };
  auto mag = [](I a) { return std::max(std::fabs(a.lo), std::fabs(a.hi)); };
  using noise_detail::fade;
  using noise_detail::fadeDerivative;
  const int M = 128;
  const double h = 1.0 / M;
  double bn = 0, bd = 0;
  for (int a = 0; a < M / 2; ++a)
    for (int b = 0; b < M / 2; ++b)
      for (int c = 0; c < M / 2; ++c) {
        double lo[3] = {a * h, b * h, c * h}, hi[3] = {(a + 1) * h, (b + 1) * h, (c + 1) * h};
        I w[3][2], dd[3][2];
        for (int k = 0; k < 3; ++k) {  // the fade is increasing on [0, 1]
          w[k][0] = {1 - fade(hi[k]), 1 - fade(lo[k])};
          w[k][1] = {fade(lo[k]), fade(hi[k])};
          dd[k][0] = {lo[k], hi[k]};
          dd[k][1] = {lo[k] - 1, hi[k] - 1};
        }
        // f' = 30 t^2 (1-t)^2 rises to its maximum at t = 0.5 (hi[0] <= 0.5 here)
        I fp{fadeDerivative(lo[0]), fadeDerivative(hi[0])};
        double sn = 0, sd = 0;
        for (int i = 0; i < 8; ++i) {
          int o[3] = {i & 1, (i >> 1) & 1, (i >> 2) & 1};
          I wyz = mul(w[1][o[1]], w[2][o[2]]), W = mul(w[0][o[0]], wyz);
          double cn = 0, cd = 0;
          for (int g = 0; g < 12; ++g) {
            const int8_t* G = noise_detail::kGrad[g];
            I dot{0, 0};
            for (int k = 0; k < 3; ++k) dot = add(dot, scl(G[k], dd[k][o[k]]));
            cn = std::max(cn, mag(mul(W, dot)));
            I t = add(scl(G[0], W), scl(o[0] ? 1.0 : -1.0, mul(fp, mul(wyz, dot))));
            cd = std::max(cd, mag(t));
          }
          sn += cn;
          sd += cd;
        }
        bn = std::max(bn, sn);
        bd = std::max(bd, sd);
      }
  EXPECT_LE(bn, kNoiseBound) << "proven |noise| bound " << bn;
  EXPECT_LE(bd, kNoiseSlope) << "proven |d noise/dx| bound " << bd;
  EXPECT_NEAR(bn, 1.0888, 1e-3);  // the figures quoted in noise.h and the docs
  EXPECT_NEAR(bd, 3.8904, 1e-3);
}

TEST(Noise, BatchMatchesReference) {
  Dag d;
  NodeId plain = d.make(Op::Noise, d.x(), d.y(), d.z());
  // Composite operands: scaled, shifted and curved coordinates.
  NodeId composite =
      d.make(Op::Noise, d.add(d.mul(d.x(), d.constant(2.5)), d.constant(0.3)),
             d.make(Op::Square, d.y()), d.sub(d.z(), d.x()));
  // Plain coordinates are exact floats, so only the kernel's float arithmetic differs;
  // composite operands also round their arguments in float (slope <= 3.9 per axis).
  expectBatch(d, plain, Pts(2000, 1, -3, 3), 2e-6);
  expectBatch(d, plain, Pts(2000, 2, -300, 300), 2e-6);  // cells far out, period wrap
  expectBatch(d, composite, Pts(2000, 1, -3, 3), 2e-5);
  // Exact lattice points and cell faces (fractions 0).
  Pts lattice(64, 3, 0, 1);
  for (size_t i = 0; i < 64; ++i) {
    lattice.x[i] = static_cast<float>(int(i % 7) - 3);
    lattice.y[i] = static_cast<float>(int(i % 5) - 2) + (i % 2 ? 0.5f : 0.f);
  }
  expectBatch(d, plain, lattice, 2e-6);
}

TEST(Noise, IntervalsEncloseSamples) {
  Dag d;
  NodeId plain = d.make(Op::Noise, d.x(), d.y(), d.z());
  NodeId composite =
      d.make(Op::Noise, d.mul(d.x(), d.constant(3)), d.add(d.y(), d.z()), d.make(Op::Sin, d.x()));
  for (NodeId r : {plain, composite}) {
    expectEnclosure(d, r, 11, 400, 50, 0.02);  // much smaller than a cell
    expectEnclosure(d, r, 12, 400, 50, 0.3);
    expectEnclosure(d, r, 13, 200, 50, 5.0);   // several cells
  }
  // Small boxes give tight bounds: width <= 2 * 3.9 * (sum of half-widths) + tiny.
  Program prog = Program::compile(d, plain);
  IntervalEvaluator ie(prog);
  Interval r = ie.eval({0.3, 0.31}, {1.2, 1.21}, {-0.7, -0.69});
  EXPECT_LE(r.width(), 2 * kNoiseSlope * 0.015 + 1e-9);
  EXPECT_TRUE(r.contains(noise(0.305, 1.205, -0.695)));
  // Large boxes fall back to the proven global bound.
  r = ie.eval({0, 10}, {0, 10}, {0, 10});
  EXPECT_EQ(r.lo, -kNoiseBound);
  EXPECT_EQ(r.hi, kNoiseBound);
  r = ie.eval(Interval::everything(), {0, 0}, {0, 0});
  EXPECT_EQ(r.hi, kNoiseBound);
  // A point box is the point value.
  r = ie.eval(Interval(3.14), Interval(42), Interval(7));
  EXPECT_NEAR(r.lo, 0.13691995878400012, 1e-11);
  EXPECT_NEAR(r.hi, 0.13691995878400012, 1e-11);
}

TEST(Noise, GradientMatchesCentralDifferences) {
  Dag d;
  NodeId plain = d.make(Op::Noise, d.x(), d.y(), d.z());
  NodeId composite = d.make(Op::Noise, d.mul(d.x(), d.constant(2)), d.add(d.y(), d.z()),
                            d.mul(d.x(), d.y()));
  double maxSlope = 0;
  for (NodeId root : {plain, composite}) {
    Tape tape = Tape::compile(Program::compile(d, root));
    GradientEvaluator ge(tape);
    Pts pts(3000, 5, -4, 4);
    size_t n = pts.x.size();
    std::vector<float> v(n), gx(n), gy(n), gz(n);
    ge.eval(pts.x.data(), pts.y.data(), pts.z.data(), v.data(), gx.data(), gy.data(), gz.data(), n);
    for (size_t i = 0; i < n; ++i) {
      double p[3] = {pts.x[i], pts.y[i], pts.z[i]}, g[3] = {gx[i], gy[i], gz[i]};
      ASSERT_NEAR(v[i], d.evalReference(root, p[0], p[1], p[2]), 2e-5);
      for (int k = 0; k < 3; ++k) {
        const double hh = 1e-6;
        double a[3] = {p[0], p[1], p[2]}, b[3] = {p[0], p[1], p[2]};
        a[k] += hh;
        b[k] -= hh;
        double fd = (d.evalReference(root, a[0], a[1], a[2]) -
                     d.evalReference(root, b[0], b[1], b[2])) / (2 * hh);
        // The noise is C2 (quintic fade), so central differences are accurate
        // everywhere, across cell faces too: no point is skipped.
        // Float rounding of composite arguments: allow 5e-4 relative.
        ASSERT_NEAR(g[k], fd, 5e-4 * (1 + std::fabs(fd))) << "axis " << k << " point " << i;
        if (root == plain) maxSlope = std::max(maxSlope, std::fabs(fd));
      }
    }
  }
  EXPECT_LE(maxSlope, kNoiseSlope);
  EXPECT_GT(maxSlope, 2.0);  // the bound is not wildly loose
}

// ---- scene-language builtins ----

TEST(Procedural, FbmAndTurbulenceValues) {
  Scene s = parse(
      "field N = noise(p)\n"
      "field N3 = noise(2*x, y, z + 1)\n"
      "field F = fbm(p, 3, 2, 0.5)\n"
      "field T = turbulence(p * 1.5, 4, 2.5, 0.6)\n");
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int i = 0; i < 200; ++i) {
    double x = u(rng), y = u(rng), z = u(rng);
    EXPECT_NEAR(fieldAt(s, "N", x, y, z), noise(x, y, z), 1e-12);
    EXPECT_NEAR(fieldAt(s, "N3", x, y, z), noise(2 * x, y, z + 1), 1e-12);
    double f = noise(x, y, z) + 0.5 * noise(2 * x, 2 * y, 2 * z) +
               0.25 * noise(4 * x, 4 * y, 4 * z);
    EXPECT_NEAR(fieldAt(s, "F", x, y, z), f, 1e-12);
    double t = 0, amp = 1, fr = 1.5;
    for (int o = 0; o < 4; ++o, amp *= 0.6, fr *= 2.5) t += amp * std::fabs(noise(fr * x, fr * y, fr * z));
    EXPECT_NEAR(fieldAt(s, "T", x, y, z), t, 1e-12);
  }
  // Hand-computed: at p = (3.14, 42, 7) one octave of fbm is the reference value.
  Scene one = parse("field F = fbm(p, 1, 2, 0.5)\n");
  EXPECT_NEAR(fieldAt(one, "F", 3.14, 42, 7), 0.13691995878400012, 1e-12);
  // Batch, interval and gradient come for free: check batch and intervals on fbm.
  Pts pts(500, 9, -2, 2);
  expectBatch(*s.dag, s.fields.at("F"), pts, 1e-5);
  expectBatch(*s.dag, s.fields.at("T"), pts, 1e-5);
  expectEnclosure(*s.dag, s.fields.at("F"), 21, 200, 5, 0.05);
  expectEnclosure(*s.dag, s.fields.at("T"), 22, 200, 5, 0.05);
}

TEST(Procedural, BiasAndGain) {
  Scene s = parse(
      "field B = bias(0.25, x)\n"
      "field G = gain(0.8, x)\n"
      "field H = bias(0.5, x)\n");
  // bias(b, t) = t^(ln b / ln 0.5): bias(0.25, t) = t^2; bias(b, 0.5) = b.
  for (double t : {0.0, 0.1, 0.5, 0.7, 1.0}) EXPECT_NEAR(fieldAt(s, "B", t, 0, 0), t * t, 1e-12);
  EXPECT_EQ(fieldAt(s, "B", -0.5, 0, 0), 0.0);  // t clamped to [0, 1]
  EXPECT_EQ(fieldAt(s, "B", 2.0, 0, 0), 1.0);
  EXPECT_NEAR(fieldAt(s, "H", 0.3, 0, 0), 0.3, 1e-12);  // bias(0.5, t) = t
  // gain(g, t) = t < 0.5 ? bias(1-g, 2t)/2 : 1 - bias(1-g, 2-2t)/2, e = ln 0.2 / ln 0.5
  const double e = std::log(0.2) / std::log(0.5);
  EXPECT_EQ(fieldAt(s, "G", 0, 0, 0), 0.0);
  EXPECT_EQ(fieldAt(s, "G", 1, 0, 0), 1.0);
  EXPECT_NEAR(fieldAt(s, "G", 0.5, 0, 0), 0.5, 1e-12);
  EXPECT_NEAR(fieldAt(s, "G", 0.2, 0, 0), std::pow(0.4, e) / 2, 1e-12);
  EXPECT_NEAR(fieldAt(s, "G", 0.9, 0, 0), 1 - std::pow(0.2, e) / 2, 1e-12);
  EXPECT_EQ(fieldAt(s, "G", -3, 0, 0), 0.0);
  EXPECT_EQ(fieldAt(s, "G", 3, 0, 0), 1.0);
  Pts pts(300, 4, -0.2, 1.2);
  expectBatch(*s.dag, s.fields.at("G"), pts, 1e-5);
  expectEnclosure(*s.dag, s.fields.at("G"), 5, 200, 1.5, 0.3);
}

TEST(Procedural, SolidTextures) {
  Scene s = parse(
      "field S = stripes(x, 3)\n"
      "field C = checker(p, 0.5)\n"
      "field W = wood(p, 8, 0.1)\n"
      "field M = marble(p, 2, 0.7)\n");
  EXPECT_NEAR(fieldAt(s, "S", 0, 0, 0), 0.5, 1e-12);
  EXPECT_NEAR(fieldAt(s, "S", 1.0 / 12, 0, 0), 1.0, 1e-12);  // sin(pi/2)
  EXPECT_NEAR(fieldAt(s, "S", 0.25, 0, 0), 0.0, 1e-12);      // sin(3pi/2)
  EXPECT_EQ(fieldAt(s, "C", 0.1, 0.1, 0.1), 0.0);
  EXPECT_EQ(fieldAt(s, "C", 0.6, 0.1, 0.1), 1.0);
  EXPECT_EQ(fieldAt(s, "C", 0.6, 0.6, 0.1), 0.0);
  EXPECT_EQ(fieldAt(s, "C", -0.1, 0.1, 0.1), 1.0);
  EXPECT_EQ(fieldAt(s, "C", -0.1, -0.1, -0.1), 1.0);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int i = 0; i < 200; ++i) {
    double x = u(rng), y = u(rng), z = u(rng);
    double g = 8 * (std::sqrt(x * x + y * y) + 0.1 * noise(x, y, z));
    EXPECT_NEAR(fieldAt(s, "W", x, y, z), g - std::floor(g), 1e-9);
    double t = 0;
    for (int o = 0; o < 4; ++o) {
      double f = std::ldexp(1.0, o);
      t += std::ldexp(1.0, -o) * std::fabs(noise(f * x, f * y, f * z));
    }
    EXPECT_NEAR(fieldAt(s, "M", x, y, z), 0.5 + 0.5 * std::sin(2 * M_PI * 2 * (x + 0.7 * t)), 1e-9);
  }
  expectEnclosure(*s.dag, s.fields.at("M"), 6, 200, 2, 0.05);
  expectEnclosure(*s.dag, s.fields.at("W"), 7, 200, 2, 0.05);
}

TEST(Procedural, RampAndLut) {
  Scene s = parse(
      "field R = ramp(x, 0.2, 0.6)\n"
      "field L = lut(x, [0, 1, 3], [2, 4, 0])\n"
      "field U = lut(x, [-1, 0, 2, 2.5], [0, 0.5, 0.6, 1])\n"
      "field K = lut(x, [0.5], [7])\n");
  EXPECT_EQ(fieldAt(s, "R", 0.1, 0, 0), 0.0);
  EXPECT_EQ(fieldAt(s, "R", 0.2, 0, 0), 0.0);
  EXPECT_NEAR(fieldAt(s, "R", 0.3, 0, 0), 0.25, 1e-12);
  EXPECT_EQ(fieldAt(s, "R", 0.6, 0, 0), 1.0);
  EXPECT_EQ(fieldAt(s, "R", 5, 0, 0), 1.0);
  // piecewise linear, clamped at the ends
  const double xs[] = {-1, 0, 0.25, 1, 2, 3, 4};
  const double ys[] = {2, 2, 2.5, 4, 2, 0, 0};
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(fieldAt(s, "L", xs[i], 0, 0), ys[i], 1e-12) << xs[i];
  EXPECT_NEAR(fieldAt(s, "U", -2, 0, 0), 0, 1e-12);
  EXPECT_NEAR(fieldAt(s, "U", -0.5, 0, 0), 0.25, 1e-12);
  EXPECT_NEAR(fieldAt(s, "U", 1, 0, 0), 0.55, 1e-12);
  EXPECT_NEAR(fieldAt(s, "U", 2.25, 0, 0), 0.8, 1e-12);
  EXPECT_NEAR(fieldAt(s, "U", 9, 0, 0), 1, 1e-12);
  EXPECT_EQ(fieldAt(s, "K", -5, 0, 0), 7.0);
  // A monotone table has exact intervals: [f(lo), f(hi)].
  Program pu = Program::compile(*s.dag, s.fields.at("U"));
  IntervalEvaluator iu(pu);
  Interval r = iu.eval({-0.5, 2.25}, {0, 0}, {0, 0});
  EXPECT_NEAR(r.lo, 0.25, 1e-12);
  EXPECT_NEAR(r.hi, 0.8, 1e-12);
  Program pr = Program::compile(*s.dag, s.fields.at("R"));
  IntervalEvaluator ir(pr);
  r = ir.eval({0.3, 0.4}, {0, 0}, {0, 0});
  EXPECT_NEAR(r.lo, 0.25, 1e-12);
  EXPECT_NEAR(r.hi, 0.5, 1e-12);
  // The non-monotone table is still enclosed, and batch/gradients agree.
  expectEnclosure(*s.dag, s.fields.at("L"), 8, 300, 4, 1.0);
  Pts pts(400, 10, -2, 4);
  expectBatch(*s.dag, s.fields.at("L"), pts, 1e-5);
  expectBatch(*s.dag, s.fields.at("U"), pts, 1e-5);
  Tape tape = Tape::compile(Program::compile(*s.dag, s.fields.at("L")));
  GradientEvaluator ge(tape);
  float x[3] = {0.5f, 2.f, 3.5f}, y[3] = {0, 0, 0}, z[3] = {0, 0, 0}, v[3], gx[3], gy[3], gz[3];
  ge.eval(x, y, z, v, gx, gy, gz, 3);
  EXPECT_NEAR(gx[0], 2.0, 1e-6);   // slope (4 - 2) / (1 - 0)
  EXPECT_NEAR(gx[1], -2.0, 1e-6);  // slope (0 - 4) / (3 - 1)
  EXPECT_NEAR(gx[2], 0.0, 1e-6);   // clamped
}

TEST(Procedural, Diagnostics) {
  EXPECT_DIAG("field F = lut(x, [0, y], [1, 2])\n", 1, 22, "a lut x value must be a constant");
  EXPECT_DIAG("field F = lut(x, [0, 1], [1, z])\n", 1, 30, "a lut y value must be a constant");
  EXPECT_DIAG("field F = lut(x, [0, 2, 2], [1, 2, 3])\n", 1, 25,
              "the lut x values must be strictly increasing");
  EXPECT_DIAG("field F = lut(x, [0, 2, 1], [1, 2, 3])\n", 1, 25, "(1 follows 2)");
  EXPECT_DIAG("field F = lut(x, [0, 1, 2],\n  [1, 2])\n", 2, 3,
              "the lut tables differ in length: 3 x values and 2 y values");
  EXPECT_DIAG("field F = lut(x, 0.5, [1])\n", 1, 18, "argument 2 of 'lut' must be a list");
  EXPECT_DIAG("field F = lut(x, [], [])\n", 1, 18, "a lut table needs at least one entry");
  EXPECT_DIAG("field F = lut(x, [0])\n", 1, 11, "'lut' expects 3 arguments");
  EXPECT_DIAG("field F = ramp(x, 1, 1)\n", 1, 22, "the ramp needs lo < hi");
  EXPECT_DIAG("field F = ramp(x, y, 1)\n", 1, 19, "must be a constant expression");
  EXPECT_DIAG("field F = bias(1.5, x)\n", 1, 16, "must be between 0 and 1");
  EXPECT_DIAG("field F = gain(x, 0.5)\n", 1, 16, "must be a constant expression");
  EXPECT_DIAG("field F = fbm(p, 2.5, 2, 0.5)\n", 1, 18, "must be an integer from 1 to 32");
  EXPECT_DIAG("field F = turbulence(p, 3, 0, 0.5)\n", 1, 28, "must be positive");
  EXPECT_DIAG("field F = noise(x)\n", 1, 17, "must be a vec3 point, found scalar");
  EXPECT_DIAG("field F = noise(x, y)\n", 1, 11, "'noise' expects 1 argument");
  EXPECT_DIAG("field F = checker(p, 0)\n", 1, 22, "must be positive");
  EXPECT_DIAG("field F = wood(x, 8, 0.1)\n", 1, 16, "must be a vec3 point");
  EXPECT_DIAG("param gain = 1\nobject o { opacity = 1 }\n", 1, 7, "is a builtin");
}
