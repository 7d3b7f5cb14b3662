// Volume ray tracing in the shared integrator (section 4.3): Snell's law and total
// internal reflection (the helpers and images), energy of reflected plus transmitted
// light, ray-tree depth control, shadows on secondary rays, and the render-block keys.
#include "field/scene.h"
#include "field/spatial_object.h"
#include "render/camera.h"
#include "render/integrator.h"
#include "render/live_source.h"
#include "render/scene_setup.h"

#include <gtest/gtest.h>

#include "support/render_settings.h"

#include <chrono>
#include <cmath>
#include <string>

using namespace render;

namespace {

using testsupport::scene;

IntegratorSettings flatRt(int w, int h, double step, int maxDepth) {
  IntegratorSettings s = testsupport::flatSettings(w, h, step);
  s.terminationAlpha = 0.999;
  s.maxDepth = maxDepth;
  s.minContribution = 0;
  return s;
}

const double kDeg = M_PI / 180;

}  // namespace

TEST(RayTrace, SnellHelperObeysTheSineLawAndIsReversible) {
  const dvec3 n(0, 0, 1);
  for (double deg : {0.0, 10.0, 30.0, 60.0, 85.0}) {
    dvec3 d(std::sin(deg * kDeg), 0, -std::cos(deg * kDeg));
    for (dvec3 nn : {n, -n}) {  // either orientation of the normal
      dvec3 t;
      ASSERT_TRUE(refractDirection(d, nn, 1.0, 1.5, t));
      EXPECT_NEAR(glm::length(t), 1.0, 1e-12);
      double sinT = std::sqrt(t.x * t.x + t.y * t.y);
      EXPECT_NEAR(1.0 * std::sin(deg * kDeg), 1.5 * sinT, 1e-12) << deg;
      EXPECT_LT(t.z, 0);     // goes on through the boundary
      EXPECT_GE(t.x, 0);     // on the other side of the normal, in the plane of incidence
      EXPECT_EQ(t.y, 0);
      dvec3 back;  // leaving the medium again restores the direction
      ASSERT_TRUE(refractDirection(t, nn, 1.5, 1.0, back));
      EXPECT_NEAR(glm::length(back - d), 0, 1e-12);
    }
  }
  dvec3 same;
  ASSERT_TRUE(refractDirection(glm::normalize(dvec3(0.3, 0.2, -1)), n, 1.3, 1.3, same));
  EXPECT_NEAR(glm::length(same - glm::normalize(dvec3(0.3, 0.2, -1))), 0, 1e-12);
}

TEST(RayTrace, TotalInternalReflectionBeyondTheCriticalAngle) {
  const double crit = std::asin(1 / 1.5);  // 41.81 degrees
  const dvec3 n(0, 0, 1);
  dvec3 out;
  dvec3 below(std::sin(crit - 0.01), 0, -std::cos(crit - 0.01));
  EXPECT_TRUE(refractDirection(below, n, 1.5, 1.0, out));
  EXPECT_NEAR(out.x, std::sin(crit - 0.01) * 1.5, 1e-12);
  for (double a : {crit + 0.01, 60 * kDeg, 89 * kDeg}) {
    dvec3 d(std::sin(a), 0, -std::cos(a));
    ASSERT_FALSE(refractDirection(d, n, 1.5, 1.0, out)) << a;
    EXPECT_NEAR(glm::length(out - dvec3(d.x, 0, -d.z)), 0, 1e-12);  // the mirror direction
  }
  EXPECT_NEAR(glm::length(reflectDirection(dvec3(0.6, 0, -0.8), n) - dvec3(0.6, 0, 0.8)), 0, 1e-12);
}

// A glass slab |z| <= 0.25 (ior 1.5, refraction 1, nearly transparent) in front of a
// marker plane whose red channel encodes x (green = 1) where the ray met the plane (the
// sample read lies up to a step deeper: red is corrected along the 30-degree direction,
// which rays leaving the slab have again). The centre pixel's ray comes in
// at 30 degrees through the origin; where it hits the marker gives the lateral offset
// t (tan(thi) - tan(tht)) = t sin(thi - tht) / (cos(tht) cos(thi)), the same for two
// marker depths (the exit direction is parallel to the entry direction).
static double markerX(double markerZ, int maxDepth, double ior, double step = 0.0025) {
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "object glass { opacity = abs(z) <= 0.25 && abs(x) < 1.9 ? 0.0002 : 0\n"
                "  red = 0  green = 0  blue = 0  refraction = 1  ior = %g  geometry = -abs(z) }\n"
                "object marker { opacity = z <= %g && z >= %g ? 1 : 0\n"
                "  red = (x - (%g - z) * %.12g + 2) / 4  green = 1  blue = 0 }\n"
                "render { sampling_distance = 0.01  bounds = (-2,-2,%g, 2,2,0.3) }\n",
                ior, markerZ, markerZ - 0.1, markerZ, std::tan(30 * kDeg), markerZ - 0.12);
  auto sc = scene(buf);
  LiveSource src(sc);
  const double th = 30 * kDeg;
  dvec3 eye(-3 * std::sin(th), 0, 3 * std::cos(th));
  Camera cam(eye, {0, 0, 0}, {0, 1, 0}, 1.0, 9, 9);
  fileio::Image img = renderImage(src, cam, flatRt(9, 9, step, maxDepth));
  const float* p = img.px(4, 4);
  EXPECT_GT(p[1], 0.9f);  // the marker was hit (green = 1 times the glass' transmittance)
  return 4.0 * p[0] / p[1] - 2.0;
}

TEST(RayTrace, SnellOnAHomogeneousSlabShiftsTheViewLaterally) {
  const double th = 30 * kDeg, tt = std::asin(std::sin(th) / 1.5), t = 0.5;
  const double shift = t * std::sin(th - tt) / (std::cos(tt) * std::cos(th));  // 0.1119
  for (double mz : {-1.0, -1.5}) {
    const double straight = -mz * std::tan(th);
    EXPECT_NEAR(markerX(mz, 0, 1.5), straight, 0.004) << "no ray tracing: straight line";
    EXPECT_NEAR(markerX(mz, 3, 1.0), straight, 0.004) << "ior 1: nothing bends";
    // (The bends happen at the surfaces, RefractionBendsAtTheSurfaceNotAtTheSample
    // below; the tolerance is the one of the straight rays.)
    EXPECT_NEAR(markerX(mz, 3, 1.5), straight - shift, 0.004) << "marker at z = " << mz;
  }
}

// The bends happen where the ray crosses the surface, found by bisection between the
// sample in matter and the empty one before it (entering) or after it (leaving), not at
// the sample itself, up to a step behind the surface. With the bends at the samples,
// these coarse steps (0.5 / step = 8 to 21 samples across the slab) put the marker hit
// 0.0031 to 0.0063 off (measured); at the surface it is within 1e-5.
TEST(RayTrace, RefractionBendsAtTheSurfaceNotAtTheSample) {
  const double th = 30 * kDeg, tt = std::asin(std::sin(th) / 1.5), t = 0.5;
  const double shift = t * std::sin(th - tt) / (std::cos(tt) * std::cos(th));
  const double straight = std::tan(th);  // marker at z = -1
  for (double step : {0.0237, 0.04, 0.05, 0.063})
    EXPECT_NEAR(markerX(-1.0, 3, 1.5, step), straight - shift, 0.0005) << "step " << step;
}

// A glass prism (a right triangle in xz): a ray coming straight down enters the top
// face without bending, meets the 45-degree face beyond the critical angle (41.8), is
// totally reflected towards -x, leaves through the vertical face x = -0.5 and sees the
// green wall at x = -1. Refracted out of the slanted face it would see the red floor.
TEST(RayTrace, TotalInternalReflectionInAPrismImage) {
  auto sc = scene(
      "field g = min(0.25 - z, (z - x + 0.25) / sqrt(2), x + 0.5)\n"
      "object prism { opacity = g >= 0 && abs(y) < 0.5 ? 0.0002 : 0\n"
      "  red = 0  green = 0  blue = 0  refraction = 1  ior = 1.5  geometry = g }\n"
      "object wall { opacity = x <= -1 && x >= -1.1 ? 1 : 0  red = 0  green = 1  blue = 0 }\n"
      "object ground { opacity = z <= -1 && z >= -1.1 && x > -0.9 ? 1 : 0  red = 1  green = 0  blue = 0 }\n"
      "render { sampling_distance = 0.01  bounds = (-1.2,-1,-1.2, 1,1,0.3) }\n");
  LiveSource src(sc);
  Camera cam({0, 0, 3}, {0, 0, 0}, {1, 0, 0}, 1.0, 9, 9);
  RenderStats st;
  fileio::Image img = renderImage(src, cam, flatRt(9, 9, 0.0025, 4), &st);
  const float* p = img.px(4, 4);
  EXPECT_GT(p[1], 0.9f) << "the totally reflected ray sees the green wall";
  EXPECT_LT(p[0], 0.05f);
  EXPECT_GE(st.bends, 3u * 81u);  // enter, total reflection, leave: per pixel
  fileio::Image plain = renderImage(src, cam, flatRt(9, 9, 0.0025, 0));
  EXPECT_GT(plain.px(4, 4)[0], 0.9f) << "without ray tracing: straight down to the floor";
}

// Everything white and emitting (shading off, albedo 1): a mirror ball and a glass ball
// on a mirror floor under white fog. Reflected plus transmitted light never exceeds
// what came in: no channel may exceed alpha (what an opaque white emitter gives).
TEST(RayTrace, ReflectedPlusTransmittedNeverExceedsTheIncoming) {
  auto sc = scene(
      "object mirror { opacity = length(p - vec3(-0.4, 0, 0)) <= 0.3 ? 1 : 0\n"
      "  reflection = 1  geometry = -length(p - vec3(-0.4, 0, 0)) }\n"
      "object glass { opacity = length(p - vec3(0.4, 0, 0)) <= 0.3 ? 0.05 : 0\n"
      "  reflection = 0.3  refraction = 0.8  ior = 1.4  geometry = -length(p - vec3(0.4, 0, 0)) }\n"
      "object ground { opacity = y <= -0.3 && y >= -0.4 ? 1 : 0  reflection = 0.7  geometry = y }\n"
      "object fog { opacity = y > -0.3 && y < 0.2 && z < -0.5 ? 0.02 : 0 }\n"
      "render { sampling_distance = 0.01  bounds = (-1,-0.45,-1, 1,1,1) }\n");
  LiveSource src(sc);
  Camera cam({0, 0.6, 2.5}, {0, -0.1, 0}, {0, 1, 0}, 40, 32, 32);
  fileio::Image traced = renderImage(src, cam, flatRt(32, 32, 0.005, 4));
  fileio::Image plain = renderImage(src, cam, flatRt(32, 32, 0.005, 0));
  double diff = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      const float* p = traced.px(x, y);
      ASSERT_LE(p[3], 1.f);
      for (int k = 0; k < 3; ++k) {
        ASSERT_GE(p[k], 0.f);
        ASSERT_LE(p[k], p[3] + 1e-4f) << "pixel " << x << "," << y << " channel " << k;
      }
      diff += std::abs(p[0] - plain.px(x, y)[0]) + std::abs(p[3] - plain.px(x, y)[3]);
    }
  EXPECT_GT(diff, 1.0) << "the secondary rays changed the image";
}

// Two facing mirrors with reflection 1 and min_contribution 0: every ray bounces until
// the depth limit; the render finishes, reaches the limit exactly and spawns at most
// one secondary ray per level and pixel (each mirror is one run of samples).
TEST(RayTrace, TwoFacingMirrorsTerminateAtTheDepthLimit) {
  auto sc = scene(
      "object a { opacity = z >= 0.5 && z <= 0.6 ? 1 : 0  reflection = 1  geometry = z }\n"
      "object b { opacity = z <= -0.5 && z >= -0.6 ? 1 : 0  reflection = 1  geometry = z }\n"
      "render { sampling_distance = 0.01  bounds = (-1e3,-1e3,-0.7, 1e3,1e3,0.7) }\n");
  LiveSource src(sc);
  Camera cam({0, 0, 0}, {0.05, 0, -1}, {0, 1, 0}, 10, 4, 4);  // between the mirrors
  for (int D : {1, 5, 40}) {
    IntegratorSettings s = flatRt(4, 4, 0.01, D);
    RenderStats st;
    auto t0 = std::chrono::steady_clock::now();
    fileio::Image img = renderImage(src, cam, s, &st);
    double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(sec, 20.0);
    EXPECT_EQ(st.maxLevel, D);
    EXPECT_EQ(st.secondaryRays, uint64_t(16 * D)) << "one reflected ray per level and pixel";
    EXPECT_NEAR(img.px(1, 1)[3], 1.f, 1e-3f);
  }
  // min_contribution ends the tree early: each bounce keeps 1 of the weight here, so
  // take a half-reflecting pair: weights 0.5^k, below 0.1 after 3 bounces.
  auto half = scene(
      "object a { opacity = z >= 0.5 && z <= 0.6 ? 1 : 0  reflection = 0.5  geometry = z }\n"
      "object b { opacity = z <= -0.5 && z >= -0.6 ? 1 : 0  reflection = 0.5  geometry = z }\n"
      "render { sampling_distance = 0.01  bounds = (-1e3,-1e3,-0.7, 1e3,1e3,0.7)\n"
      "         max_depth = 30  min_contribution = 0.1 }\n");
  LiveSource hs(half);
  IntegratorSettings s = flatRt(4, 4, 0.01, -1);
  s.minContribution = -1;  // the scene's (through the source)
  RenderStats st;
  renderImage(hs, cam, s, &st);
  EXPECT_EQ(st.maxLevel, 3);
  EXPECT_EQ(st.secondaryRays, 16u * 3u);
}

// A black semi-transparent slab (opacity 0.05 per Delta, 0.25 thick: T = 0.95^25)
// between a directional light and half (x < 0) of a semi-transparent white wall. Seen
// directly from behind the wall and seen in a mirror, the shadowed half of the wall is
// exp(-tau) times the lit half (the wall's own shadowing is the same on both halves).
TEST(RayTrace, ShadowsOnPrimaryAndReflectedRaysAreExpMinusTau) {
  auto sc = scene(
      "object slab { opacity = z >= 0.5 && z <= 0.75 && x < 0 && y < 0.8 ? 0.05 : 0\n"
      "  red = 0  green = 0  blue = 0 }\n"
      "object wall { opacity = z >= -0.1 && z <= 0 && y < 0.8 ? 0.3 : 0\n"
      "  ambient = 0  diffuse = 1  specular = 0 }\n"
      "object mirror { opacity = y >= 0.9 && y <= 1 ? 1 : 0  reflection = 1  geometry = y }\n"
      "light directional { direction = (0, 0, -1) }\n"
      "render { sampling_distance = 0.01  bounds = (-1,-1,-1.2, 1,1.05,0.8) }\n");
  LiveSource src(sc);
  IntegratorSettings s;
  s.width = s.height = 2;
  s.step = 0.0025;
  s.shadowCache = false;
  s.shadowStepFactor = 1;
  s.lights = lightsFromScene(sc);
  s.ambientLight = dvec3(0);
  s.maxDepth = 2;
  s.minContribution = 0;
  const double T = std::pow(0.95, 25);
  auto red = [&](const dvec3& eye, const dvec3& at) {
    Camera cam(eye, at, {1, 0, 0}, 0.5, 2, 2);
    return renderImage(src, cam, s).px(0, 0)[0];
  };
  // Directly, from below the wall (no gradient: lit as if facing the light).
  float lit = red({0.5, 0, -2}, {0.5, 0, 0}), dark = red({-0.5, 0, -2}, {-0.5, 0, 0});
  ASSERT_GT(lit, 0.05f);
  EXPECT_NEAR(dark / lit, T, 0.01) << "primary rays";
  // In the mirror y = 0.9: the reflected ray comes down onto the wall's back at y ~ 0.4.
  float litM = red({0.5, 0.3, -1}, {0.5, 0.9, -0.5}), darkM = red({-0.5, 0.3, -1}, {-0.5, 0.9, -0.5});
  ASSERT_GT(litM, 0.05f) << "the mirror shows the lit wall";
  EXPECT_NEAR(darkM / litM, T, 0.01) << "reflected rays";
  s.maxDepth = 0;
  EXPECT_LT(red({0.5, 0.3, -1}, {0.5, 0.9, -0.5}), 0.05f * litM) << "no reflection without depth";
}

TEST(RayTrace, RenderBlockKeysAndTheIorAttribute) {
  EXPECT_TRUE(field::isStandardAttribute("ior"));
  EXPECT_EQ(field::attributeDefault("ior"), 1.0);
  auto def = scene("object o { opacity = 0 }\n");
  EXPECT_EQ(def.render.maxDepth, 3);
  EXPECT_EQ(def.render.minContribution, 0.01);
  auto sc = scene("param d = 7\nobject o { opacity = 0 }\nrender { max_depth = d  min_contribution = 0.2 }\n");
  EXPECT_EQ(sc.render.maxDepth, 7);
  EXPECT_EQ(sc.render.minContribution, 0.2);
  IntegratorSettings s;
  applyRayTree(sc, s);
  EXPECT_EQ(s.maxDepth, 7);
  EXPECT_EQ(s.minContribution, 0.2);
  EXPECT_THROW(scene("object o { opacity = 0 }\nrender { max_depth = 1.5 }\n"), field::SceneError);
  EXPECT_THROW(scene("object o { opacity = 0 }\nrender { max_depth = -1 }\n"), field::SceneError);
  EXPECT_THROW(scene("object o { opacity = 0 }\nrender { min_contribution = 2 }\n"), field::SceneError);
  EXPECT_THROW(scene("object o { opacity = 0 }\nrender { termination_opacity = 0 }\n"), field::SceneError);
}

// termination_opacity (the accumulated-opacity condition of the ray-tree control):
// through a long slab of opacity 0.1 per step a ray stops as soon as its alpha reaches
// the threshold, so the pixel's alpha is the first value of 1 - 0.9^k at or above it.
TEST(RayTrace, TerminationOpacityFromTheRenderBlock) {
  for (double cut : {0.5, 0.9, 0.995}) {
    char text[256];
    std::snprintf(text, sizeof text,
                  "object slab { opacity = abs(z) < 0.5 ? 0.1 : 0 }\n"
                  "render { sampling_distance = 0.01  termination_opacity = %g  bounds = (-1,-1,-1, 1,1,1) }\n",
                  cut);
    auto sc = scene(text);
    EXPECT_EQ(sc.render.terminationOpacity, cut);
    LiveSource src(sc);
    IntegratorSettings s = flatRt(1, 1, 0.01, 0);
    s.terminationAlpha = -1;  // the scene's
    Camera cam({0, 0, 3}, {0, 0, 0}, {0, 1, 0}, 1, 1, 1);
    float alpha = renderImage(src, cam, s).px(0, 0)[3];
    int k = int(std::ceil(std::log(1 - cut) / std::log(0.9) - 1e-9));
    EXPECT_NEAR(alpha, 1 - std::pow(0.9, k), 1e-4) << cut;
  }
}

// max_depth 0 is the plain emission-absorption renderer: reflection and refraction
// fields change nothing.
TEST(RayTrace, DepthZeroIsThePlainRenderer) {
  const char* base =
      "object ball { opacity = length(p) <= 0.5 ? 0.3 : 0  red = 0.5 + 0.5 * x  geometry = -length(p) %s }\n"
      "render { sampling_distance = 0.01  bounds = (-0.5,-0.5,-0.5, 0.5,0.5,0.5) }\n";
  char a[512], b[512];
  std::snprintf(a, sizeof a, base, "");
  std::snprintf(b, sizeof b, base, "reflection = 0.5  refraction = 1  ior = 1.5");
  auto sa = scene(a), sb = scene(b);
  LiveSource la(sa), lb(sb);
  Camera cam({0.3, 0.2, 3}, {0, 0, 0}, {0, 1, 0}, 30, 16, 16);
  IntegratorSettings s = flatRt(16, 16, 0.01, 0);
  s.shading = true;
  fileio::Image ia = renderImage(la, cam, s), ib = renderImage(lb, cam, s);
  for (size_t i = 0; i < ia.rgba.size(); ++i) ASSERT_EQ(ia.rgba[i], ib.rgba[i]);
  s.maxDepth = 3;
  fileio::Image ic = renderImage(lb, cam, s);
  double d = 0;
  for (size_t i = 0; i < ia.rgba.size(); ++i) d += std::abs(ia.rgba[i] - ic.rgba[i]);
  EXPECT_GT(d, 0.1);
}

// A reflected ray starts two steps out from its reflecting run; a mirror whose opacity
// ramp is thicker than that must not see its own shell. Flat mirror (reflection 0.8)
// against an empty (black, transparent) background: the pixel keeps 0.2 of the
// mirror's colour and the reflected ray sees only the background, so alpha = 0.2,
// whatever the ramp.
TEST(RayTrace, ReflectedRaysSkipTheirMirrorsShell) {
  for (double ramp : {0.004, 0.04, 0.07}) {
    char text[512];
    std::snprintf(text, sizeof text,
                  "object mirror { opacity = y <= 0 && y > -0.3 ? clamp(-y / %g, 0, 1) : 0\n"
                  "  reflection = 0.8  geometry = -y }\n"
                  "render { sampling_distance = 0.01  bounds = (-2,-0.31,-2, 2,0.01,2) }\n",
                  ramp);
    auto sc = scene(text);
    LiveSource src(sc);
    IntegratorSettings s = flatRt(1, 1, 0.01, 2);
    Camera cam({0, 1, 2}, {0, 0, 0}, {0, 1, 0}, 1, 1, 1);
    EXPECT_NEAR(renderImage(src, cam, s).px(0, 0)[3], 0.2, 0.01) << "ramp " << ramp;
  }
}
