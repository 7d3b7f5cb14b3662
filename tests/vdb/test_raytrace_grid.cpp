// Volume ray tracing on the indirect path: grids written by voxelize (which writes the
// `reflection`, `refraction` and `ior` grids the scene sets) reflect and refract like
// the live fields. The grid source has no live fallback here, so every attribute, the
// normals included, comes from the file.
#include "field/scene.h"
#include "render/camera.h"
#include "render/grid_source.h"
#include "render/integrator.h"
#include "render/live_source.h"
#include "render/render_policy.h"
#include "render/scene_setup.h"
#include "vdbtools/image_compare.h"
#include "voxel/voxelizer.h"

#include <gtest/gtest.h>

#include "support/render_settings.h"
#include "support/vdb_support.h"
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>
#include <unistd.h>

namespace {

// A mirror floor (reflection 0.8) and a clear glass slab (ior 1.5) in front of a wall
// with a smooth colour pattern, seen obliquely: the slab shifts the pattern seen through
// it and its side faces send rays out of the scene; the floor shows the wall and the
// slab. Axis-aligned faces at multiples of the voxel size (0.02), so the grids' trilinear
// opacity and geometry (minus the signed distance, shared) have the faces where the
// live fields have them. Surfaces ramp over 0.01 (a step), thinner than the distance
// reflected rays start out at, so neither path sees the mirror's own shell in it.
const char* kScene = R"(
field dfloor = max(max(abs(x) - 1, abs(z) - 1), abs(y + 0.55) - 0.05)
field dglass = max(max(abs(x - 0.2) - 0.4, abs(y + 0.05) - 0.35), abs(z) - 0.2)
field dwall  = max(max(abs(x) - 1, abs(y - 0.05) - 0.55), abs(z + 0.95) - 0.05)
field geo = -min(dfloor, dglass, dwall)
object mirror { opacity = clamp(-dfloor / 0.01, 0, 1)  red = 0.1  green = 0.1  blue = 0.1
  reflection = 0.8  geometry = geo }
object glass { opacity = 0.0005 * clamp(-dglass / 0.01, 0, 1)  red = 1  green = 1  blue = 1
  refraction = 1  ior = 1.5  geometry = geo }
object wall { opacity = clamp(-dwall / 0.01, 0, 1)
  red = 0.5 + 0.4 * sin(6 * x)  green = 0.5 + 0.4 * sin(7 * y)  blue = 0.3  geometry = geo }
scene = union(mirror, glass, wall)
camera { eye = (1.1, 0.5, 2.3)  look_at = (0, -0.25, -0.3)  up = (0, 1, 0)  fov = 45 }
render { sampling_distance = 0.01  bounds = (-1.02, -0.62, -1.02, 1.02, 0.62, 1.02) }
)";

constexpr int kRes = 64;

// colour = albedo: the images differ only by where rays go
render::IntegratorSettings settings(int maxDepth) {
  render::IntegratorSettings s = testsupport::flatSettings(kRes, kRes, 0.01);
  s.maxDepth = maxDepth;
  s.minContribution = 0.01;
  return s;
}

// The scene voxelised at voxel size 0.02 with the given grids (empty: all it sets),
// rendered from the file alone.
fileio::Image fromGrids(const field::Scene& sc, const std::vector<std::string>& fields,
                        int maxDepth) {
  voxel::Options vo;
  vo.voxelSize = 0.02;
  vo.fields = fields;
  auto grids = testsupport::voxeliseToGrids(sc, vo, render::GridSourceOptions());  // no live fallback
  return render::renderImage(*grids, render::cameraFromScene(sc, kRes, kRes), settings(maxDepth));
}

double rmse(const fileio::Image& a, const fileio::Image& b) {
  return vdbtools::compareImages(a, b).rmse;
}

}  // namespace

TEST(GridRayTrace, ReflectsAndRefractsLikeTheDirectPath) {
  const field::Scene sc = field::parseScene("rt.cvg", kScene);
  render::LiveSource live(sc);
  const render::Camera cam = render::cameraFromScene(sc, kRes, kRes);
  const fileio::Image direct = render::renderImage(live, cam, settings(3));
  const fileio::Image plain = render::renderImage(live, cam, settings(0));
  const double secondary = rmse(direct, plain);
  ASSERT_GT(secondary, 0.1) << "the reflections and refractions matter in the image";

  // Measured: 0.0060 without ray tracing (the representation), 0.0255 with it (96% of
  // the squared error from ~24 pixels on the slab's edges, where the box's normals and
  // the rays through its edges differ between the fields and their trilinear grids).
  const double e0 = rmse(plain, fromGrids(sc, {}, 0));
  const double e3 = rmse(direct, fromGrids(sc, {}, 3));
  // Without the reflection grid the file's floor does not reflect; without the
  // refraction and ior grids the slab does not bend rays.
  const double noRefl = rmse(direct, fromGrids(sc, {"density", "color", "geometry", "refraction", "ior"}, 3));
  const double noRefr = rmse(direct, fromGrids(sc, {"density", "color", "geometry", "reflection"}, 3));
  std::printf("direct vs grids RMSE: depth 0 %.4f, depth 3 %.4f; depth 3 vs 0 %.4f; "
              "grids without reflection %.4f, without refraction/ior %.4f\n",
              e0, e3, secondary, noRefl, noRefr);
  EXPECT_LT(e0, 0.012);
  EXPECT_LT(e3, 0.04);
  EXPECT_GT(noRefl, 2 * 0.04) << "the test sees a grid source that ignores reflection";
  EXPECT_GT(noRefr, 2 * 0.04) << "the test sees a grid source that ignores refraction";
}

// A level set is an opaque surface: its shaded samples lie up to a step inside it, and
// their light must come from where a ray towards the light leaves the surface. Counting
// the surface's own inside shaded the lit side with speckle (exact shadow rays) or with
// rings (the light cache's vertices inside the surface). The lit sphere must be smooth:
// no pixel on it differs from the mean of its 4 neighbours by more than a few percent,
// with the light cache and with exact shadow rays alike.
TEST(GridRayTrace, LevelSetSurfaceIsNotShadowedByItself) {
  openvdb::initialize();
  auto ls = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(1.0f, openvdb::Vec3f(0), 0.02f);
  ls->setName("surface");
  auto srcPtr = testsupport::gridSourceOf(*ls);
  const render::GridSource& src = *srcPtr;
  const int R = 96;
  render::Camera cam({0, 0, 4}, {0, 0, 0}, {0, 1, 0}, 35.0, R, R);
  for (bool exact : {false, true}) {
    render::IntegratorSettings s;  // as `render ANY.vdb` does: steps of 2 voxels
    s.width = s.height = R;
    render::InputScales scales;
    scales.voxelSize = src.voxelSize();
    render::applyStepPolicy(render::InputKind::GridFile, scales, render::StepRequest(), s);
    s.shadowCache = !exact;
    s.lights = {render::LightDesc{}};
    s.lights[0].direction = {0.4, -0.3, -1};  // from the camera's side
    fileio::Image img = render::renderImage(src, cam, s);
    double worst = 0;
    int tested = 0;
    for (int y = 1; y < R - 1; ++y)
      for (int x = 1; x < R - 1; ++x) {
        // well inside the disc (radius ~ R * 0.45 at this fov and distance)
        const double dx = x + 0.5 - R / 2.0, dy = y + 0.5 - R / 2.0;
        if (dx * dx + dy * dy > (0.3 * R) * (0.3 * R)) continue;
        const float c = img.px(x, y)[0];
        const float mean = 0.25f * (img.px(x - 1, y)[0] + img.px(x + 1, y)[0] +
                                    img.px(x, y - 1)[0] + img.px(x, y + 1)[0]);
        worst = std::max(worst, double(std::fabs(c - mean)));
        ++tested;
      }
    EXPECT_GT(tested, 500);
    EXPECT_LT(worst, 0.03) << (exact ? "exact shadow rays" : "light cache")
                           << ": the lit surface is not smooth";
  }
}
