// Per-object effect flags (vlib's vlToggle, docs/scene-language.md "Effect flags"):
// visible, in_reflections, casts_shadows, receives_shadows, refracts. The scene language
// (object-block flags, toggle(), errors), CVG of the per-ray-class views, and images of
// the direct path compared pixel by pixel with scenes that differ only in the flag.
#include "field/dag.h"
#include "field/diagnostics.h"
#include "field/scene.h"
#include "render/camera.h"
#include "render/integrator.h"
#include "render/live_source.h"
#include "render/scene_setup.h"

#include <gtest/gtest.h>

#include "support/render_settings.h"
#include "support/scene_errors.h"

#include <cmath>
#include <random>
#include <string>

using namespace render;
using field::RayClass;

namespace {

field::Scene scene(const std::string& body) { return testsupport::scene(body, "flags.cvg"); }

// A red ball hovering over a green floor slab, lit from straight above: the ball's
// shadow is a disc of radius 0.3 around the origin on the floor, in front of the floor
// the camera sees through and around the ball (z < -0.8), so no pixel sees both. `ballExtra` / `floorExtra` go into the object blocks; `ball`
// false leaves the ball out.
std::string ballScene(const std::string& ballExtra, const std::string& floorExtra = "",
                      bool ball = true) {
  std::string s =
      "object ground { opacity = y < 0 && y > -0.1 && abs(x) < 1 && abs(z) < 1 ? 1 : 0\n"
      "  red = 0  green = 1  blue = 0.2  geometry = y  ambient = 0.1  diffuse = 0.9  specular = 0\n"
      "  " + floorExtra + " }\n";
  if (ball)
    s += "object ball { opacity = clamp((0.3 - length(p - vec3(0, 0.8, 0))) / 0.02, 0, 1)\n"
         "  red = 1  green = 0  blue = 0  geometry = 0.3 - length(p - vec3(0, 0.8, 0))\n"
         "  ambient = 0.2  diffuse = 0.8  specular = 0\n  " + ballExtra + " }\n";
  s += "light directional { direction = (0, -1, 0) }\n"
       "render { sampling_distance = 0.01  bounds = (-1.01, -0.11, -1.01, 1.01, 1.15, 1.01) }\n";
  return s;
}

fileio::Image shoot(const field::Scene& sc, bool shadows = true, int maxDepth = 0) {
  LiveSource src(sc);
  IntegratorSettings s = testsupport::litSettings(sc, 40, 40, 0.005);
  s.shadows = shadows;
  s.shadowCache = false;
  s.shadowStepFactor = 1;
  s.maxDepth = maxDepth;
  s.minContribution = 0;
  s.threads = 2;
  Camera cam({0, 2, 2.5}, {0, 0.1, 0}, {0, 1, 0}, 45, s.width, s.height);
  return renderImage(src, cam, s);
}

float maxDiff(const fileio::Image& a, const fileio::Image& b, int x, int y) {
  float d = 0;
  for (int k = 0; k < 4; ++k) d = std::max(d, std::abs(a.px(x, y)[k] - b.px(x, y)[k]));
  return d;
}

// Pixels where the ball is seen directly: where the image with the ball differs from the
// one without it, shadows and ray tracing off.
std::vector<bool> ballCover() {
  fileio::Image with = shoot(scene(ballScene("")), false), without = shoot(scene(ballScene("", "", false)), false);
  std::vector<bool> m(size_t(with.width) * with.height);
  for (int y = 0; y < with.height; ++y)
    for (int x = 0; x < with.width; ++x) m[size_t(y) * with.width + x] = maxDiff(with, without, x, y) > 1e-6f;
  return m;
}

// Counts: pixels of the ball (cover) where `img` equals `inCover` and pixels outside it
// where `img` equals `outside`, against all pixels of each kind.
void expectComposed(const fileio::Image& img, const std::vector<bool>& cover, const fileio::Image& inCover,
                    const fileio::Image& outside, const char* what) {
  int badIn = 0, badOut = 0, nIn = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      bool c = cover[size_t(y) * img.width + x];
      nIn += c;
      if (c && maxDiff(img, inCover, x, y) > 1e-5f) ++badIn;
      if (!c && maxDiff(img, outside, x, y) > 1e-5f) ++badOut;
    }
  ASSERT_GT(nIn, 40) << "the ball covers part of the image";
  EXPECT_EQ(badIn, 0) << what << ": pixels on the ball";
  EXPECT_EQ(badOut, 0) << what << ": pixels off the ball";
}

// Pixels off the ball where the floor is darker (green channel) in `a` than in `b` by
// more than 0.1.
int darker(const fileio::Image& a, const fileio::Image& b, const std::vector<bool>& cover) {
  int n = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      n += !cover[size_t(y) * a.width + x] && a.px(x, y)[1] < b.px(x, y)[1] - 0.1f;
  return n;
}

}  // namespace

TEST(EffectFlags, ObjectBlockFlagsMakePerClassViews) {
  auto sc = scene("object a { opacity = 0.5  visible = 0  casts_shadows = 1 }\n"
                  "object b { opacity = x > 0 ? 0.25 : 0  in_reflections = 0 }\n");
  field::Dag& d = *sc.dag;
  const auto& a = sc.objects.at("a");
  EXPECT_TRUE(a.hasViews());
  EXPECT_EQ(d.evalReference(a.view(RayClass::Primary), 0, 0, 0), 0.0);
  EXPECT_EQ(d.evalReference(a.view(RayClass::Shadow), 0, 0, 0), 0.5);
  EXPECT_EQ(d.evalReference(a.view(RayClass::Secondary), 0, 0, 0), 0.5);
  EXPECT_EQ(a.attributes.count("visible"), 0u) << "a flag is not a user attribute";
  // The root (union) sees per class the union of the parts' views.
  for (double x : {-1.0, 1.0}) {
    EXPECT_EQ(d.evalReference(sc.root.view(RayClass::Primary), x, 0, 0), x > 0 ? 0.25 : 0.0);
    EXPECT_EQ(d.evalReference(sc.root.view(RayClass::Secondary), x, 0, 0), 0.5);
    EXPECT_EQ(d.evalReference(sc.root.view(RayClass::Shadow), x, 0, 0), 0.5);
    EXPECT_EQ(d.evalReference(sc.root.opacity, x, 0, 0), 0.5) << "the matter is unflagged";
    EXPECT_EQ(d.evalReference(sc.root.anyView(d), x, 0, 0), 0.5);
  }
  auto plain = scene("object a { opacity = 0.5  visible = 1 }\n");
  EXPECT_FALSE(plain.root.hasViews()) << "a flag of 1 changes nothing";
  // A difference whose cutter primary rays do not see: the primary view is uncut, above
  // the matter, and what any class sees must cover it.
  auto cut = scene("object a { opacity = 0.8 }\n"
                   "object b { opacity = x > 0 ? 0.6 : 0  visible = 0 }\n"
                   "scene = difference(a, b)\n");
  field::Dag& dc = *cut.dag;
  EXPECT_NEAR(dc.evalReference(cut.root.opacity, 1, 0, 0), 0.2, 1e-12);
  EXPECT_NEAR(dc.evalReference(cut.root.view(RayClass::Primary), 1, 0, 0), 0.8, 1e-12);
  EXPECT_FALSE(cut.root.viewsWithinMatter);
  EXPECT_NEAR(dc.evalReference(cut.root.anyView(dc), 1, 0, 0), 0.8, 1e-12);
  EXPECT_TRUE(sc.root.viewsWithinMatter);
  EXPECT_EQ(sc.root.anyView(d), sc.root.opacity) << "a union's views stay within its matter";
}

TEST(EffectFlags, ToggleOnATermEqualsFlagsOnItsParts) {
  auto sc = scene(
      "object a { opacity = clamp(1 - length(p), 0, 1)  red = 0.2 }\n"
      "object b { opacity = clamp(0.8 - length(p - vec3(0.5, 0, 0)), 0, 1)  red = 0.9 }\n"
      "object ta { opacity = clamp(1 - length(p), 0, 1)  red = 0.2  casts_shadows = 0  receives_shadows = 0 }\n"
      "object tb { opacity = clamp(0.8 - length(p - vec3(0.5, 0, 0)), 0, 1)  red = 0.9  casts_shadows = 0  receives_shadows = 0 }\n"
      "object whole = toggle(blend(a, b), casts_shadows = 0, receives_shadows = 0)\n"
      "object parts = blend(ta, tb)\n"
      "scene = whole\n");
  field::Dag& d = *sc.dag;
  const auto &w = sc.objects.at("whole"), &p = sc.objects.at("parts");
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int i = 0; i < 200; ++i) {
    double x = u(rng), y = u(rng), z = u(rng);
    for (int c = 0; c < field::kNumRayClasses; ++c)
      EXPECT_NEAR(d.evalReference(w.view(RayClass(c)), x, y, z),
                  d.evalReference(p.view(RayClass(c)), x, y, z), 1e-12);
    EXPECT_NEAR(d.evalReference(w.attributes.at("red"), x, y, z),
                d.evalReference(p.attributes.at("red"), x, y, z), 1e-12);
    EXPECT_EQ(d.evalReference(w.attributes.at("receives_shadows"), x, y, z), 0.0);
    EXPECT_EQ(d.evalReference(w.view(RayClass::Shadow), x, y, z), 0.0);
  }
  // Transforms carry the views along.
  auto moved = scene("object a { opacity = x > 0 ? 1 : 0  visible = 0 }\n"
                     "scene = translate(a, 2, 0, 0)\n");
  EXPECT_EQ(moved.dag->evalReference(moved.root.view(RayClass::Shadow), 2.5, 0, 0), 1.0);
  EXPECT_EQ(moved.dag->evalReference(moved.root.view(RayClass::Shadow), 1.5, 0, 0), 0.0);
  EXPECT_EQ(moved.dag->evalReference(moved.root.view(RayClass::Primary), 2.5, 0, 0), 0.0);
}

TEST(EffectFlags, ToggleErrorsNameTheCall) {
  EXPECT_DIAG("object a { opacity = 1 }\nscene = toggle(a)\n", 2, 9, "without flags");
  EXPECT_DIAG("object a { opacity = 1 }\nscene = toggle(a, visibel = 0)\n", 2, 29, "visible");
  EXPECT_DIAG("object a { opacity = 1 }\nscene = toggle(x, visible = 0)\n", 2, 16, "must be an object");
  EXPECT_DIAG("object a { opacity = 1 }\nscene = toggle(a, visible = vec3(1,0,0))\n", 2, 29, "must be a scalar");
  EXPECT_DIAG("object a { opacity = 1  visible = vec3(1, 0, 0) }\n", 1, 35, "must be a scalar");
  EXPECT_DIAG("object a { opacity = 1  visible = 0  visible = 1 }\n", 1, 38, "set twice");
}

TEST(EffectFlags, AllFlagsOffIsTheSceneWithoutTheObject) {
  fileio::Image off = shoot(scene(ballScene("visible = 0  casts_shadows = 0  in_reflections = 0")));
  fileio::Image none = shoot(scene(ballScene("", "", false)));
  float worst = 0;
  for (int y = 0; y < off.height; ++y)
    for (int x = 0; x < off.width; ++x) worst = std::max(worst, maxDiff(off, none, x, y));
  EXPECT_LE(worst, 1e-6f);
}

TEST(EffectFlags, InvisibleObjectStillCastsItsShadow) {
  auto cover = ballCover();
  fileio::Image inv = shoot(scene(ballScene("visible = 0")));
  fileio::Image vis = shoot(scene(ballScene("")));
  fileio::Image none = shoot(scene(ballScene("", "", false)));
  EXPECT_GT(darker(inv, none, cover), 30) << "the floor is shadowed by the invisible ball";
  // Off the ball the image is the visible ball's (same shadow); on it, the floor
  // behind (which is lit there) shows, as without the ball.
  expectComposed(inv, cover, none, vis, "visible = 0");
  // Without shadows the invisible ball leaves no trace at all.
  fileio::Image invNoShadow = shoot(scene(ballScene("visible = 0")), false);
  fileio::Image noneNoShadow = shoot(scene(ballScene("", "", false)), false);
  expectComposed(invNoShadow, cover, noneNoShadow, noneNoShadow, "visible = 0, no shadows");
}

TEST(EffectFlags, CastsAndReceivesShadowsOff) {
  auto cover = ballCover();
  fileio::Image vis = shoot(scene(ballScene("")));
  fileio::Image none = shoot(scene(ballScene("", "", false)));
  ASSERT_GT(darker(vis, none, cover), 30) << "the visible ball shadows the floor";
  fileio::Image noCast = shoot(scene(ballScene("casts_shadows = 0")));
  EXPECT_EQ(darker(noCast, none, cover), 0);
  // On the ball: no self-shadowing either, as with shadows off.
  fileio::Image visNoShadow = shoot(scene(ballScene("")), false);
  expectComposed(noCast, cover, visNoShadow, none, "casts_shadows = 0");
  // The floor receiving no shadows: off the ball it is the floor without the ball
  // (which, receiving none, does not shadow itself either); the ball is unchanged
  // where it is opaque.
  fileio::Image noReceive = shoot(scene(ballScene("", "receives_shadows = 0")));
  fileio::Image noneNoReceive = shoot(scene(ballScene("", "receives_shadows = 0", false)));
  int badOff = 0, opaqueBall = 0, badBall = 0;
  for (int y = 0; y < vis.height; ++y)
    for (int x = 0; x < vis.width; ++x) {
      if (!cover[size_t(y) * vis.width + x]) {
        badOff += maxDiff(noReceive, noneNoReceive, x, y) > 1e-5f;
      } else if (vis.px(x, y)[3] > 0.999f && vis.px(x, y)[1] < 1e-6f) {  // ball only
        ++opaqueBall;
        badBall += maxDiff(noReceive, vis, x, y) > 1e-5f;
      }
    }
  EXPECT_EQ(badOff, 0) << "receives_shadows = 0: pixels off the ball";
  EXPECT_GT(opaqueBall, 20);
  EXPECT_EQ(badBall, 0) << "receives_shadows = 0: the ball's own pixels";
  // Light is linear in the transmittance, T' = 1 - f (1 - T): with f = 0.5 every pixel
  // is the mean of the f = 1 and f = 0 images.
  fileio::Image half = shoot(scene(ballScene("", "receives_shadows = 0.5")));
  int differ = 0, off = 0;
  for (int y = 0; y < half.height; ++y)
    for (int x = 0; x < half.width; ++x)
      for (int k = 0; k < 3; ++k) {
        float f1 = vis.px(x, y)[k], f0 = noReceive.px(x, y)[k];
        differ += std::abs(f1 - f0) > 0.1f;
        off += std::abs(half.px(x, y)[k] - 0.5f * (f0 + f1)) > 1e-5f;
      }
  EXPECT_GT(differ, 30);
  EXPECT_EQ(off, 0);
}

TEST(EffectFlags, NotInReflectionsHidesTheObjectFromSecondaryRaysOnly) {
  // A half mirror floor: the ball appears in it unless in_reflections = 0.
  const std::string mirror = "reflection = 0.5";
  auto cover = ballCover();
  fileio::Image vis = shoot(scene(ballScene("", mirror)), false, 2);
  fileio::Image none = shoot(scene(ballScene("", mirror, false)), false, 2);
  int reflected = 0;
  for (int y = 0; y < vis.height; ++y)
    for (int x = 0; x < vis.width; ++x)
      reflected += !cover[size_t(y) * vis.width + x] && vis.px(x, y)[0] > none.px(x, y)[0] + 0.05f;
  ASSERT_GT(reflected, 20) << "the ball is seen in the mirror";
  fileio::Image hidden = shoot(scene(ballScene("in_reflections = 0", mirror)), false, 2);
  expectComposed(hidden, cover, vis, none, "in_reflections = 0");
}

TEST(EffectFlags, RefractsOffIsRefractionZero) {
  const std::string glass = "refraction = 1  ior = 1.5";
  auto render = [](const std::string& ball) {
    // A faint glass ball in front of a coloured wall.
    auto sc = scene(
        "object wall { opacity = z < -0.5 && z > -0.6 ? 1 : 0  red = x > 0 ? 1 : 0  green = y > 0.3 ? 1 : 0\n"
        "  blue = 0  geometry = z  ambient = 1  diffuse = 0  specular = 0 }\n"
        "object ball { opacity = length(p - vec3(0, 0.3, 0)) < 0.3 ? 0.002 : 0\n"
        "  geometry = 0.3 - length(p - vec3(0, 0.3, 0))  red = 1 green = 1 blue = 1 " + ball + " }\n"
        "render { sampling_distance = 0.01  bounds = (-1, -0.5, -0.61, 1, 1.1, 0.31) }\n");
    LiveSource src(sc);
    IntegratorSettings st;
    st.width = st.height = 32;
    st.step = 0.005;
    st.shadows = false;
    st.shading = false;
    st.maxDepth = 3;
    st.minContribution = 0;
    st.threads = 2;
    Camera cam({0, 0.3, 2}, {0, 0.3, 0}, {0, 1, 0}, 30, st.width, st.height);
    return renderImage(src, cam, st);
  };
  fileio::Image bent = render(glass), off = render(glass + "  refracts = 0"),
        straight = render("refraction = 0  ior = 1.5");
  float worst = 0, bentVsStraight = 0;
  for (int y = 0; y < off.height; ++y)
    for (int x = 0; x < off.width; ++x) {
      worst = std::max(worst, maxDiff(off, straight, x, y));
      bentVsStraight = std::max(bentVsStraight, maxDiff(bent, straight, x, y));
    }
  EXPECT_LE(worst, 1e-6f);
  EXPECT_GT(bentVsStraight, 0.5f) << "the glass ball does bend rays when it refracts";
}
