// Effect flags on the indirect path: voxelize writes what each class of rays sees
// (density_primary / _secondary / _shadow, `density` = any class) and
// receives_shadows; GridSource reads them, so the grids render like the live scene.
#include "field/scene.h"
#include "render/camera.h"
#include "render/grid_source.h"
#include "render/integrator.h"
#include "render/live_source.h"
#include "render/scene_setup.h"
#include "vdbtools/image_compare.h"
#include "voxel/voxelizer.h"

#include <gtest/gtest.h>

#include "support/render_settings.h"
#include "support/temp_file.h"
#include <openvdb/openvdb.h>

#include <cstdio>
#include <set>
#include <string>
#include <unistd.h>

namespace {

// An invisible red ball (it casts a shadow) over a floor that does not receive the
// shadows of a second, visible ball.
const char* kScene = R"(
object ground { opacity = y < 0 && y > -0.1 && abs(x) < 1 && abs(z) < 1 ? 1 : 0
  red = 0  green = 1  blue = 0.2  geometry = y  ambient = 0.1  diffuse = 0.9  specular = 0
  receives_shadows = x < 0.5 ? 1 : 0 }
object ghost { opacity = clamp((0.25 - length(p - vec3(-0.3, 0.4, 0))) / 0.05, 0, 1)
  red = 1  green = 0  blue = 0  visible = 0 }
object ball { opacity = clamp((0.2 - length(p - vec3(0.7, 0.4, 0))) / 0.05, 0, 1)
  red = 0  green = 0.2  blue = 1  specular = 0 }
light directional { direction = (0, -1, 0) }
camera { eye = (0, 2, 2.5)  look_at = (0, 0.1, 0)  fov = 45 }
render { sampling_distance = 0.01  bounds = (-1.01, -0.11, -1.01, 1.01, 0.7, 1.01) }
)";

render::IntegratorSettings settings(const field::Scene& sc) {
  render::IntegratorSettings s = testsupport::litSettings(sc, 64, 64, 0.005);
  s.shadowCache = false;
  s.threads = 2;
  return s;
}

// Direct against indirect RMSE of a scene voxelised at `res` (the grids written to and
// read from `path`).
double directVsIndirect(const field::Scene& sc, const std::string& path, int res,
                        fileio::Image* indirectOut = nullptr) {
  voxel::Options vo;
  vo.resolution = res;
  vo.quiet = true;
  voxel::voxelizeScene(sc, vo, path);
  render::LiveSource live(sc);
  render::GridSource grids(path, render::indirectOptions(sc, live));
  render::Camera cam = render::cameraFromScene(sc, 64, 64);
  fileio::Image direct = render::renderImage(live, cam, settings(sc));
  fileio::Image indirect = render::renderImage(grids, cam, settings(sc));
  if (indirectOut) *indirectOut = indirect;
  return vdbtools::compareImages(direct, indirect).rmse;
}

float maxRed(const fileio::Image& img) {
  float m = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) m = std::max(m, img.px(x, y)[0]);
  return m;
}

}  // namespace

TEST(EffectFlagsVdb, GridsCarryTheViewsAndRenderLikeTheLiveScene) {
  openvdb::initialize();
  const testsupport::TempFile file("flags.vdb");
  const std::string& path = file.path;
  // The same scene without flags: the hard-edged slab makes direct and indirect differ
  // (its sides, its self-shadowing); the flags must not add to that.
  std::string plainText = kScene;
  for (const char* f : {"  receives_shadows = x < 0.5 ? 1 : 0", "  visible = 0"})
    plainText.erase(plainText.find(f), std::string(f).size());
  field::Scene plain = field::parseScene("plain.cvg", plainText);
  const double rmsePlain = directVsIndirect(plain, path, 160);

  field::Scene sc = field::parseScene("flags.cvg", kScene);
  fileio::Image indirect(1, 1);
  const double rmse = directVsIndirect(sc, path, 160, &indirect);
  std::set<std::string> names;
  {
    openvdb::io::File f(path);
    f.open();
    for (auto it = f.beginName(); it != f.endName(); ++it) names.insert(it.gridName());
  }
  for (const char* g : {"density", "density_primary", "receives_shadows"})
    EXPECT_TRUE(names.count(g)) << "grid " << g;
  // Secondary and shadow rays see all the matter: `density` serves them.
  EXPECT_FALSE(names.count("density_secondary"));
  EXPECT_FALSE(names.count("density_shadow"));
  std::printf("direct vs indirect (160^3) RMSE: with flags %.4f, without %.4f\n", rmse, rmsePlain);
  EXPECT_LT(rmse, rmsePlain + 0.01);
  EXPECT_LT(maxRed(indirect), 0.05f) << "the invisible ball shows on the indirect path";

  // Without the view grids the same file shows the ghost: `density` holds what any
  // class of rays sees.
  {
    openvdb::io::File f(path);
    f.open();
    openvdb::GridPtrVec keep;
    for (auto it = f.beginName(); it != f.endName(); ++it)
      if (it.gridName().rfind("density_", 0) != 0) keep.push_back(f.readGrid(it.gridName()));
    openvdb::MetaMap::Ptr meta = f.getMetadata();
    f.close();
    openvdb::io::File out(path);
    out.write(keep, *meta);
  }
  render::LiveSource live(sc);
  render::GridSource noViews(path, render::indirectOptions(sc, live));
  EXPECT_TRUE(!noViews.hasViews());
  render::Camera cam = render::cameraFromScene(sc, 64, 64);
  EXPECT_GT(maxRed(render::renderImage(noViews, cam, settings(sc))), 0.2f);
}
