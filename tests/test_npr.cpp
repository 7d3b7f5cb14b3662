// Tuple transfer functions: tapes with extra inputs (Op::Var) and the scene's
// npr { ... } block, (o, r, g, b) = npr(p, O, R, G, B, L).
#include "field/batch_eval.h"
#include "field/dag.h"
#include "field/gradient_eval.h"
#include "field/program.h"
#include "field/scene.h"
#include "field/tape.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

using namespace field;

TEST(Var, TapesWithExtraInputsMatchTheReference) {
  Dag d;
  // Mixes vars with p, with immediates and fusions around them, reusing registers.
  NodeId v0 = d.var(0), v2 = d.var(2);
  NodeId f = d.add(d.mul(v0, d.x()), d.make(Op::Sin, d.add(v2, d.constant(0.5))));
  f = d.add(f, d.mul(d.sub(d.y(), v0), d.sub(d.y(), v0)));
  f = d.max(f, d.mul(v2, d.z()));
  Program prog = Program::compile(d, f);
  Tape tape = Tape::compile(prog);
  EXPECT_EQ(tape.numVars(), 3);
  BatchEvaluator be(tape);
  const size_t n = 700;  // several blocks
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-2, 2);
  std::vector<float> x(n), y(n), z(n), a(n), b(n), c(n), out(n);
  for (size_t i = 0; i < n; ++i) {
    x[i] = u(rng); y[i] = u(rng); z[i] = u(rng);
    a[i] = u(rng); b[i] = u(rng); c[i] = u(rng);
  }
  const float* vars[3] = {a.data(), b.data(), c.data()};
  be.evalWithVars(x.data(), y.data(), z.data(), vars, out.data(), n);
  for (size_t i = 0; i < n; ++i) {
    std::vector<double> vv = {a[i], b[i], c[i]};
    EXPECT_NEAR(out[i], d.evalReference(f, x[i], y[i], z[i], &vv), 1e-4) << i;
  }
  EXPECT_THROW(be.eval(x.data(), y.data(), z.data(), out.data(), n), std::logic_error);
  EXPECT_THROW(GradientEvaluator ge(tape), std::logic_error);
  // A tape without vars has none.
  EXPECT_EQ(Tape::compile(Program::compile(d, d.x())).numVars(), 0);
}

TEST(Npr, TheBlockSeesTheTupleAndTheIllumination) {
  Scene s = parseScene("n.cvg",
                       "object o { opacity = 0.5  red = 1 }\n"
                       "npr { red = R * (L > 0.5 ? 1 : 0.3)  opacity = O * (0.5 + 0.5 * step(0, x)) }\n");
  ASSERT_TRUE(s.npr.enabled);
  const Dag& d = *s.dag;
  std::vector<double> lit = {0.9, 0.4, 0.8, 0.6, 0.2};  // L, O, R, G, B
  std::vector<double> dark = {0.1, 0.4, 0.8, 0.6, 0.2};
  EXPECT_NEAR(d.evalReference(s.npr.red, 0, 0, 0, &lit), 0.8, 1e-12);
  EXPECT_NEAR(d.evalReference(s.npr.red, 0, 0, 0, &dark), 0.24, 1e-12);
  EXPECT_NEAR(d.evalReference(s.npr.opacity, -1, 0, 0, &lit), 0.2, 1e-12);
  EXPECT_NEAR(d.evalReference(s.npr.opacity, 1, 0, 0, &lit), 0.4, 1e-12);
  // unset outputs are the identity
  EXPECT_NEAR(d.evalReference(s.npr.green, 0, 0, 0, &lit), 0.6, 1e-12);
  EXPECT_NEAR(d.evalReference(s.npr.blue, 0, 0, 0, &lit), 0.2, 1e-12);
  Scene plain = parseScene("p.cvg", "object o { opacity = 0.5 }\n");
  EXPECT_FALSE(plain.npr.enabled);
  auto expectError = [](const std::string& text, const std::string& needle) {
    try {
      parseScene("e.cvg", "object o { opacity = 1 }\n" + text);
      ADD_FAILURE() << text;
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expectError("npr { rde = 1 }\n", "e.cvg:2:7: error: unknown npr key 'rde'");
  expectError("npr { red = p }\n", "must be a scalar");
  expectError("field f = L\n", "unknown name 'L'");  // only inside npr
  expectError("npr { red = 1 }\nnpr { blue = 1 }\n", "npr");
}
