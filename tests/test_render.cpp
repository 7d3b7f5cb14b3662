// The integrator against closed forms: homogeneous slab and sphere transmittance,
// emission-absorption colour, step invariance, and the hard cases (camera inside,
// axis-parallel and grazing rays, opacity exactly 1, zero gradient, empty scene).
#include "field/sampling.h"
#include "field/scene.h"
#include "render/camera.h"
#include "render/integrator.h"
#include "render/live_source.h"
#include "render/occupancy.h"
#include "render/scene_setup.h"
#include "fileio/page_buffer.h"
#include "../render/src/light_cache.h"  // private to librender: tested directly

#include <gtest/gtest.h>

#include "support/render_settings.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

using namespace render;

namespace {

using testsupport::allFinite;
using testsupport::scene;

IntegratorSettings flat(int w, int h, double step, int spp = 1) {
  IntegratorSettings s = testsupport::flatSettings(w, h, step, spp);
  s.terminationAlpha = 1.0f;  // no early termination: compare with closed forms
  return s;
}

// Orthographic-like check with a narrow pinhole: the centre pixel's ray is the axis.
Camera axisCamera(const dvec3& eye, const dvec3& at, int w, int h, double fov = 1.0) {
  return Camera(eye, at, {0, 1, 0}, fov, w, h);
}

}  // namespace

TEST(Sampling, OpacityCorrectionClosedFormAndEdges) {
  const double Delta = 0.01;
  for (double O : {0.0, 1e-8, 0.3, 0.9, 1 - 1e-7, 1.0}) {
    for (double r : {1e-6, 0.01, 0.25, 1.0, 2.5, 100.0}) {
      double c = field::correctOpacity(O, r * Delta, Delta);
      ASSERT_TRUE(std::isfinite(c));
      ASSERT_GE(c, 0.0);
      ASSERT_LE(c, 1.0);
      if (O < 1) {
        double ref = 1 - std::pow(1 - O, r);
        EXPECT_NEAR(c, ref, 1e-12 + 1e-9 * ref) << O << " " << r;
      } else {
        EXPECT_EQ(c, 1.0);
      }
    }
  }
  // Composing n corrected steps of delta = Delta / n gives O exactly (the paper's law).
  double O = 0.37, T = 1;
  for (int i = 0; i < 8; ++i) T *= 1 - field::correctOpacity(O, Delta / 8, Delta);
  EXPECT_NEAR(1 - T, O, 1e-12);
  EXPECT_EQ(field::correctOpacity(std::nan(""), Delta, Delta), 0.0);
}

TEST(Render, HomogeneousSlabMatchesClosedForm) {
  // A slab |z| <= 0.25 of opacity 0.05 per Delta = 0.01, bounds = the slab in z.
  auto sc = scene(
      "object slab { opacity = 0.05  red = 0.8  green = 0.4  blue = 0.2 }\n"
      "render { sampling_distance = 0.01  bounds = (-1,-1,-0.25, 1,1,0.25) }\n");
  LiveSource src(sc);
  const double L = 0.5;
  double T = std::pow(1 - 0.05, L / 0.01);
  for (double step : {0.01, 0.0025, 0.025, 0.05}) {  // steps dividing L: exact count
    Camera cam = axisCamera({0, 0, 3}, {0, 0, 0}, 9, 9);
    fileio::Image img = renderImage(src, cam, flat(9, 9, step));
    const float* p = img.px(4, 4);
    EXPECT_NEAR(p[3], 1 - T, 2e-4) << "step " << step;
    EXPECT_NEAR(p[0], 0.8 * (1 - T), 2e-4);  // emission-absorption colour
    EXPECT_NEAR(p[1], 0.4 * (1 - T), 2e-4);
    EXPECT_NEAR(p[2], 0.2 * (1 - T), 2e-4);
  }
}

TEST(Render, HomogeneousSphereMatchesChordLength) {
  const double R = 0.5, O = 0.04, Delta = 0.01;
  auto sc = scene(
      "object ball { opacity = length(p) <= 0.5 ? 0.04 : 0 }\n"
      "render { sampling_distance = 0.01  bounds = (-0.5,-0.5,-0.5, 0.5,0.5,0.5) }\n");
  LiveSource src(sc);
  const int W = 48;
  Camera cam({0, 0, 4}, {0, 0, 0}, {0, 1, 0}, 20, W, W);
  fileio::Image img = renderImage(src, cam, flat(W, W, 0.0025, 16));
  double se = 0;
  int n = 0;
  for (int y = 0; y < W; ++y)
    for (int x = 0; x < W; ++x) {
      // The renderer averages 16 stratified sub-pixel rays: average the closed form
      // over the same 4x4 strata centres.
      double ref = 0;
      for (int sy = 0; sy < 4; ++sy)
        for (int sx = 0; sx < 4; ++sx) {
          Ray r = cam.ray(x + (sx + 0.5) / 4, y + (sy + 0.5) / 4);
          double b = glm::dot(r.origin, r.dir), c = glm::dot(r.origin, r.origin) - R * R;
          double disc = b * b - c;
          double chord = disc > 0 ? 2 * std::sqrt(disc) : 0;  // chord through the sphere
          ref += (1 - std::pow(1 - O, chord / Delta)) / 16;
        }
      double e = img.px(x, y)[3] - ref;
      se += e * e;
      ++n;
    }
  double rmse = std::sqrt(se / n);
  EXPECT_LT(rmse, 0.006) << "RMSE of alpha against 1 - (1 - O)^(chord / Delta)";
}

TEST(Render, StepInvarianceOnASmoothField) {
  auto sc = scene(
      "object blob { opacity = 0.05 * exp(-8 * dot(p, p))  red = 0.5 + 0.5*x  green = 0.7  blue = 0.3 }\n"
      "render { sampling_distance = 0.01  bounds = (-1,-1,-1, 1,1,1) }\n"
      "light directional { direction = (-1, -1, -1) }\n");
  LiveSource src(sc);
  Camera cam({0.3, 0.2, 3}, {0, 0, 0}, {0, 1, 0}, 40, 40, 40);
  IntegratorSettings a = flat(40, 40, 0.02, 1), b = flat(40, 40, 0.005, 1);  // 1 spp: 4 cost 4x (66 s of CPU)
  a.shading = b.shading = true;
  a.shadows = b.shadows = true;
  a.lights = b.lights = {LightDesc()};
  fileio::Image ia = renderImage(src, cam, a), ib = renderImage(src, cam, b);
  double se = 0, peak = 0;
  for (size_t i = 0; i < ia.rgba.size(); ++i) {
    se += (ia.rgba[i] - ib.rgba[i]) * (ia.rgba[i] - ib.rgba[i]);
    peak = std::max<double>(peak, ib.rgba[i]);
  }
  double rmse = std::sqrt(se / ia.rgba.size());
  EXPECT_GT(peak, 0.3);   // the blob is really there
  EXPECT_LT(rmse, 0.004);  // delta and delta/4 agree
}

TEST(Render, CameraInsideTheVolume) {
  auto sc = scene(
      "object slab { opacity = 0.05 }\n"
      "render { sampling_distance = 0.01  bounds = (-1,-1,-0.25, 1,1,0.25) }\n");
  LiveSource src(sc);
  // Eye at z = 0.1 inside the slab, looking down -z: 0.35 of medium ahead.
  Camera cam = axisCamera({0, 0, 0.1}, {0, 0, -1}, 9, 9);
  fileio::Image img = renderImage(src, cam, flat(9, 9, 0.0025));
  EXPECT_NEAR(img.px(4, 4)[3], 1 - std::pow(0.95, 0.35 / 0.01), 3e-3);
}

TEST(Render, AxisParallelAndGrazingRays) {
  auto sc = scene(
      "object box { opacity = 0.1 }\n"
      "render { sampling_distance = 0.01  bounds = (0,0,0, 1,1,1) }\n");
  LiveSource src(sc);
  // Rays exactly along the face x = 0 and the edge x = y = 0 of the bounds.
  IntegratorSettings s = flat(1, 1, 0.01);
  for (dvec3 o : {dvec3(0, 0.5, 3), dvec3(0, 0, 3), dvec3(1, 1, 3), dvec3(0.5, 0.5, 3)}) {
    Camera cam(o, o - dvec3(0, 0, 1), {0, 1, 0}, 1e-3, 1, 1);
    fileio::Image img = renderImage(src, cam, s);
    ASSERT_TRUE(allFinite(img));
    EXPECT_NEAR(img.px(0, 0)[3], 1 - std::pow(0.9, 100), 1e-3) << o.x << "," << o.y;
  }
  // A ray just outside the box sees nothing.
  dvec3 o(-1e-6, 0.5, 3);
  Camera cam(o, o - dvec3(0, 0, 1), {0, 1, 0}, 1e-4, 1, 1);
  EXPECT_EQ(renderImage(src, cam, s).px(0, 0)[3], 0.f);
}

TEST(Render, OpacityOneAndZeroGradient) {
  auto sc = scene(
      "object solid { opacity = 1  red = 0.25  green = 0.5  blue = 1  geometry = 3 }\n"
      "render { sampling_distance = 0.01  bounds = (-0.5,-0.5,-0.5, 0.5,0.5,0.5) }\n");
  LiveSource src(sc);
  Camera cam({0, 0, 3}, {0, 0, 0}, {0, 1, 0}, 30, 16, 16);
  IntegratorSettings s = flat(16, 16, 0.01);
  s.shading = true;  // constant geometry: zero gradient, no normal
  s.shadows = true;
  s.lights = {LightDesc()};
  fileio::Image img = renderImage(src, cam, s);
  ASSERT_TRUE(allFinite(img));
  const float* p = img.px(8, 8);
  EXPECT_EQ(p[3], 1.f);
  // ka + kd (lit as if facing the light; the sample's own light path is opaque: the
  // shadow ray starts one shadow step inside, so only the ambient term remains).
  EXPECT_GT(p[2], 0.f);
  EXPECT_NEAR(p[0] / p[2], 0.25, 1e-5);
}

TEST(Render, EmptySceneIsTransparent) {
  auto sc = scene(
      "object none { opacity = max(0, -1 - x*x) }\n"
      "render { sampling_distance = 0.01  bounds = (-1,-1,-1, 1,1,1) }\n");
  LiveSource src(sc);
  Camera cam({0, 0, 3}, {0, 0, 0}, {0, 1, 0}, 40, 8, 8);
  RenderStats st;
  fileio::Image img = renderImage(src, cam, flat(8, 8, 0.01), &st);
  for (float v : img.rgba) EXPECT_EQ(v, 0.f);
  EXPECT_EQ(st.opacitySamples, 0u);  // interval analysis skipped everything
  EXPECT_EQ(st.occupiedFraction, 0.0);
}

TEST(Render, ShadowThroughSemiTransparentSlabIsExpMinusTau) {
  // transmittance() through a slab of opacity 0.05 per Delta, thickness 0.5.
  auto sc = scene(
      "object slab { opacity = abs(z) <= 0.25 ? 0.05 : 0 }\n"
      "render { sampling_distance = 0.01  bounds = (-1,-1,-1, 1,1,1) }\n");
  LiveSource src(sc);
  double T = transmittance(src, {0, 0, -1}, {0, 0, 1}, 0.0025);
  EXPECT_NEAR(T, std::pow(0.95, 50), 2e-3);
}

TEST(Render, BackgroundCompositedUnderTheRemainingTransmittance) {
  // A semi-transparent slab in front of part of the view: every pixel must be the
  // volume's colour plus the background times (1 - alpha), and opaque.
  auto sc = scene(
      "object slab { opacity = (abs(z) <= 0.25 && x < 0) ? 0.05 : 0 }\n"
      "render { sampling_distance = 0.01  bounds = (-1,-1,-1, 1,1,1)  background = (0.2, 0.4, 0.6) }\n");
  LiveSource src(sc);
  Camera cam({0, 0, 3}, {0, 0, 0}, {0, 1, 0}, 40, 16, 16);
  IntegratorSettings s = flat(16, 16, 0.01);
  fileio::Image plain = renderImage(src, cam, s);
  s.background = toDvec3(sc.render.background);
  fileio::Image comp = renderImage(src, cam, s);
  int covered = 0, empty = 0;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      const float* p = plain.px(x, y);
      const float* q = comp.px(x, y);
      const float T = 1.f - p[3];
      EXPECT_NEAR(q[0], p[0] + 0.2f * T, 1e-6f);
      EXPECT_NEAR(q[1], p[1] + 0.4f * T, 1e-6f);
      EXPECT_NEAR(q[2], p[2] + 0.6f * T, 1e-6f);
      EXPECT_EQ(q[3], 1.f);
      covered += p[3] > 0.1f;
      if (p[3] == 0.f) {
        ++empty;
        EXPECT_EQ(q[0], 0.2f);  // nothing in front: exactly the background
        EXPECT_EQ(q[2], 0.6f);
      }
    }
  EXPECT_GT(covered, 0);
  EXPECT_GT(empty, 0);
}

TEST(Render, OccupancyWalkerCoversEveryOccupiedCell) {
  // The 3D DDA over the uniform occupancy grid reports runs of occupied cells; every
  // point of a ray inside an occupied cell must lie in a reported span.
  auto sc = scene(
      "object blobs { opacity = (x - 0.5)^2 + y^2 + z^2 < 0.04 || (x + 0.4)^2 + (y - 0.3)^2 + z^2 < 0.01 ? 0.5 : 0 }\n"
      "render { sampling_distance = 0.01  bounds = (-1,-1,-1, 1,1,1) }\n");
  LiveSource src(sc);
  OccupancyGrid occ(src, 32);
  ASSERT_GT(occ.fractionOccupied(), 0.0);
  ASSERT_LT(occ.fractionOccupied(), 0.5);
  OccupancyWalker w(occ);
  uint32_t seed = 12345;
  auto rnd = [&] {
    seed = seed * 1664525u + 1013904223u;
    return (seed >> 8) * (1.0 / 16777216.0);
  };
  int inside = 0;
  for (int r = 0; r < 400; ++r) {
    dvec3 o(rnd() * 4 - 2, rnd() * 4 - 2, rnd() * 4 - 2);
    dvec3 target(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5);
    if (r % 7 == 0) target.x = o.x;  // axis-parallel components
    Ray ray{o, glm::normalize(target - o)};
    double t0, t1;
    if (!intersect(ray, occ.bounds(), 0.0, 1e30, t0, t1)) continue;
    std::vector<std::pair<double, double>> spans;
    w.begin(ray, t0, t1);
    double a, b, prev = t0;
    while (w.next(a, b)) {
      EXPECT_GE(a, prev - 1e-9);
      EXPECT_GE(b, a);
      spans.push_back({a, b});
      prev = b;
    }
    for (double t = t0 + 1e-7; t < t1 - 1e-7; t += 0.002) {
      if (!occ.occupied(ray.origin + t * ray.dir)) continue;
      ++inside;
      bool in = false;
      for (auto& s : spans) in |= t >= s.first - 1e-9 && t <= s.second + 1e-9;
      EXPECT_TRUE(in) << "ray " << r << " t " << t;
      if (!in) return;
    }
  }
  EXPECT_GT(inside, 100);
}

// The scene's npr block (render/npr.h) against closed forms: its colour replaces the
// shaded colour, its opacity replaces the scene's (step-corrected), and L is the
// illumination N.L of the light (here 1 on the face of a slab facing the light).
TEST(Npr, ColourOpacityAndIlluminationReachTheImage) {
  const std::string slab =
      "object s { opacity = 0.3 * (abs(z) < 0.1) * (abs(x) < 0.5) * (abs(y) < 0.5)  geometry = -z }\n"
      "light directional { direction = (0, 0, -1) }\n"
      "render { sampling_distance = 0.01  bounds = (-0.5, -0.5, -0.1, 0.5, 0.5, 0.1) }\n";
  auto centre = [](const fileio::Image& img) {
    size_t i = (size_t(img.height / 2) * img.width + img.width / 2) * 4;
    return std::vector<float>{img.rgba[i], img.rgba[i + 1], img.rgba[i + 2], img.rgba[i + 3]};
  };
  Camera cam = axisCamera({0, 0, 3}, {0, 0, 0}, 9, 9);
  IntegratorSettings st = flat(9, 9, 0.01);
  st.shading = true;
  // 1. Constant colour, the scene's opacity: alpha is the slab's closed form and the
  //    colour is the npr colour times alpha.
  {
    field::Scene sc = scene(slab + "npr { red = 0.25  green = 0.5  blue = 0.75 }\n");
    LiveSource src(sc);
    st.npr = NprProgram::compile(sc, src.origin());
    ASSERT_TRUE(st.npr);
    auto px = centre(renderImage(src, cam, st));
    double alpha = 1 - std::pow(0.7, 0.2 / 0.01);
    EXPECT_NEAR(px[3], alpha, 0.02);
    EXPECT_NEAR(px[0], 0.25 * px[3], 1e-4);
    EXPECT_NEAR(px[1], 0.5 * px[3], 1e-4);
    EXPECT_NEAR(px[2], 0.75 * px[3], 1e-4);
  }
  // 2. npr opacity replaces the scene's: 0 removes the matter, 1 makes it opaque.
  {
    field::Scene sc = scene(slab + "npr { opacity = 0 }\n");
    LiveSource src(sc);
    st.npr = NprProgram::compile(sc, src.origin());
    EXPECT_EQ(centre(renderImage(src, cam, st))[3], 0.f);
    field::Scene sc1 = scene(slab + "npr { opacity = 1  red = 1 }\n");
    LiveSource src1(sc1);
    st.npr = NprProgram::compile(sc1, src1.origin());
    auto px = centre(renderImage(src1, cam, st));
    EXPECT_NEAR(px[3], 1.f, 1e-6);
    EXPECT_NEAR(px[0], 1.f, 1e-6);
  }
  // 3. L: with shadows off, N.L = 1 everywhere in the slab (the geometry field's normal
  //    is +z, the light travels along -z); red = L gives red = alpha. With shadows on,
  //    deeper samples see less light, so red < alpha.
  {
    field::Scene sc = scene(slab + "npr { red = L  green = 0  blue = 0 }\n");
    LiveSource src(sc);
    st.npr = NprProgram::compile(sc, src.origin());
    st.lights = lightsFromScene(sc);
    ASSERT_EQ(st.lights.size(), 1u);
    st.shadows = false;
    auto lit = centre(renderImage(src, cam, st));
    EXPECT_NEAR(lit[0], lit[3], 1e-3);
    st.shadows = true;
    auto shadowed = centre(renderImage(src, cam, st));
    EXPECT_LT(shadowed[0], 0.9 * shadowed[3]);
    EXPECT_GT(shadowed[0], 0.2 * shadowed[3]);
    st.shadows = false;
  }
  // 4. p is the world point: red = x > 0 splits the image at the centre column.
  {
    field::Scene sc = scene(slab + "npr { red = x > 0 ? 1 : 0 }\n");
    LiveSource src(sc);
    st.npr = NprProgram::compile(sc, src.origin());
    Camera wide({0, 0, 3}, {0, 0, 0}, {0, 1, 0}, 10, 9, 9);
    fileio::Image img = renderImage(src, wide, st);
    size_t row = size_t(4) * 9 * 4;
    EXPECT_EQ(img.rgba[row + 0 * 4], 0.f);             // x < 0 on the left
    EXPECT_GT(img.rgba[row + 8 * 4], 0.5f * img.rgba[row + 8 * 4 + 3]);
  }
}

// The light cache on the surface of an opaque slab lit obliquely: the lattice vertices
// inside the slab are dark, so interpolating them darkens the lit surface (and blurs
// hard shadow edges). Where the 8 vertices disagree by more than shadowCacheSpread the
// sample gets its own shadow ray: the image matches exact shadows; with the fallback
// off (spread 1) it does not.
TEST(Render, LightCacheFallsBackToExactRaysOnSharpSurfaces) {
  auto sc = field::parseScene("slab.cvg", R"(
field d = max(max(abs(x) - 1, abs(z) - 1), abs(y + 0.03) - 0.03)
object slab { opacity = clamp(-d / 0.002, 0, 1)  ambient = 0.2  diffuse = 0.8  specular = 0  geometry = -d }
object post { opacity = length(vec3(x - 0.3, 0, z)) < 0.1 && y < 0.5 && y > 0 ? 1 : 0  geometry = -length(vec3(x - 0.3, 0, z)) }
camera { eye = (0, 3, 0.5)  look_at = (0, 0, 0)  up = (0, 0, 1)  fov = 30 }
light directional { direction = (-0.6, -1, -0.7) }
render { sampling_distance = 0.004  bounds = (-1.01, -0.07, -1.01, 1.01, 0.51, 1.01) }
)");
  LiveSource src(sc);
  auto shot = [&](bool cache, double spread, Stepping stepping) {
    IntegratorSettings s;
    s.width = s.height = 48;
    s.step = 0.004;
    s.stepping = stepping;
    s.lights = lightsFromScene(sc);
    s.shadowCache = cache;
    s.shadowCacheSpread = spread;
    s.threads = 2;
    return renderImage(src, cameraFromScene(sc, 48, 48), s);
  };
  auto rmse = [](const fileio::Image& a, const fileio::Image& b) {
    double e = 0;
    for (size_t i = 0; i < a.rgba.size(); ++i)
      if (i % 4 != 3) e += (a.rgba[i] - b.rgba[i]) * double(a.rgba[i] - b.rgba[i]);
    return std::sqrt(e / (a.rgba.size() * 3 / 4));
  };
  // The fixed lattice: the spread is the only fallback (1: always interpolated).
  fileio::Image exact = shot(false, 0, Stepping::Fixed);
  double withFallback = rmse(shot(true, 0.3, Stepping::Fixed), exact),
         without = rmse(shot(true, 1.0, Stepping::Fixed), exact);
  std::printf("fixed lattice: light cache vs exact shadows, RMSE: %.4f with the fallback, "
              "%.4f without\n", withFallback, without);
  EXPECT_LT(withFallback, 0.01);
  EXPECT_GT(without, 0.03) << "the case must be one the plain cache gets wrong";
  // The adaptive default: the tolerance's budget falls back too, at any spread (a .vdb's
  // default of 1 included).
  exact = shot(false, 0, Stepping::Adaptive);
  const double adaptive03 = rmse(shot(true, 0.3, Stepping::Adaptive), exact),
               adaptive1 = rmse(shot(true, 1.0, Stepping::Adaptive), exact);
  std::printf("adaptive: RMSE %.4f at spread 0.3, %.4f at spread 1 (0.042 before the budget "
              "held at 1)\n", adaptive03, adaptive1);
  EXPECT_LT(adaptive03, 0.01);
  EXPECT_LT(adaptive1, 0.01);
}

// The light cache is shared by the threads, and which sample computes a vertex first
// depends on their timing: the value a lookup returns must not. The sample that
// computes a vertex used to take its exact value while every later reader took the
// stored (T + 1) - 1, which rounds differently for nearly every T < 1.
TEST(Render, LightCacheLookupIsTheSameForTheComputingSampleAndLaterReaders) {
  LightCache cache(Aabb{dvec3(0), dvec3(1)}, 0.25, 1000);
  int computed = 0;
  auto transmittance = [&](const dvec3& v) {
    ++computed;
    return float(0.1 + 0.7 * v.x + 0.123456789 * v.y * v.z);  // not a multiple of 2^-23
  };
  const dvec3 points[] = {dvec3(0.3, 0.6, 0.1), dvec3(0.51, 0.52, 0.77), dvec3(0.9, 0.05, 0.4)};
  for (const dvec3& p : points) {
    const int before = computed;
    const float first = cache.lookup(p, 1.f, transmittance);
    EXPECT_GT(computed, before) << "the first lookup computes its cell's vertices";
    const int after = computed;
    const float again = cache.lookup(p, 1.f, transmittance);
    EXPECT_EQ(computed, after) << "the second reads them";
    EXPECT_EQ(first, again) << "at (" << p.x << ", " << p.y << ", " << p.z << ")";
  }
}

// Bump mapping (the paper's Figure 2(b), data/scenes/fig2b.cvg): noise added to the
// geometry field by a transfer function changes the normals, so the shading, and
// nothing else: opacity, colour and hence the unshaded image stay exactly the same.
TEST(Render, BumpMappingChangesShadingOnly) {
  auto make = [](const char* bumps) {
    return field::parseScene("bump.cvg", std::string(R"(
field dist = length(p) - 0.5
object ball { opacity = clamp(-dist / 0.02, 0, 1)  red = 0.8  green = 0.6  blue = 0.4
  geometry = -(dist + )") + bumps + R"() }
light directional { direction = (-1, -1, -1) }
camera { eye = (0, 0, 2)  look_at = (0, 0, 0)  fov = 40 }
render { sampling_distance = 0.005  bounds = (-0.55, -0.55, -0.55, 0.55, 0.55, 0.55) }
)");
  };
  auto shot = [](const field::Scene& sc, bool shading) {
    LiveSource src(sc);
    IntegratorSettings s;
    s.width = s.height = 32;
    s.lights = lightsFromScene(sc);
    s.shading = shading;
    s.threads = 2;
    return renderImage(src, cameraFromScene(sc, 32, 32), s);
  };
  auto smooth = make("0"), bumpy = make("0.03 * fbm(p * 12, 3, 2, 0.5)");
  fileio::Image a = shot(smooth, false), b = shot(bumpy, false);
  EXPECT_EQ(a.rgba, b.rgba) << "unshaded: bumps must not change opacity or colour";
  fileio::Image sa = shot(smooth, true), sb = shot(bumpy, true);
  double diff = 0;
  for (size_t i = 0; i < sa.rgba.size(); ++i) diff = std::max(diff, double(std::abs(sa.rgba[i] - sb.rgba[i])));
  EXPECT_GT(diff, 0.05) << "shaded: the bumps show";
  for (size_t i = 3; i < sa.rgba.size(); i += 4) ASSERT_EQ(sa.rgba[i], sb.rgba[i]) << "alpha";
}

// The renderer casts no ray outside the camera's footprint of the bounds: every pixel
// whose ray (any sub-pixel position) meets the box must lie inside it, from outside the
// box at several angles, and the footprint is the whole image when the eye is inside.
TEST(Camera, FootprintHoldsEveryPixelWhoseRayMeetsTheBox) {
  render::Aabb box;
  box.extend({-0.3, -0.2, -0.5});
  box.extend({0.4, 0.25, 0.1});
  const int W = 64, H = 48;
  int tested = 0;
  for (const render::dvec3& eye : {render::dvec3(0, 0, 3), render::dvec3(2, 1.5, 2),
                                   render::dvec3(-1.2, 0.1, 0.6), render::dvec3(0.1, -2, 0.2)}) {
    render::Camera cam(eye, render::dvec3(0.3, 0, 0), {0, 1, 0}, 50.0, W, H);
    int x0, y0, x1, y1;
    cam.footprint(box, x0, y0, x1, y1);
    EXPECT_LT(x1 - x0, W) << "the footprint should not be the whole image here";
    int hits = 0;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x)
        for (double j : {0.01, 0.5, 0.99}) {
          const render::Ray r = cam.ray(x + j, y + (1 - j));
          double t0, t1;
          if (!render::intersect(r, box, 0.0, 1e30, t0, t1)) continue;
          ++hits;
          EXPECT_TRUE(x >= x0 && x < x1 && y >= y0 && y < y1)
              << "pixel " << x << "," << y << " meets the box outside the footprint";
        }
    EXPECT_GT(hits, 20);
    ++tested;
  }
  EXPECT_EQ(tested, 4);
  // Eye inside the box: every pixel.
  render::Camera inside({0, 0, -0.2}, {0, 0, -1}, {0, 1, 0}, 50.0, W, H);
  int x0, y0, x1, y1;
  inside.footprint(box, x0, y0, x1, y1);
  EXPECT_EQ(x0, 0);
  EXPECT_EQ(y0, 0);
  EXPECT_EQ(x1, W);
  EXPECT_EQ(y1, H);
}

// Large images and light caches come zero-filled from page-aligned kernel memory (huge
// pages where offered); small ones from the usual allocator. Both behave as vectors.
TEST(PageBuffer, LargeBuffersAreZeroAlignedAndBehaveAsVectors) {
  fileio::Image big(1024, 1024);  // 16 MiB
  ASSERT_EQ(big.rgba.size(), size_t(1024) * 1024 * 4);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(big.rgba.data()) % (size_t(2) << 20), 0u);
  bool zero = true;
  for (float v : big.rgba) zero &= v == 0.f;
  EXPECT_TRUE(zero);
  big.px(1023, 1023)[3] = 0.5f;
  fileio::Image copy = big, moved = std::move(copy);
  EXPECT_EQ(moved.px(1023, 1023)[3], 0.5f);
  EXPECT_EQ(moved.rgba, big.rgba);
  fileio::Image small(8, 8);
  small.rgba.resize(size_t(1) << 20, 1.f);  // grows across the threshold: reallocated
  EXPECT_EQ(small.rgba[0], 0.f);
  EXPECT_EQ(small.rgba.back(), 1.f);
  void* p = fileio::allocatePages(3);
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(static_cast<unsigned char*>(p)[2], 0);
  fileio::freePages(p, 3);
}
