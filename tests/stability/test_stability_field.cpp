// Numerical stability on hard cases of the live fields (no OpenVDB; built into
// fieldvol_tests). Each test states what could go wrong and bounds it, rather than only
// checking that nothing crashes. The grid cases are in test_stability_vdb.cpp and
// test_far_from_origin_vdb.cpp; the list is in README.md here.
#include "field/batch_eval.h"
#include "field/gradient_eval.h"
#include "field/program.h"
#include "field/sampling.h"
#include "field/scene.h"
#include "field/tape.h"
#include "render/camera.h"
#include "render/integrator.h"
#include "render/live_source.h"

#include <gtest/gtest.h>

#include "support/render_settings.h"

#include <cmath>
#include <cstdio>

using namespace render;

namespace {

IntegratorSettings basic(int w, double step, int spp) {
  IntegratorSettings s;
  s.width = s.height = w;
  s.step = step;
  s.spp = spp;
  s.shadows = false;
  s.lights = {LightDesc()};
  return s;
}

double meanAlpha(const fileio::Image& img) {
  double a = 0;
  for (size_t i = 3; i < img.rgba.size(); i += 4) a += img.rgba[i];
  return a / (img.rgba.size() / 4);
}


}  // namespace

// Risk: the correction 1 - (1 - O)^(delta/Delta) loses precision or goes non-monotone
// at O near 0 or 1 and for extreme step ratios (pow of a number near 1).
TEST(Stability, OpacityCorrectionIsMonotoneAndFiniteOverExtremes) {
  const double Delta = 0.01;
  const double Os[] = {0.0, 1e-8, 1e-4, 0.5, 1 - 1e-7, 1.0};
  const double ratios[] = {1e-6, 1e-4, 1e-2, 0.5, 1, 2, 10, 100};
  for (double O : Os) {
    double prev = -1;
    for (double r : ratios) {
      double c = field::correctOpacity(O, r * Delta, Delta);
      ASSERT_TRUE(std::isfinite(c));
      ASSERT_GE(c, prev) << "not monotone in the step at O=" << O;  // longer step, more opacity
      prev = c;
      if (O > 0 && O < 1) {
        // closed form through logs in long double
        long double ref = -std::expm1l((long double)r * std::log1pl(-(long double)O));
        EXPECT_NEAR(c, double(ref), 1e-15 + 1e-12 * double(ref));
      }
    }
  }
  // Tiny O with a tiny step: the naive 1 - pow(1 - O, r) cancels to 0; ours keeps it.
  EXPECT_NEAR(field::correctOpacity(1e-8, 1e-6 * Delta, Delta), 1e-14, 1e-20);
}

// Risk: shells thinner than the step vanish at coarse steps or alias into rings; with
// the jittered first sample and the correction, the expected opacity is unchanged.
TEST(Stability, ThinShellsKeepTheirOpacityAcrossSteps) {
  field::Scene sc = field::loadScene(FIELDVOL_SOURCE_DIR "/data/scenes/fig1a.cvg");
  LiveSource src(sc);
  const field::Camera& c = sc.camera;
  Camera cam({c.eye.x, c.eye.y, c.eye.z}, {c.lookAt.x, c.lookAt.y, c.lookAt.z},
             {c.up.x, c.up.y, c.up.z}, c.fov, 48, 48);
  const double Delta = sc.render.samplingDistance;
  fileio::Image fine = renderImage(src, cam, basic(48, Delta / 4, 16));
  double ref = meanAlpha(fine);
  ASSERT_GT(ref, 0.05);
  for (double f : {1.0, 2.0, 4.0}) {
    IntegratorSettings s = basic(48, Delta * f, 16);
    s.terminationAlpha = 1.0f;
    fileio::Image img = renderImage(src, cam, s);
    ASSERT_TRUE(testsupport::allFinite(img));
    double m = meanAlpha(img);
    // The correction is exact where opacity is constant over a step. A shell of
    // thickness w < step is hit with probability w/step and then counts with the
    // step's opacity, which under-estimates dense shells (O up to 1 here, w about
    // 0.7 Delta). Measured: -0.6% at Delta, -5% at 2 Delta, -19% at 4 Delta; bound:
    // 10% up to 2 Delta, 25% at 4 Delta. The shells never vanish.
    double tol = f <= 2 ? 0.10 : 0.25;
    std::printf("thin shells: mean alpha at %g Delta %.4f (fine %.4f, %+.1f%%)\n", f, m, ref,
                100 * (m - ref) / ref);
    EXPECT_NEAR(m, ref, tol * ref) << "step " << f << " Delta";
  }
}

// Risk: float coordinates around 1e5 have a spacing of about 0.008; a 0.01-radius
// object would be sampled on that lattice (a blocky cross) without the local frame.
TEST(Stability, SmallObjectFarFromTheOrigin) {
  const double C = 1e5;
  auto far = field::parseScene("far.cvg",
      "object ball { opacity = length(p - vec3(100000, 100000, 100000)) <= 0.01 ? 0.3 : 0 }\n"
      "render { sampling_distance = 0.0005  bounds = (99999.98, 99999.98, 99999.98, "
      "100000.02, 100000.02, 100000.02) }\n");
  auto near = field::parseScene("near.cvg",
      "object ball { opacity = length(p) <= 0.01 ? 0.3 : 0 }\n"
      "render { sampling_distance = 0.0005  bounds = (-0.02,-0.02,-0.02, 0.02,0.02,0.02) }\n");
  LiveSource sf(far), sn(near);
  Camera cf({C, C, C + 0.05}, {C, C, C}, {0, 1, 0}, 40, 32, 32);
  Camera cn({0, 0, 0.05}, {0, 0, 0}, {0, 1, 0}, 40, 32, 32);
  IntegratorSettings s = basic(32, 0.0005, 4);
  s.shading = false;
  fileio::Image a = renderImage(sf, cf, s), b = renderImage(sn, cn, s);
  double se = 0;
  for (size_t i = 3; i < a.rgba.size(); i += 4) se += (a.rgba[i] - b.rgba[i]) * (a.rgba[i] - b.rgba[i]);
  double rmse = std::sqrt(se / (a.rgba.size() / 4));
  EXPECT_GT(meanAlpha(b), 0.05);
  EXPECT_LT(rmse, 0.02) << "the far ball must render as the ball at the origin does";
}

// Risk: normalising a zero or denormal gradient gives NaN normals and NaN pixels.
TEST(Stability, ZeroAndTinyGradientsGiveFiniteShading) {
  for (const char* geo : {"0", "1e-30 * x", "1e-20 * (x + y)", "floor(10 * x)"}) {
    std::string text = std::string("object o { opacity = length(p) < 0.5 ? 0.2 : 0  geometry = ") + geo +
                       " }\nrender { sampling_distance = 0.01  bounds = (-0.5,-0.5,-0.5, 0.5,0.5,0.5) }\n";
    auto sc = field::parseScene("g.cvg", text);
    LiveSource src(sc);
    Camera cam({0, 0, 2}, {0, 0, 0}, {0, 1, 0}, 40, 16, 16);
    IntegratorSettings s = basic(16, 0.01, 1);
    s.shadows = true;
    fileio::Image img = renderImage(src, cam, s);
    EXPECT_TRUE(testsupport::allFinite(img)) << geo;
    EXPECT_GT(meanAlpha(img), 0.1) << geo;
  }
}

// Risk: a discontinuous field (floor/mod stripes) makes gradients and intervals
// misbehave at the jumps; values must stay exact and gradients finite and zero.
TEST(Stability, DiscontinuousStripes) {
  field::Dag d;
  field::NodeId f = d.make(field::Op::Mod, d.make(field::Op::Floor, d.mul(d.constant(30), d.y())),
                           d.constant(2));
  field::Tape t = field::Tape::compile(field::Program::compile(d, f));
  field::GradientEvaluator ge(t);
  float x[4] = {0, 0, 0, 0}, y[4] = {0.f, 1.f / 30, 0.0499f, 0.0334f}, z[4] = {0, 0, 0, 0};
  float v[4], gx[4], gy[4], gz[4];
  ge.eval(x, y, z, v, gx, gy, gz, 4);
  for (int i = 0; i < 4; ++i) {
    EXPECT_DOUBLE_EQ(v[i], d.evalReference(f, x[i], y[i], z[i]));
    EXPECT_EQ(gy[i], 0.f);
  }
}
