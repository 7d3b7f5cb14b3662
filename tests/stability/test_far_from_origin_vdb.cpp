// Numerical stability of the voxeliser far from the world origin (OpenVDB; built into
// fieldvol_vdb_tests).
//
// Risk: the fields are evaluated at float coordinates. Around x = 1e5 the spacing of
// floats is 2^-7 = 0.0078, so a sphere of radius 0.01 voxelised at h = 0.0005 would be
// sampled on a lattice of 0.0078 instead of 0.0005 (a handful of distinct values, a
// blocky and shifted ball), and its attributes likewise. The voxeliser compiles the
// fields in a local frame (origin on the voxel lattice at the centre of the bounds) and
// evaluates at local coordinates, intervals included.
//
// Bound: for a sphere of radius 0.01 at (1e5, 0, 0) with the radial opacity
// O(p) = 0.5 max(0, 1 - |p - c| / 0.01) and red = 0.5 + 20 (x - 1e5), every voxel of
// the index box holds the analytic opacity at its centre (O = densityToOpacity of the
// stored density, 0 where inactive) to 1e-5, and every active voxel the analytic red to
// 1e-5. (Float evaluation in the local frame errs by about 1e-7; the world-frame
// evaluation erred by up to 0.2 in opacity and 0.08 in red.) The same sphere at the
// origin meets the same bound, and the far grid equals the near one voxel for voxel
// (shifted by the index of the centre) to 1e-5.
#include "field/scene.h"
#include "fileio/grid_contract.h"
#include "voxel/voxelizer.h"

#include <gtest/gtest.h>

#include "support/temp_file.h"
#include <openvdb/openvdb.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <unistd.h>

namespace {

const double kR = 0.01, kO = 0.5, kDelta = 0.001, kH = 0.0005;

std::string tempPath(const std::string& tag) { return testsupport::tempPath("far_" + tag + ".vdb"); }

struct Voxelised {
  std::string path;
  voxel::Stats stats;
  openvdb::FloatGrid::Ptr density;
  openvdb::Vec3SGrid::Ptr color;
  ~Voxelised() { std::remove(path.c_str()); }
};

// The ball centred at (cx, 0, 0), voxelised with h = 0.0005 over its bounds +- 0.015.
void voxeliseBall(double cx, const std::string& tag, Voxelised& out) {
  char text[1024];
  std::snprintf(text, sizeof text,
                "object ball {\n"
                "  opacity = %.17g * max(0, 1 - length(p - vec3(%.17g, 0, 0)) / %.17g)\n"
                "  red = 0.5 + 20 * (x - %.17g)\n"
                "}\n"
                "scene = ball\n"
                "render { sampling_distance = %.17g  bounds = (%.17g, -0.015, -0.015, %.17g, "
                "0.015, 0.015) }\n",
                kO, cx, kR, cx, kDelta, cx - 0.015, cx + 0.015);
  field::Scene sc = field::parseScene(tag + ".cvg", text);
  out.path = tempPath(tag);
  voxel::Options vo;
  vo.voxelSize = kH;
  vo.quiet = true;
  out.stats = voxel::voxelizeScene(sc, vo, out.path);
  openvdb::initialize();
  openvdb::io::File f(out.path);
  f.open();
  out.density = openvdb::gridPtrCast<openvdb::FloatGrid>(f.readGrid("density"));
  out.color = openvdb::gridPtrCast<openvdb::Vec3SGrid>(f.readGrid("color"));
  f.close();
}

struct Errors {
  double opacity = 0, red = 0;
  uint64_t voxels = 0, active = 0;
};

// Max errors against the analytic fields at the voxel centres (world i*h, in double).
Errors measure(const Voxelised& v, double cx) {
  Errors e;
  auto dacc = v.density->getConstAccessor();
  auto cacc = v.color->getConstAccessor();
  const auto& st = v.stats;
  for (int i = st.indexMin[0]; i <= st.indexMax[0]; ++i)
    for (int j = st.indexMin[1]; j <= st.indexMax[1]; ++j)
      for (int k = st.indexMin[2]; k <= st.indexMax[2]; ++k) {
        openvdb::Coord c(i, j, k);
        openvdb::Vec3d w = v.density->indexToWorld(c);
        double dx = w[0] - cx, r = std::sqrt(dx * dx + w[1] * w[1] + w[2] * w[2]);
        double exact = kO * std::max(0.0, 1 - r / kR);
        double got = fileio::densityToOpacity(dacc.getValue(c), kDelta);
        e.opacity = std::max(e.opacity, std::fabs(got - exact));
        ++e.voxels;
        if (dacc.isValueOn(c)) {
          ++e.active;
          double red = 0.5 + 20 * dx;
          e.red = std::max(e.red, std::fabs(double(cacc.getValue(c)[0]) - red));
        }
      }
  return e;
}

}  // namespace

TEST(StabilityFar, SmallSphereFarFromTheOriginVoxelisesAsNearTheOrigin) {
  const double far = 1e5;
  Voxelised n, f;
  voxeliseBall(0.0, "near", n);
  voxeliseBall(far, "far", f);
  ASSERT_TRUE(n.density && n.color && f.density && f.color);
  EXPECT_EQ(f.density->transform(), n.density->transform()) << "voxel (i,j,k) centred at (i,j,k) h";
  Errors en = measure(n, 0.0), ef = measure(f, far);
  std::printf("far from the origin: max opacity error %.3g near, %.3g at x = 1e5; max red "
              "error %.3g near, %.3g at x = 1e5 (%llu voxels, %llu / %llu active)\n",
              en.opacity, ef.opacity, en.red, ef.red, (unsigned long long)ef.voxels,
              (unsigned long long)en.active, (unsigned long long)ef.active);
  // 4/3 pi (0.01 / 0.0005)^3 = 33510 voxel centres inside the ball.
  EXPECT_NEAR(double(en.active), 33510, 0.05 * 33510);
  EXPECT_LT(en.opacity, 1e-5);
  EXPECT_LT(en.red, 1e-5);
  EXPECT_LT(ef.opacity, 1e-5) << "the far ball's density is not the analytic one";
  EXPECT_LT(ef.red, 1e-5) << "the far ball's colour is not the analytic one";

  // Voxel for voxel: far voxel (ic + i, j, k) against near voxel (i, j, k).
  const int ic = int(std::lround(far / kH));
  auto na = n.density->getConstAccessor();
  auto fa = f.density->getConstAccessor();
  double worst = 0;
  uint64_t topologyDiffers = 0;
  const auto& st = n.stats;
  for (int i = st.indexMin[0]; i <= st.indexMax[0]; ++i)
    for (int j = st.indexMin[1]; j <= st.indexMax[1]; ++j)
      for (int k = st.indexMin[2]; k <= st.indexMax[2]; ++k) {
        openvdb::Coord cn(i, j, k), cf(ic + i, j, k);
        double a = fileio::densityToOpacity(na.getValue(cn), kDelta);
        double b = fileio::densityToOpacity(fa.getValue(cf), kDelta);
        worst = std::max(worst, std::fabs(a - b));
        // Where the opacity is clearly non-zero both must be active.
        double w = kO * std::max(0.0, 1 - std::sqrt(double(i * i + j * j + k * k)) * kH / kR);
        if (w > 1e-5 && na.isValueOn(cn) != fa.isValueOn(cf)) ++topologyDiffers;
      }
  EXPECT_LT(worst, 1e-5) << "far and near grids differ";
  EXPECT_EQ(topologyDiffers, 0u);
}

// A hard-edged ball (the form scenes usually write): the set of active voxels at 1e5 is
// the set of voxel centres inside the sphere, except centres within 1e-6 of its surface
// (ties decided by rounding). Bound: no other voxel differs; the world-frame evaluation
// got hundreds wrong.
TEST(StabilityFar, HardEdgedSmallSphereFarFromTheOriginHasTheRightVoxels) {
  const double cx = 1e5;
  char text[1024];
  std::snprintf(text, sizeof text,
                "object ball { opacity = length(p - vec3(%.17g, 0, 0)) <= %.17g ? 0.3 : 0 }\n"
                "scene = ball\n"
                "render { sampling_distance = 0.001  bounds = (%.17g, -0.015, -0.015, %.17g, "
                "0.015, 0.015) }\n",
                cx, kR, cx - 0.015, cx + 0.015);
  field::Scene sc = field::parseScene("hard.cvg", text);
  std::string path = tempPath("hard");
  voxel::Options vo;
  vo.voxelSize = kH;
  vo.quiet = true;
  voxel::Stats st = voxel::voxelizeScene(sc, vo, path);
  openvdb::initialize();
  openvdb::io::File f(path);
  f.open();
  auto g = openvdb::gridPtrCast<openvdb::FloatGrid>(f.readGrid("density"));
  f.close();
  std::remove(path.c_str());
  ASSERT_TRUE(g);
  auto acc = g->getConstAccessor();
  uint64_t wrong = 0, inside = 0;
  const float want = float(fileio::opacityToDensity(0.3, 0.001));
  for (int i = st.indexMin[0]; i <= st.indexMax[0]; ++i)
    for (int j = st.indexMin[1]; j <= st.indexMax[1]; ++j)
      for (int k = st.indexMin[2]; k <= st.indexMax[2]; ++k) {
        openvdb::Coord c(i, j, k);
        openvdb::Vec3d w = g->indexToWorld(c);
        double dx = w[0] - cx, r = std::sqrt(dx * dx + w[1] * w[1] + w[2] * w[2]);
        if (std::fabs(r - kR) < 1e-6) continue;
        bool in = r < kR;
        inside += in;
        bool on = acc.isValueOn(c);
        if (on != in || (on && std::fabs(acc.getValue(c) - want) > 1e-6f * want)) ++wrong;
      }
  std::printf("far from the origin, hard-edged ball: %llu wrong voxels of %llu inside\n",
              (unsigned long long)wrong, (unsigned long long)inside);
  EXPECT_GT(inside, 30000u);
  EXPECT_EQ(wrong, 0u);
}
