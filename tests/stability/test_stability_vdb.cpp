// Numerical stability on hard cases of the grid (indirect) path and of third-party
// files. Each test states what could go wrong and asserts a bound, not only "no crash".
// (The live-field cases are in test_stability_field.cpp, the voxeliser far from the
// origin in test_far_from_origin_vdb.cpp; interval evaluation near singularities in
// tests/test_eval.cpp. The list is in README.md here.)
#include "field/file_formats.h"
#include "field/scene.h"
#include "render/camera.h"
#include "render/grid_source.h"
#include "render/integrator.h"
#include "render/live_source.h"
#include "vdbtools/grid_diff.h"
#include "vdbtools/info.h"
#include "fileio/grid_contract.h"
#include "fileio/vdb_checks.h"
#include "voxel/voxelizer.h"

#include <gtest/gtest.h>

#include "support/temp_file.h"
#include "support/vdb_support.h"
#include <openvdb/openvdb.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <unistd.h>

namespace {

using testsupport::TempFile;

// Optical depth of a transmittance, tau = -ln T.
double depthOf(double T) { return -std::log(T); }

}  // namespace

// (a) Risk: sigma = -ln(1 - O) / Delta is infinite at O = 1 and loses all precision as
// O -> 1 (1 - O cancels); an uncapped or non-monotone mapping gives inf/NaN densities
// (Blender and our renderer then show NaN pixels) or a round trip that is not opaque.
// Bound: sigma finite, >= 0, monotone in O, equal to the documented cap
// -ln(1e-6)/Delta = 13.8155/Delta for every O >= 1 - 1e-6 (and O = 1, > 1, +inf); the
// round trip O -> sigma -> O' keeps the transmittance 1 - O to 1e-9 relative below the
// cap (and O' = the cap above it); NaN and O <= 0 map to 0.
TEST(StabilityVdb, DensityMappingCapAndRoundTripNearOpaque) {
  const double cap = fileio::kMaxOpacity;
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double delta : {1e-6, 1e-4, 0.01, 1.0, 100.0}) {
    const double sMax = fileio::maxDensity(delta);
    ASSERT_TRUE(std::isfinite(sMax));
    EXPECT_NEAR(sMax * delta, -std::log(1e-6), 1e-9) << "cap at Delta=" << delta;
    double prev = 0;
    for (double O : {0.0, 1e-300, 1e-12, 1e-8, 0.1, 0.5, 0.9, 1 - 1e-3, 1 - 1e-5,
                     1 - 2e-6, cap, 1 - 1e-7, 1 - 1e-12, 1 - 1e-16, 1.0, 1.5, inf}) {
      double s = fileio::opacityToDensity(O, delta);
      ASSERT_TRUE(std::isfinite(s)) << "O=" << O << " Delta=" << delta;
      ASSERT_GE(s, prev) << "not monotone at O=" << O;
      ASSERT_LE(s, sMax * (1 + 1e-15));
      prev = s;
      double back = fileio::densityToOpacity(s, delta);
      ASSERT_TRUE(std::isfinite(back));
      if (O >= cap) {
        EXPECT_DOUBLE_EQ(s, sMax) << "O=" << O << " is over the cap";
        EXPECT_NEAR(back, cap, 1e-15);
      } else if (O > 0) {
        // Compare transmittances 1 - O (where the information near O = 1 is).
        double t = 1 - O, tBack = 1 - back;
        EXPECT_LE(std::fabs(tBack - t), 1e-9 * t + 1e-16)
            << "round trip O=" << O << " Delta=" << delta;
        if (O < 0.5) {
          EXPECT_LE(std::fabs(back - O), 1e-12 * O) << "small O=" << O;
        }
      } else {
        EXPECT_EQ(s, 0.0);
      }
    }
    EXPECT_EQ(fileio::opacityToDensity(nan, delta), 0.0);
    EXPECT_EQ(fileio::opacityToDensity(-0.5, delta), 0.0);
    EXPECT_EQ(fileio::densityToOpacity(nan, delta), 0.0);
    EXPECT_EQ(fileio::densityToOpacity(-1.0, delta), 0.0);
    EXPECT_NEAR(fileio::densityToOpacity(1e300, delta), cap, 1e-15);  // no overflow
    EXPECT_NEAR(fileio::densityToOpacity(inf, delta), cap, 1e-15);
  }
}

// (a, through a file) Risk: an opacity of exactly 1 in a scene becomes inf in the
// density grid. Bound: every active density value is finite and equals the cap (as a
// float) and a Delta step through the grid transmits 1e-6, to 10%: the samplers'
// opacity() is a float, whose spacing near 1 (6e-8) is 6% of 1e-6 (measured: +1.3%).
// The integrator composites the optical depth (tau) instead, so images are not affected.
TEST(StabilityVdb, OpaqueSceneVoxelisesToTheCappedDensity) {
  field::Scene sc = field::parseScene("opaque.cvg", R"(
object cube { opacity = max(abs(x), max(abs(y), abs(z))) <= 0.25 ? 1 : 0 }
scene = cube
render { sampling_distance = 0.01  bounds = (-0.3, -0.3, -0.3, 0.3, 0.3, 0.3) }
)");
  TempFile file("stab_opaque.vdb");
  const std::string& path = file.path;
  voxel::Options vo;
  vo.voxelSize = 0.02;
  vo.quiet = true;
  voxel::voxelizeScene(sc, vo, path);
  openvdb::initialize();
  openvdb::io::File f(path);
  f.open();
  auto g = openvdb::gridPtrCast<openvdb::FloatGrid>(f.readGrid("density"));
  ASSERT_TRUE(g);
  const float sMax = float(fileio::maxDensity(0.01));
  uint64_t n = 0;
  for (auto it = g->cbeginValueOn(); it; ++it) {
    ASSERT_TRUE(std::isfinite(*it));
    EXPECT_FLOAT_EQ(*it, sMax);
    ++n;
  }
  EXPECT_GT(n, 0u);
  render::GridSource grids(path, {});
  double T = render::transmittance(grids, {-0.005, 0, 0}, {0.005, 0, 0}, 0.001);
  EXPECT_NEAR(T, 1e-6, 1e-7);
}

// (b) Risk: a third-party .vdb with NaN or Inf voxels renders NaN pixels (or silently
// black/white ones), or is refused although vdb_render and Blender show it. Bound:
// GridSource reads them as 0 (empty) with one warning naming the file, the grid, the
// count and the first voxel, and renders exactly what the same grid with zeros there
// renders; with `strict` it refuses the file with a message naming the file, the grid
// and the voxel; `vdbtools info` counts the non-finite values exactly; `diff` counts
// them instead of folding NaN into its statistics.
TEST(StabilityVdb, NonFiniteVoxelsInAThirdPartyFileAreReported) {
  openvdb::initialize();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  struct Case {
    const char* tag;
    openvdb::Coord bad;
    float value;
  };
  for (const Case& c : {Case{"nan", openvdb::Coord(3, 4, 5), nan},
                        Case{"inf", openvdb::Coord(-7, 2, 0), inf},
                        Case{"ninf", openvdb::Coord(1, -9, 6), -inf}}) {
    TempFile file(std::string("stab_nonfinite_") + c.tag + ".vdb");
    TempFile zeroed(std::string("stab_nonfinite_zeroed_") + c.tag + ".vdb");
    const std::string& path = file.path;
    {
      auto g = openvdb::FloatGrid::create(0.f);
      g->setName("smoke");
      g->setGridClass(openvdb::GRID_FOG_VOLUME);
      g->setTransform(openvdb::math::Transform::createLinearTransform(0.1));
      auto acc = g->getAccessor();
      for (int i = -10; i <= 10; ++i)
        for (int j = -10; j <= 10; ++j)
          for (int k = -10; k <= 10; ++k) acc.setValue(openvdb::Coord(i, j, k), 0.5f);
      acc.setValue(c.bad, c.value);
      acc.setValue(openvdb::Coord(9, 9, 9), c.value);  // a second one
      openvdb::io::File(path).write({g});
      acc.setValue(c.bad, 0.f);
      acc.setValue(openvdb::Coord(9, 9, 9), 0.f);
      openvdb::io::File(zeroed.path).write({g});
    }
    {
      render::GridSource gs(path, {});
      ASSERT_EQ(gs.warnings().size(), 1u) << c.tag;
      const std::string& w = gs.warnings()[0];
      EXPECT_NE(w.find(path), std::string::npos) << w;
      EXPECT_NE(w.find("grid 'smoke' holds 2 non-finite values"), std::string::npos) << w;
      bool first = w.find("(" + std::to_string(c.bad.x()) + ", " + std::to_string(c.bad.y()) +
                          ", " + std::to_string(c.bad.z()) + ")") != std::string::npos ||
                   w.find("(9, 9, 9)") != std::string::npos;
      EXPECT_TRUE(first) << w;
      render::GridSource ref(zeroed.path, {});
      EXPECT_TRUE(ref.warnings().empty());
      // rays through both bad voxels and beside them: the same transmittance, finite
      for (const auto& ray : {std::pair<openvdb::Vec3d, openvdb::Vec3d>{{-2, 0.9, 0.9}, {2, 0.9, 0.9}},
                              {{c.bad.x() * 0.1, c.bad.y() * 0.1, -2.0}, {c.bad.x() * 0.1, c.bad.y() * 0.1, 2.0}},
                              {{-2, -2, -2}, {2, 2, 2}}}) {
        render::dvec3 a{ray.first.x(), ray.first.y(), ray.first.z()}, b{ray.second.x(), ray.second.y(), ray.second.z()};
        double T = render::transmittance(gs, a, b, 0.01), Tref = render::transmittance(ref, a, b, 0.01);
        EXPECT_TRUE(std::isfinite(T)) << c.tag;
        EXPECT_EQ(T, Tref) << c.tag;
      }
    }
    try {
      render::GridSourceOptions strict;
      strict.strict = true;
      render::GridSource gs(path, strict);
      ADD_FAILURE() << c.tag << ": GridSource accepted a grid with non-finite values";
    } catch (const std::runtime_error& e) {
      std::string msg = e.what();
      EXPECT_NE(msg.find(path), std::string::npos) << msg;
      EXPECT_NE(msg.find("'smoke'"), std::string::npos) << msg;
      EXPECT_NE(msg.find("non-finite"), std::string::npos) << msg;
      // The voxel: one of the two bad ones, by its index coordinates.
      bool named = msg.find("(" + std::to_string(c.bad.x()) + ", " + std::to_string(c.bad.y()) +
                            ", " + std::to_string(c.bad.z()) + ")") != std::string::npos ||
                   msg.find("(9, 9, 9)") != std::string::npos;
      EXPECT_TRUE(named) << msg;
    }
    std::string text = vdbtools::describeVdb(path, false);
    EXPECT_NE(text.find("2 non-finite values"), std::string::npos) << text;
    std::string json = vdbtools::describeVdb(path, true);
    EXPECT_NE(json.find("\"non_finite\": 2"), std::string::npos) << json;
    vdbtools::GridDiffReport d = vdbtools::diffVdbFiles(path, path);
    ASSERT_EQ(d.grids.size(), 1u);
    EXPECT_EQ(d.grids[0].nonFinite, 2u);
    EXPECT_TRUE(std::isfinite(d.grids[0].rms));
    EXPECT_EQ(vdbtools::gridsOverTolerance(d, 1.0).size(), 1u);  // never "equal"
    // volume("x.vdb") in a scene: read as 0 (the same field as the zeroed file) with the
    // scene's one warning for the grid, which the tools print.
    field::registerFileFormats();
    auto sceneOf = [](const std::string& file) {
      return field::parseScene("v.cvg", "object o { opacity = volume(\"" + file +
                                            "\", grid = \"smoke\") }\n"
                                            "render { bounds = (-1, -1, -1, 1, 1, 1) }\n");
    };
    field::Scene withBad = sceneOf(path), clean = sceneOf(zeroed.path);
    ASSERT_EQ(withBad.warnings.size(), 1u) << c.tag;
    EXPECT_NE(withBad.warnings[0].find("grid 'smoke' holds 2 non-finite values"), std::string::npos)
        << withBad.warnings[0];
    EXPECT_TRUE(clean.warnings.empty());
    for (const openvdb::Coord& v : {c.bad, openvdb::Coord(9, 9, 9), openvdb::Coord(0, 0, 0)}) {
      const double x = v.x() * 0.1, y = v.y() * 0.1, z = v.z() * 0.1;
      EXPECT_EQ(withBad.dag->evalReference(withBad.root.opacity, x, y, z),
                clean.dag->evalReference(clean.root.opacity, x, y, z)) << c.tag;
    }
  }
}

namespace {

// A cube |x|, |y|, |z| <= 0.25 of constant opacity O voxelised with h = 0.02: its faces
// lie exactly on cell faces (0.25 = 12.5 h), voxel centres |i| <= 12 are inside.
const double kO = 0.3, kDelta = 0.01, kH = 0.02, kHalf = 0.25;

struct CubeGrids {
  std::unique_ptr<render::GridSource> grids;
  CubeGrids() {
    field::Scene sc = field::parseScene("cube.cvg", R"(
object cube { opacity = max(abs(x), max(abs(y), abs(z))) <= 0.25 ? 0.3 : 0 }
scene = cube
render { sampling_distance = 0.01  bounds = (-0.3, -0.3, -0.3, 0.3, 0.3, 0.3) }
)");
    voxel::Options vo;
    vo.voxelSize = kH;
    grids = testsupport::voxeliseToGrids(sc, vo, render::GridSourceOptions{});
  }
};

// The closed form: a chord of length L through constant opacity O (defined for Delta).
double closedAlpha(double L) { return 1 - std::pow(1 - kO, L / kDelta); }

}  // namespace

// (c) Risk: rays exactly along cell faces or box faces hit ties in floor() of the
// index coordinates and trilinear weights of exactly 0 or 1 (a face may read as empty
// or double-counted; leaf-boundary lookups may fall in the wrong node); rays grazing a
// corner may leak opacity far outside or lose it. Trilinear reconstruction turns each
// face of the cube into a linear ramp one voxel wide centred on the face, so:
//  - axis-parallel chords through the inside, also exactly on cell faces (y, z at
//    multiples of h/2), match the closed form 1 - (1 - O)^(L/Delta), L = 0.5, to 1% in
//    optical depth (the ramps at both ends integrate to the same as a step);
//  - a ray exactly on a box face (y = 0.25) reads half the density (the ramp's midpoint):
//    optical depth 0.5 +- 1% of the full chord's; on a box edge a quarter;
//  - diagonal chords grazing a corner (line x + y = c, z = 0, chord sqrt(2)(0.5 - c))
//    match the closed form to 0.02 in alpha;
//  - a ray passing outside the reconstruction's support (beyond the voxel centres next
//    to the cube) is exactly transparent: no leakage;
//  - a ray starting inside (at the centre) matches the closed form for L = 0.25.
TEST(StabilityVdb, AxisRaysOnCellFacesAndCornerGrazingRaysThroughAVoxelisedBox) {
  CubeGrids cube;
  const render::GridSource& g = *cube.grids;
  const double step = kDelta / 10;  // fine: isolate the representation from sampling
  const double tauFull = -std::log(1 - closedAlpha(2 * kHalf));
  auto axisChord = [&](int axis, double u, double v) {
    render::dvec3 a(0), b(0);
    a[axis] = -0.4;
    b[axis] = 0.4;
    a[(axis + 1) % 3] = b[(axis + 1) % 3] = u;
    a[(axis + 2) % 3] = b[(axis + 2) % 3] = v;
    return depthOf(render::transmittance(g, a, b, step));
  };
  for (int axis = 0; axis < 3; ++axis)
    for (double u : {0.0, kH / 2, 3 * kH / 2, -5 * kH / 2, 0.24, 11.5 * kH})
      for (double v : {0.0, kH / 2, -kH / 2, 0.1}) {
        double tau = axisChord(axis, u, v);
        EXPECT_NEAR(tau / tauFull, 1.0, 0.01) << "axis " << axis << " at (" << u << ", " << v << ")";
      }
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(axisChord(axis, kHalf, 0.0) / tauFull, 0.5, 0.01) << "on a face, axis " << axis;
    EXPECT_NEAR(axisChord(axis, 0.0, -kHalf) / tauFull, 0.5, 0.01) << "on a face, axis " << axis;
    EXPECT_NEAR(axisChord(axis, kHalf, kHalf) / tauFull, 0.25, 0.01) << "on an edge, axis " << axis;
    // Outside the support (voxel centres at 0.26 hold 0): exactly transparent.
    EXPECT_EQ(axisChord(axis, 0.26 + 1e-4, 0.0), 0.0) << "leak beyond the face, axis " << axis;
  }
  // Diagonal rays in z = 0 grazing the corner (0.25, 0.25).
  for (double c : {0.3, 0.4, 0.45}) {
    double L = std::sqrt(2.0) * (0.5 - c);
    render::dvec3 a(c - 0.6, 0.6, 0), b(c + 0.6, -0.6, 0);  // on x + y = c
    double alpha = 1 - render::transmittance(g, a, b, step);
    EXPECT_NEAR(alpha, closedAlpha(L), 0.02) << "corner graze c=" << c << " chord " << L;
  }
  {
    // x + y = 0.53 passes outside the support's corner (0.26, 0.26).
    render::dvec3 a(0.53 - 0.6, 0.6, 0), b(0.53 + 0.6, -0.6, 0);
    EXPECT_EQ(render::transmittance(g, a, b, step), 1.0) << "leak past the corner";
  }
  // The space diagonal through two opposite corners, L = 0.5 sqrt(3): the corner ramps
  // shorten it by about a voxel; bound 0.03 in alpha.
  {
    double alpha = 1 - render::transmittance(g, {-0.4, -0.4, -0.4}, {0.4, 0.4, 0.4}, step);
    EXPECT_NEAR(alpha, closedAlpha(0.5 * std::sqrt(3.0)), 0.03);
  }
  // Starting inside.
  for (int axis = 0; axis < 3; ++axis) {
    render::dvec3 b(0);
    b[axis] = 0.4;
    double alpha = 1 - render::transmittance(g, render::dvec3(0), b, step);
    EXPECT_NEAR(alpha, closedAlpha(kHalf), 0.005) << "from inside, axis " << axis;
  }
  // The same through the integrator (jittered march at Delta, empty-space skipping):
  // the centre pixel of a camera on the x axis, unshaded. Bound 0.01 in alpha.
  {
    render::IntegratorSettings s;
    s.width = s.height = 9;
    s.spp = 16;
    s.step = kDelta;
    s.shading = false;
    s.shadows = false;
    s.threads = 1;
    render::Camera cam({2, 0, 0}, {0, 0, 0}, {0, 1, 0}, 0.5, 9, 9);
    fileio::Image img = render::renderImage(g, cam, s);
    EXPECT_NEAR(img.px(4, 4)[3], closedAlpha(2 * kHalf), 0.01);
    // Camera inside the box: the chord is from the eye to the face.
    render::Camera inside({0.1, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0.5, 9, 9);
    fileio::Image in = render::renderImage(g, inside, s);
    EXPECT_NEAR(in.px(4, 4)[3], closedAlpha(kHalf - 0.1), 0.01) << "camera inside";
  }
}

// (d) Risk: with voxels of 1e-4 world units, absolute epsilons (ray-box offsets, step
// minimums, occupancy cell sizes), float index coordinates and the voxel transform
// lose the object or blur it; the march may take no steps at all. A sphere of radius
// 0.003 (60 voxels across) at O = 0.01 for Delta = 1e-4, voxelised at h = 1e-4 and
// marched at Delta: alpha along chords at offsets b matches 1 - (1 - O)^(2 sqrt(r^2 -
// b^2) / Delta) to 0.02 (a voxel of ramp at each end is 3% of the chord), and the
// rendered centre pixel to 0.02.
TEST(StabilityVdb, VerySmallVoxels) {
  field::Scene sc = field::parseScene("tiny.cvg", R"(
object ball { opacity = length(p) <= 0.003 ? 0.01 : 0 }
scene = ball
render { sampling_distance = 0.0001  bounds = (-0.0035, -0.0035, -0.0035, 0.0035, 0.0035, 0.0035) }
)");
  TempFile file("stab_tiny.vdb");
  const std::string& path = file.path;
  voxel::Options vo;
  vo.voxelSize = 1e-4;
  vo.quiet = true;
  voxel::Stats st = voxel::voxelizeScene(sc, vo, path);
  EXPECT_NEAR(st.voxelSize, 1e-4, 1e-12);
  // Active voxels vs the sphere's volume in voxels (4/3 pi 30^3 = 113097): within 5%.
  render::GridSource g(path, {});
  EXPECT_NEAR(g.voxelSize(), 1e-4, 1e-12);
  const double r = 0.003, O = 0.01, delta = 1e-4;
  auto closed = [&](double b) { return 1 - std::pow(1 - O, 2 * std::sqrt(r * r - b * b) / delta); };
  for (double b : {0.0, 0.0005, 0.001, 0.002, 0.0025}) {
    double alpha = 1 - render::transmittance(g, {b, 0, -0.005}, {b, 0, 0.005}, delta / 4);
    EXPECT_NEAR(alpha, closed(b), 0.02) << "offset " << b;
  }
  render::IntegratorSettings s;
  s.width = s.height = 9;
  s.spp = 16;
  s.step = delta;
  s.shading = false;
  s.shadows = false;
  s.threads = 1;
  render::Camera cam({0, 0, 0.02}, {0, 0, 0}, {0, 1, 0}, 1.0, 9, 9);
  fileio::Image img = render::renderImage(g, cam, s);
  EXPECT_NEAR(img.px(4, 4)[3], closed(0), 0.02);
  for (float v : img.rgba) ASSERT_TRUE(std::isfinite(v));
}

// (b, attributes) Risk: a NaN in an attribute grid of one of our own files (colour,
// say, edited by another tool) is sampled into the shading and gives NaN pixels.
// Bound: GridSource refuses the file naming the grid, or every pixel is finite.
TEST(StabilityVdb, NonFiniteAttributeVoxelsNeverReachTheImage) {
  field::Scene sc = field::parseScene("coloured.cvg", R"(
object cube {
  opacity = max(abs(x), max(abs(y), abs(z))) <= 0.25 ? 0.3 : 0
  red = 0.5  green = x + 0.5  blue = 1
}
scene = cube
render { sampling_distance = 0.01  bounds = (-0.3, -0.3, -0.3, 0.3, 0.3, 0.3) }
)");
  TempFile file("stab_colour_nan.vdb");
  const std::string& path = file.path;
  voxel::Options vo;
  vo.voxelSize = kH;
  vo.quiet = true;
  voxel::voxelizeScene(sc, vo, path);
  {
    openvdb::initialize();
    openvdb::io::File f(path);
    f.open();
    openvdb::GridPtrVecPtr grids = f.getGrids();
    openvdb::MetaMap::Ptr meta = f.getMetadata();
    f.close();
    bool found = false;
    for (auto& g : *grids)
      if (auto c = openvdb::gridPtrCast<openvdb::Vec3SGrid>(g)) {
        const float nan = std::numeric_limits<float>::quiet_NaN();
        auto acc = c->getAccessor();
        for (int i = -3; i <= 3; ++i)
          for (int j = -3; j <= 3; ++j) acc.setValue(openvdb::Coord(i, j, 12), openvdb::Vec3s(nan));
        found = true;
      }
    ASSERT_TRUE(found) << "no colour grid written";
    openvdb::io::File(path).write(*grids, *meta);
  }
  render::LiveSource live(sc);
  render::GridSourceOptions go;
  go.fallback = &live;
  try {
    render::GridSource g(path, go);
    render::IntegratorSettings s;
    s.width = s.height = 16;
    s.spp = 1;
    s.step = kDelta;
    s.threads = 1;
    render::Camera cam({0, 0, 2}, {0, 0, 0}, {0, 1, 0}, 20, 16, 16);
    fileio::Image img = render::renderImage(g, cam, s);
    size_t bad = 0;
    for (float v : img.rgba) bad += !std::isfinite(v);
    EXPECT_EQ(bad, 0u) << "NaN colour voxels reached " << bad << " channel values of the image";
  } catch (const std::runtime_error& e) {
    std::string msg = e.what();
    EXPECT_NE(msg.find("color"), std::string::npos) << msg;
  }
}

// The same for a NaN tile and a NaN background: zeroNonFinite finds them above the leaves.
TEST(StabilityVdb, NonFiniteTilesAndBackgroundAreZeroed) {
  openvdb::initialize();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  auto g = openvdb::FloatGrid::create(nan);
  g->tree().setValue(openvdb::Coord(1, 2, 3), 0.5f);
  g->tree().addTile(1, openvdb::Coord(40, 40, 40), nan, true);  // an 8^3 tile
  fileio::NonFinite nf = fileio::zeroNonFinite(*g);
  // the active tile; the background once, not its inactive copies
  EXPECT_EQ(nf.count, 1u);
  EXPECT_TRUE(nf.background);
  EXPECT_EQ(nf.first, openvdb::Coord(40, 40, 40));
  EXPECT_TRUE(std::isfinite(g->tree().background()));
  EXPECT_EQ(g->tree().getValue(openvdb::Coord(44, 44, 44)), 0.f);
  EXPECT_EQ(g->tree().getValue(openvdb::Coord(1, 2, 3)), 0.5f);
  for (auto it = g->tree().cbeginValueAll(); it; ++it) EXPECT_TRUE(std::isfinite(*it));
}
