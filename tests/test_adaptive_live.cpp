// The interval bisection on live fields (render/src/sample_schedule.h) and the adaptive
// anti-aliasing (render_image.cpp) against truth: a shell thinner than the step lying
// between two lattice points, a smooth field against a fine quadrature, an opaque slab's
// corner clipped by grazing rays against its exact transmittance, an opaque striped
// floor shaded where each ray enters it, a colour varying along a piece the opacity
// test accepts against a fine lattice, and an image of hard edges against a
// brute-force reference of 256 stratified samples per pixel (RMSE <= E, 99th
// percentile <= 4 E), the same for any thread count.
#include "render/camera.h"
#include "render/integrator.h"
#include "render/live_source.h"
#include "render/npr.h"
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

TEST(Intervals, AnOpaqueSlabsCornerClippedAtGrazingIncidenceIsFound) {
  // smoke.cvg's floor seen at its far edge: an opaque slab (opacity 1, the largest
  // optical depth, -ln 1e-6 per Delta) whose top face a grazing ray enters and whose end
  // face z = -1 it leaves after a chord of Delta/8 .. Delta/2. The bisection's pieces
  // next to the chord straddle one face each, so both are undecided; accepting them at
  // their midpoints as "loose" bounds (right for noise) misses the chord, an error of up
  // to 0.8 in 1 - T. Every chord is at least two of the finest pieces (Delta/16).
  auto sc = testsupport::scene(R"(
object ground { opacity = abs(y) <= 0.03 && z >= -1 ? 1 : 0 }
render { sampling_distance = 0.01  bounds = (-1.5, -1.5, -1.5, 1.5, 1.5, 1.5) }
)");
  LiveSource src(sc);
  const double delta = 0.01, tauMax = -std::log(1e-6), slope = 0.05;
  const dvec3 dir = normalize(dvec3(0, -slope, -1));
  double worst = 0, worstChord = 0;
  int n = 0;
  for (int i = 0; i < 400; ++i) {
    const double along = delta * (0.125 + 0.375 * i / 399.0);  // z distance to the end face
    const dvec3 entry(0.01 * (i % 7), 0.03, -1 + along);
    const double chord = along * std::sqrt(1 + slope * slope);
    // Rays starting at different offsets: the chord falls anywhere in the lattice pieces.
    const dvec3 a = entry - dir * (0.3 + 0.0013 * i), b = entry + dir * 0.3;
    const double got = std::exp(-adaptiveOpticalDepth(src, a, b, delta, 1.0 / 255, true));
    const double exact = std::exp(-tauMax * chord / delta);
    if (std::fabs(got - exact) > worst) worst = std::fabs(got - exact), worstChord = chord;
    ++n;
  }
  std::printf("grazing slab corner: %d rays, largest transmittance error %.3f (chord %.5f)\n", n,
              worst, worstChord);
  // A chord of Delta/8 is two finest pieces; each sample stands for Delta/16, so the
  // transmittance is right to within one such sample's absorption on either end.
  EXPECT_LT(worst, 0.3) << "chord " << worstChord;
}

TEST(Intervals, AnOpaqueSurfaceIsShadedWhereTheRayEntersIt) {
  // smoke.cvg's checker floor, seen obliquely: an opaque slab (opacity 1) finely striped
  // across the rays' direction. An opaque sample stands for a piece of ray of up to a
  // step behind the face; shaded at the sample, a pixel near a stripe's edge takes the
  // colour from across the edge. Flat shading: a pixel's red is the red where it is
  // shaded, so it must be the red where its ray meets the face y = 0.03 (exact here).
  auto sc = testsupport::scene(R"(
object ground { opacity = abs(y) <= 0.03 && abs(x) < 0.9 && abs(z) < 0.9 ? 1 : 0
  red = mod(floor(200 * z), 2)  green = 0.5  blue = 0.5 }
camera { eye = (0, 1.2, 2.2)  look_at = (0, 0, 0)  up = (0, 1, 0)  fov = 50 }
render { sampling_distance = 0.01  bounds = (-1, -1, -1, 1, 1, 1) }
)");
  LiveSource src(sc);
  const int W = 96, H = 96;
  const Camera cam = cameraFromScene(sc, W, H);
  for (Stepping stepping : {Stepping::Adaptive, Stepping::Fixed}) {
    IntegratorSettings s = testsupport::flatSettings(W, H, 0.01);
    s.stepping = stepping;
    const fileio::Image img = renderImage(src, cam, s);
    int floorPixels = 0, wrong = 0;
    for (int py = 0; py < H; ++py)
      for (int px = 0; px < W; ++px) {
        const Ray r = cam.ray(px + 0.5, py + 0.5);
        if (!(r.dir.y < 0)) continue;
        const double t = (0.03 - r.origin.y) / r.dir.y;
        const dvec3 hit = r.origin + t * r.dir;
        if (!(std::abs(hit.x) < 0.89 && std::abs(hit.z) < 0.89)) continue;  // the top face
        const double zs = 200 * hit.z;
        if (std::abs(zs - std::round(zs)) < 4e-3) continue;  // within 2e-5 of an edge
        const double red = std::fmod(std::floor(zs), 2.0) == 0 ? 0.0 : 1.0;
        const float* p = &img.rgba[4 * (size_t(py) * W + px)];
        ++floorPixels;
        if (std::abs(p[0] - red) > 0.25 || std::abs(p[3] - 1.f) > 0.01f) ++wrong;
      }
    std::printf("%s: %d of %d floor pixels shaded across a stripe's edge\n",
                stepping == Stepping::Fixed ? "fixed lattice" : "bisection", wrong, floorPixels);
    EXPECT_GT(floorPixels, 1000);
    EXPECT_EQ(wrong, 0);
  }
}

TEST(Intervals, ColourVaryingAlongAnAcceptedPieceIsRefined) {
  // A slab of constant opacity: its bounds are exact, so the opacity test accepts whole
  // pieces of the step, one midpoint each. Its colour turns over twice a step along the
  // rays, which one point per piece cannot integrate; the shading's error estimate
  // (shading_refinement.cpp) halves those pieces until the colour is within the budget.
  // Flat shading (dvr), an npr block that thresholds the colour (npr's own loop), and
  // one that thresholds the opacity, each against the fixed lattice at 1/64 of the step.
  const std::string slab = R"(
object slab { opacity = abs(z) < 0.05 && abs(x) < 0.5 && abs(y) < 0.5 ? 0.3 : 0
  red = 0.5 + 0.5 * sin(600 * z + 6 * x)  green = 0.5 + 0.5 * cos(600 * z - 4 * y)  blue = 0.5 }
camera { eye = (0.2, 0.1, 2)  look_at = (0, 0, 0)  up = (0, 1, 0)  fov = 25 }
render { sampling_distance = 0.01  bounds = (-0.6, -0.6, -0.6, 0.6, 0.6, 0.6) }
)";
  // npr 2: npr's opacity thresholds too (opaque where red > 0.8, else 0.1): where the
  // ray turns opaque inside a piece, its alpha is refined with its colour.
  for (int npr : {0, 1, 2}) {
    const char* block[] = {"", "npr { opacity = O  red = R > 0.5 ? 1 : 0  green = G  blue = B }\n",
                           "npr { opacity = R > 0.8 ? 1 : 0.1  red = R  green = G  blue = B }\n"};
    std::string sl = slab;
    if (npr == 2) {  // red turns over once in 4 steps: the opaque stretches are a step long
      const size_t at = sl.find("600 * z + 6 * x");
      sl.replace(at, 3, "150");
    }
    auto sc = testsupport::scene(sl + block[npr]);
    LiveSource src(sc);
    const int W = 24, H = 24;
    const Camera cam = cameraFromScene(sc, W, H);
    IntegratorSettings rs = testsupport::flatSettings(W, H, 0.01 / 64);
    rs.stepping = Stepping::Fixed;
    IntegratorSettings s = testsupport::flatSettings(W, H, 0);
    if (npr) rs.npr = s.npr = NprProgram::compile(sc, src.origin());
    ASSERT_EQ(bool(s.npr), npr > 0);
    const fileio::Image ref = renderImage(src, cam, rs), img = renderImage(src, cam, s);
    double sum = 0, worst = 0;
    int n = 0;
    for (size_t i = 0; i < img.rgba.size(); i += 4)
      for (int k = 0; k < 3; ++k) {
        const double d = double(img.rgba[i + k]) - ref.rgba[i + k];
        sum += d * d;
        worst = std::max(worst, std::abs(d));
        ++n;
      }
    const double rmse = std::sqrt(sum / n);
    std::printf("colour along accepted pieces%s: RMSE %.5f, max %.5f (E = %.5f)\n",
                npr == 1 ? " (npr)" : npr == 2 ? " (npr opacity)" : "", rmse, worst, 1.0 / 255);
    if (npr == 0) {
      EXPECT_LE(rmse, 1.0 / 255);  // 0.1506 with one point per piece
      EXPECT_LE(worst, 4.0 / 255);
    } else if (npr == 1) {
      // A thresholded colour is a step function along the ray: each of its ~20
      // crossings leaves up to a finest piece's share (npr's: step/256) unresolved, and
      // the embedded rule's three points can agree across a crossing by chance.
      // Measured: 0.176 with one point per piece, 0.0098 refined to step/16 with halved
      // budgets, 0.0087 to step/256 with the alpha: within 4 E, not E.
      EXPECT_LE(rmse, 4.0 / 255);
    } else {
      // Measured: 0.214 with the colour alone refined, 0.029 with the alpha too. Not
      // within E: the three-point estimate is fooled where the colour, fast along the
      // ray, happens to agree at the points while the opaque entry lies between them.
      EXPECT_LE(rmse, 0.06);
    }
  }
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

namespace {

// A torus whose opacity rises from 0 to 1 over 0.02 (two steps) and then stays 1: a
// soft shell around an opaque core, lit obliquely (fig1b's torus, plain colours).
field::Scene softShellTorus() {
  return testsupport::scene(R"(
field d = sqrt((sqrt(x*x + z*z) - 0.6)^2 + y*y) - 0.25
object torus { opacity = clamp(-d / 0.02, 0, 1)  red = 0.9  green = 0.6  blue = 0.3  geometry = -d  specular = 0.3  shininess = 25 }
camera { eye = (0, 1.5, 1.8)  look_at = (0, -0.05, 0)  fov = 40 }
light directional { direction = (-1, -1.5, -0.8) }
render { sampling_distance = 0.01  bounds = (-0.9, -0.3, -0.9, 0.9, 0.3, 0.9) }
)");
}

struct Errors {
  double rmse = 0, p99 = 0;  // RGB RMSE; 99th percentile of a pixel's largest RGBA error
};
Errors errorsOf(const fileio::Image& a, const fileio::Image& b) {
  Errors e;
  std::vector<double> pixel(a.rgba.size() / 4, 0.0);
  for (size_t i = 0; i < a.rgba.size(); ++i) {
    const double d = std::fabs(double(a.rgba[i]) - double(b.rgba[i]));
    if (i % 4 != 3) e.rmse += d * d;
    pixel[i / 4] = std::max(pixel[i / 4], d);
  }
  e.rmse = std::sqrt(e.rmse / double(pixel.size() * 3));
  std::sort(pixel.begin(), pixel.end());
  e.p99 = pixel[size_t(0.99 * double(pixel.size() - 1))];
  return e;
}

fileio::Image litShot(const field::Scene& sc, int n, bool exactShadows, double fixedStep) {
  LiveSource src(sc);
  IntegratorSettings s;
  s.width = s.height = n;
  s.lights = lightsFromScene(sc);
  s.shadowCache = !exactShadows;
  if (fixedStep > 0) {
    s.stepping = Stepping::Fixed;
    s.step = fixedStep;
  }
  s.threads = 2;
  return renderImage(src, cameraFromScene(sc, n, n), s);
}

}  // namespace

// An opaque sample's shadow ray starts where it leaves the opaque core, found by
// bisection: starting at the probe a step out skipped up to a step of the soft shell
// beyond it, the surface's own self-shadow (fig1b: RMSE 0.0104 -> 0.0034 against a
// lattice of a sixteenth of the step). Default adaptive render against that brute-force
// reference, both with exact shadow rays: RMSE <= E and 99th percentile <= 4 E.
TEST(Intervals, ASoftShellsSelfShadowMatchesABruteForceReference) {
  const field::Scene sc = softShellTorus();
  const double E = 1.0 / 255;
  const Errors e = errorsOf(litShot(sc, 48, true, 0), litShot(sc, 48, true, 0.01 / 16));
  std::printf("soft shell, adaptive vs step/16: RMSE %.5f, p99 %.5f (E = %.5f)\n", e.rmse, e.p99, E);
  EXPECT_LE(e.rmse, E);
  EXPECT_LE(e.p99, 4 * E);
}

// The light cache is inside the tolerance: a sample whose cached transmittance could
// cost its pixel more than E / 2 gets its own shadow ray (the spread alone, 0.3,
// let the soft shell's samples interpolate between dark core vertices and lit ones).
TEST(Intervals, TheLightCacheStaysWithinTheTolerance) {
  const field::Scene sc = softShellTorus();
  const double E = 1.0 / 255;
  const Errors e = errorsOf(litShot(sc, 48, false, 0), litShot(sc, 48, true, 0));
  std::printf("soft shell, light cache vs exact shadow rays: RMSE %.5f, p99 %.5f (E = %.5f)\n",
              e.rmse, e.p99, E);
  EXPECT_LE(e.rmse, E / 2);
  EXPECT_LE(e.p99, E);
}
