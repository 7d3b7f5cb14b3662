// The interval bisection on live fields (render/src/sample_schedule.h) and the adaptive
// anti-aliasing (render_image.cpp) against truth: a shell thinner than the step lying
// between two lattice points, a smooth field against a fine quadrature, and an image of
// hard edges against a brute-force reference of 256 stratified samples per pixel
// (RMSE <= E, 99th percentile <= 4 E), the same for any thread count.
#include "render/camera.h"
#include "render/integrator.h"
#include "render/live_source.h"
#include "support/render_settings.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace render;

TEST(Intervals, ThinShellBetweenLatticePointsIsFound) {
  // Delta = step = 0.01; a slab of opacity 0.5 (per Delta), 0.003 thick, between the
  // lattice points of a ray along z from -1 (samples at -1 + (k + 0.5) 0.01: ..., 0.005,
  // 0.015, ...): the fixed lattice misses it.
  auto sc = testsupport::scene(R"(
object slab { opacity = abs(z - 0.0095) < 0.0015 ? 0.5 : 0 }
render { sampling_distance = 0.01  bounds = (-1, -1, -1, 1, 1, 1) }
)");
  LiveSource src(sc);
  const dvec3 a(0.1, 0.2, -1), b(0.1, 0.2, 1);
  const double exact = std::log(2.0) * 0.003 / 0.01;
  const double fixed = -std::log(transmittance(src, a, b, 0.01));
  EXPECT_LT(fixed, 1e-6) << "the case must be one the fixed lattice misses";
  uint64_t n = 0;
  const double got = adaptiveOpticalDepth(src, a, b, 0.01, 1.0 / 255, true, &n);
  std::printf("thin shell: optical depth %.5f (exact %.5f), %llu samples\n", got, exact,
              (unsigned long long)n);
  // The edges are located to a 1/16 of the step: each costs at most half of that.
  EXPECT_NEAR(got, exact, 2 * 0.5 * std::log(2.0) * (0.01 / 16) / 0.01);
  EXPECT_GT(got, 0.5 * exact);
}

TEST(Intervals, SmoothFieldMatchesAFineQuadrature) {
  auto sc = testsupport::scene(R"(
object blob { opacity = 0.8 * exp(-8 * (x*x + y*y + z*z)) }
render { sampling_distance = 0.01  bounds = (-1, -1, -1, 1, 1, 1) }
)");
  LiveSource src(sc);
  const dvec3 a(-1, 0.1, -0.3), b(1, -0.2, 0.4);
  // The fine reference: the fixed lattice at a hundredth of the step.
  const double ref = -std::log(transmittance(src, a, b, 0.0001));
  uint64_t n = 0;
  const double got = adaptiveOpticalDepth(src, a, b, 0.01, 1.0 / 255, true, &n);
  std::printf("smooth blob: optical depth %.6f (reference %.6f), %llu samples\n", got, ref,
              (unsigned long long)n);
  EXPECT_NEAR(got, ref, 1e-3 * ref);
}

namespace {

// A hard-edged disc-like ball and a checkered slab: flat emission-absorption, so the
// image is geometry only.
field::Scene edges() {
  return testsupport::scene(R"(
object ball { opacity = length(p - vec3(0.1, 0.05, 0)) < 0.37 ? 1 : 0  red = 1  green = 0.3  blue = 0.1 }
object slab { opacity = abs(z + 0.5) < 0.05 && abs(x) < 0.9 && abs(y) < 0.9 ? 0.6 : 0
  red = mod(floor(6 * x) + floor(6 * y), 2)  green = 0.5  blue = 1 }
scene = union(ball, slab)
camera { eye = (0, 0, 2.5)  look_at = (0, 0, 0)  up = (0, 1, 0)  fov = 45 }
render { sampling_distance = 0.01  bounds = (-1, -1, -1, 1, 1, 1) }
)");
}

fileio::Image shot(const LiveSource& src, const field::Scene& sc, int spp, bool aa, double tol,
                   int threads) {
  IntegratorSettings s = testsupport::flatSettings(40, 40, 0, spp);
  s.adaptivePixels = aa;
  s.tolerance = tol;
  s.threads = threads;
  return renderImage(src, cameraFromScene(sc, 40, 40), s);
}

// RMSE and 99th percentile of the per-pixel error (max over premultiplied RGBA).
void errors(const fileio::Image& a, const fileio::Image& b, double& rmse, double& p99) {
  std::vector<double> e;
  double sum = 0;
  for (size_t i = 0; i < a.rgba.size(); i += 4) {
    double worst = 0;
    for (int k = 0; k < 4; ++k) {
      const double d = double(a.rgba[i + k]) - b.rgba[i + k];
      sum += d * d;
      worst = std::max(worst, std::abs(d));
    }
    e.push_back(worst);
  }
  rmse = std::sqrt(sum / a.rgba.size());
  std::sort(e.begin(), e.end());
  p99 = e[size_t(0.99 * (e.size() - 1))];
}

}  // namespace

TEST(AntiAliasing, ToleranceIsHonouredOnHardEdges) {
  auto sc = edges();
  LiveSource src(sc);
  const double E = 0.01;
  const fileio::Image ref = shot(src, sc, 256, false, E, 2);  // 16 x 16 strata per pixel
  const fileio::Image one = shot(src, sc, 1, false, E, 2);
  const fileio::Image aa = shot(src, sc, 1, true, E, 2);
  double r1, p1, ra, pa;
  errors(one, ref, r1, p1);
  errors(aa, ref, ra, pa);
  std::printf("hard edges, 40x40: 1 spp RMSE %.4f p99 %.4f; --anti-alias %.2g: RMSE %.4f p99 %.4f\n",
              r1, p1, E, ra, pa);
  EXPECT_GT(r1, E) << "the case must need anti-aliasing";
  EXPECT_LE(ra, E);
  EXPECT_LE(pa, 4 * E);
}

TEST(AntiAliasing, SameImageForAnyThreadCount) {
  auto sc = edges();
  LiveSource src(sc);
  const fileio::Image one = shot(src, sc, 1, true, 1.0 / 255, 1);
  const fileio::Image two = shot(src, sc, 1, true, 1.0 / 255, 2);
  EXPECT_EQ(one.rgba, two.rgba);
}
