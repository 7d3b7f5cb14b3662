// The cell walk on grids (render/src/sample_schedule.h) against truth: the optical
// depth of random trilinear grids along random rays against a high-order quadrature of
// the same sampler (cubic and rotated, non-cubic voxels), a homogeneous block against
// its closed form, a render that no step parameter changes, the same image for any
// thread count with the adaptive anti-aliasing, a dense fog's light within the
// tolerance at a .vdb's default light cache, and npr's colour refined along cell pieces.
#include "render/camera.h"
#include "render/grid_source.h"
#include "render/integrator.h"
#include "render/live_source.h"
#include "render/npr.h"
#include "render/scene_setup.h"
#include "support/render_settings.h"
#include "support/vdb_support.h"

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <cmath>
#include <memory>
#include <random>

using namespace render;

namespace {

// A fog grid of random densities in [0, 2] over n^3 voxels, with `xf`.
openvdb::FloatGrid::Ptr randomGrid(int n, openvdb::math::Transform::Ptr xf, unsigned seed) {
  auto g = openvdb::FloatGrid::create(0.f);
  g->setTransform(xf);
  g->setGridClass(openvdb::GRID_FOG_VOLUME);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 2.f);
  auto acc = g->getAccessor();
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) acc.setValue(openvdb::Coord(i, j, k), u(rng));
  return g;
}

// The optical depth integral(tau(t)) dt / Delta from a to b by composite 3-point
// Gauss-Legendre over `pieces` equal pieces, sampling the source's own sampler (each
// piece far smaller than a cell: the kinks of the trilinear model at cell faces cost
// at most a piece's share).
double referenceDepth(const FieldSource& src, const dvec3& a, const dvec3& b, int pieces) {
  auto S = src.makeSampler();
  const double len = glm::length(b - a), h = len / pieces;
  const double g = std::sqrt(0.6), w[3] = {5.0 / 9, 8.0 / 9, 5.0 / 9}, x[3] = {-g, 0, g};
  double sum = 0;
  for (int p = 0; p < pieces; ++p)
    for (int q = 0; q < 3; ++q) {
      const double t = (p + 0.5 + 0.5 * x[q]) * h;
      const dvec3 pt = a + (b - a) * (t / len) - src.origin();
      float fx = float(pt.x), fy = float(pt.y), fz = float(pt.z), tau;
      S->opticalDepth(&fx, &fy, &fz, &tau, 1);
      sum += 0.5 * h * w[q] * tau;
    }
  return sum / src.samplingDistance();
}

void expectExactAlongRandomRays(const FieldSource& src, const Aabb& box, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  auto inBox = [&] {
    return box.lo + dvec3(u(rng), u(rng), u(rng)) * box.size();
  };
  double worst = 0;
  for (int r = 0; r < 60; ++r) {
    // From inside or outside the grid to a point inside: grazing and steep rays alike.
    dvec3 a = inBox(), b = inBox();
    if (r % 3 == 0) a = box.center() + 1.5 * (a - box.center());
    uint64_t n = 0;
    const double got = adaptiveOpticalDepth(src, a, b, 0, 1.0 / 255, true, &n);
    const double ref = referenceDepth(src, a, b, 20000);
    ASSERT_TRUE(std::isfinite(got));
    if (ref == 0) {  // (a segment in the apron beyond the outermost voxel centres)
      EXPECT_EQ(got, 0);
      continue;
    }
    worst = std::max(worst, std::abs(got - ref) / ref);
    // Shadow rays: the same exact depth, to float rounding (their block sums take other
    // sample points: 2.6e-6 relative seen on the rotated grid in clang's sanitizer build,
    // under 2e-6 with gcc).
    const double shadow = adaptiveOpticalDepth(src, a, b, 0, 1.0 / 255, false);
    EXPECT_NEAR(shadow, ref, 5e-6 * ref);
  }
  std::printf("cell walk vs 3-point Gauss-Legendre x 20000: worst relative error %.2e\n", worst);
  EXPECT_LT(worst, 2e-6);
}

}  // namespace

TEST(CellWalk, OpticalDepthIsExactForTheTrilinearModel) {
  openvdb::initialize();
  auto src = testsupport::gridSourceOf(*randomGrid(12, openvdb::math::Transform::createLinearTransform(0.1), 1));
  CellLattice lat;
  ASSERT_TRUE(src->cellLattice(lat));
  expectExactAlongRandomRays(*src, src->bounds(), 2);
}

TEST(CellWalk, OpticalDepthIsExactOnRotatedNonCubicVoxels) {
  openvdb::initialize();
  openvdb::math::Mat4d m = openvdb::math::Mat4d::identity();
  m.preScale(openvdb::Vec3d(0.07, 0.1, 0.13));
  m.postRotate(openvdb::math::Z_AXIS, 0.6);
  m.postRotate(openvdb::math::X_AXIS, -0.35);
  m.postTranslate(openvdb::Vec3d(0.3, -0.2, 0.1));
  auto src = testsupport::gridSourceOf(*randomGrid(12, openvdb::math::Transform::createLinearTransform(m), 3));
  CellLattice lat;
  ASSERT_TRUE(src->cellLattice(lat));
  expectExactAlongRandomRays(*src, src->bounds(), 4);
}

// A homogeneous block (an active tile and the leaves around it all one density): the
// optical depth is density * extinction * length / voxel, in one sample per 8^3 block
// for shadow rays, and dense matter (optical depth 40 per voxel) loses nothing.
TEST(CellWalk, HomogeneousBlockMatchesItsClosedForm) {
  openvdb::initialize();
  auto g = openvdb::FloatGrid::create(0.f);
  g->setTransform(openvdb::math::Transform::createLinearTransform(0.1));
  g->setGridClass(openvdb::GRID_FOG_VOLUME);
  const float density = 25.f;  // x (absorb 0.1 + scatter 1.5) = 40 per voxel
  g->fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(31)), density, true);
  auto src = testsupport::gridSourceOf(*g);
  // Along x through the middle, from outside to 1.3 units (13 voxels) in: the ramp in
  // the first cell (from the background 0 outside voxel 0 to the density) and then the
  // constant.
  const dvec3 a(-0.5, 1.55, 1.55), b(1.3, 1.55, 1.55);
  uint64_t n = 0;
  const double got = adaptiveOpticalDepth(*src, a, b, 0, 1.0 / 255, false, &n);
  // Voxel centres at i * 0.1: density 0 at x <= -0.1, linear to `density` at 0, then
  // constant: 0.5 voxel of ramp at half the density ... per voxel length 0.1.
  const double k = 1.6 * density;  // tau per voxel
  const double expect = k * (0.5 * 1.0 + 13.0);
  EXPECT_NEAR(got, expect, 1e-5 * expect);
  EXPECT_LT(n, 12u) << "constant blocks are one sample each for shadow rays";
  const double primary = adaptiveOpticalDepth(*src, a, b, 0, 1.0 / 255, true);
  EXPECT_NEAR(primary, expect, 1e-5 * expect);
}

namespace {

fileio::Image renderFog(const FieldSource& src, double step, Stepping stepping, int threads,
                        bool antiAlias) {
  IntegratorSettings s;
  s.width = s.height = 40;
  s.step = step;
  s.stepping = stepping;
  s.shadowCache = false;  // exact shadow rays: the cache's spacing is a step parameter
  s.threads = threads;
  s.adaptivePixels = antiAlias;
  s.lights.push_back(LightDesc{});
  const Aabb b = src.bounds();
  Camera cam(b.center() + dvec3(0.4, 0.7, 2.2), b.center(), {0, 1, 0}, 40, s.width, s.height);
  return renderImage(src, cam, s);
}

}  // namespace

TEST(CellWalk, GridRenderDoesNotDependOnTheStep) {
  openvdb::initialize();
  auto src = testsupport::gridSourceOf(*randomGrid(16, openvdb::math::Transform::createLinearTransform(0.05), 5));
  fileio::Image a = renderFog(*src, 0.02, Stepping::Adaptive, 2, false);
  fileio::Image b = renderFog(*src, 0.11, Stepping::Adaptive, 2, false);
  EXPECT_EQ(a.rgba, b.rgba) << "the cell walk's samples do not depend on the step";
  // The fixed lattice at the same two steps differs (the test can fail).
  fileio::Image fa = renderFog(*src, 0.02, Stepping::Fixed, 2, false);
  fileio::Image fb = renderFog(*src, 0.11, Stepping::Fixed, 2, false);
  EXPECT_NE(fa.rgba, fb.rgba);
}

TEST(CellWalk, SameImageForAnyThreadCountWithAntiAliasing) {
  openvdb::initialize();
  auto src = testsupport::gridSourceOf(*randomGrid(16, openvdb::math::Transform::createLinearTransform(0.05), 6));
  fileio::Image one = renderFog(*src, 0, Stepping::Adaptive, 1, true);
  fileio::Image two = renderFog(*src, 0, Stepping::Adaptive, 2, true);
  EXPECT_EQ(one.rgba, two.rgba);
  fileio::Image again = renderFog(*src, 0, Stepping::Adaptive, 2, true);
  EXPECT_EQ(two.rgba, again.rgba);
}

TEST(CellWalk, ADenseFogsCachedLightStaysWithinTheTolerance) {
  // Random densities in [0, 40] (tau up to 64 per voxel: a shadow ray's transmittance
  // falls by orders of magnitude within one cache cell), lit through the light cache as
  // a .vdb is by default (vertices a voxel apart, no spread cap): the tolerance's budget
  // must give the samples that need it their own shadow ray. Against exact rays.
  openvdb::initialize();
  auto g = randomGrid(16, openvdb::math::Transform::createLinearTransform(0.05), 9);
  for (auto it = g->beginValueOn(); it; ++it) it.setValue(20.f * *it);
  auto src = testsupport::gridSourceOf(*g);
  IntegratorSettings s;
  s.width = s.height = 40;
  s.lights.push_back(LightDesc{});
  const Aabb b = src->bounds();
  Camera cam(b.center() + dvec3(0.4, 0.7, 2.2), b.center(), {0, 1, 0}, 40, s.width, s.height);
  s.shadowCache = false;
  const fileio::Image exact = renderImage(*src, cam, s);
  s.shadowCache = true;
  s.shadowCacheSpacing = 0.05;
  s.shadowCacheSpread = 1.0;
  const fileio::Image cached = renderImage(*src, cam, s);
  double sum = 0;
  for (size_t i = 0; i < exact.rgba.size(); i += 4)
    for (int k = 0; k < 3; ++k) sum += std::pow(double(cached.rgba[i + k]) - exact.rgba[i + k], 2);
  const double rmse = std::sqrt(sum / (3.0 * exact.rgba.size() / 4));
  std::printf("dense fog, cached light against exact rays: RMSE %.5f\n", rmse);
  EXPECT_LE(rmse, 1.0 / 255);
}

TEST(CellWalk, NprColourAlongACellPieceIsRefined) {
  // A slab of constant opacity whose colour turns over twice a voxel along the rays,
  // voxelised (the colour grid holds it) and rendered with an npr block that thresholds
  // the colour: a step function along each cell piece, which npr's refinement resolves
  // on the cell walk as on the interval bisection. Against the fixed lattice at 1/64 of
  // the step on the same grids.
  openvdb::initialize();
  auto sc = testsupport::scene(R"(
object slab { opacity = abs(z) < 0.05 && abs(x) < 0.5 && abs(y) < 0.5 ? 0.3 : 0
  red = 0.5 + 0.5 * sin(150 * z + 6 * x)  green = 0.5  blue = 0.5 }
npr { opacity = O  red = R > 0.5 ? 1 : 0  green = G  blue = B }
camera { eye = (0.2, 0.1, 2)  look_at = (0, 0, 0)  up = (0, 1, 0)  fov = 25 }
render { sampling_distance = 0.01  bounds = (-0.6, -0.6, -0.6, 0.6, 0.6, 0.6) }
)");
  LiveSource live(sc);
  voxel::Options vo;
  vo.resolution = 96;
  auto grids = testsupport::voxeliseToGrids(sc, vo, indirectOptions(sc, live));
  const int W = 24, H = 24;
  const Camera cam = cameraFromScene(sc, W, H);
  IntegratorSettings rs = testsupport::flatSettings(W, H, 0.01 / 64);
  rs.stepping = Stepping::Fixed;
  IntegratorSettings s = testsupport::flatSettings(W, H, 0.01);
  rs.npr = s.npr = NprProgram::compile(sc, grids->origin());
  ASSERT_TRUE(s.npr);
  const fileio::Image ref = renderImage(*grids, cam, rs), img = renderImage(*grids, cam, s);
  double sum = 0;
  for (size_t i = 0; i < img.rgba.size(); i += 4)
    for (int k = 0; k < 3; ++k) sum += std::pow(double(img.rgba[i + k]) - ref.rgba[i + k], 2);
  const double rmse = std::sqrt(sum / (3.0 * img.rgba.size() / 4));
  std::printf("npr on the cell walk against the fixed lattice at step/64: RMSE %.5f\n", rmse);
  // Measured: 0.053 without the refinement on the cell walk, 0.016 with it. Not within
  // 4E: a cell's two Gauss points each stand for half of it, but are refined over the
  // piece centred on them, which is shifted by 0.08 of its length (the schedule does not
  // tell the sample where its half starts).
  EXPECT_LE(rmse, 0.03);
}
