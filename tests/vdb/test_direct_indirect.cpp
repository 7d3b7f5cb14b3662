// Direct against indirect: fig1a.cvg rendered from its live fields and from its
// voxelisation, with the same camera, lights, step and jitter. The difference must
// be small at a resolution that resolves the shells, and shrink as it grows.
#include "field/scene.h"
#include "render/camera.h"
#include "render/grid_source.h"
#include "render/integrator.h"
#include "render/live_source.h"
#include "render/scene_setup.h"
#include "vdbtools/image_compare.h"
#include "voxel/voxelizer.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <unistd.h>

namespace {

render::IntegratorSettings settings(const field::Scene& sc) {
  render::IntegratorSettings s;
  s.width = s.height = 64;
  s.spp = 8;
  s.step = sc.render.samplingDistance;
  s.lights = render::lightsFromScene(sc);
  return s;
}

double directVsIndirect(const field::Scene& sc, int res, const render::Image& direct) {
  std::string path = "/tmp/fieldvol_dvi_" + std::to_string(::getpid()) + "_" +
                     std::to_string(res) + ".vdb";
  voxel::Options vo;
  vo.resolution = res;
  vo.quiet = true;
  voxel::voxelizeScene(sc, vo, path);
  render::LiveSource live(sc);
  render::GridSource grids(path, render::indirectOptions(sc, live));
  std::remove(path.c_str());
  render::Camera cam = render::cameraFromScene(sc, 64, 64);
  render::Image img = render::renderImage(grids, cam, settings(sc));
  return vdbtools::compareImages(direct, img).rmse;
}

}  // namespace

TEST(DirectVsIndirect, Fig1aAgreesAndConverges) {
  // Shells 0.1 wide in F (5x the bundled scene's) are a few voxels thick at 256^3;
  // the bundled 0.02 shells are thinner than a voxel until about 1000^3.
  field::Scene sc = field::loadScene(FIELDVOL_SOURCE_DIR "/data/scenes/fig1a.cvg", {{"band", "0.1"}});
  render::LiveSource live(sc);
  render::Camera cam = render::cameraFromScene(sc, 64, 64);
  render::Image direct = render::renderImage(live, cam, settings(sc));
  double peak = 0;
  for (float v : direct.rgba) peak = std::max<double>(peak, v);
  ASSERT_GT(peak, 0.2);  // the scene is in view
  double e128 = directVsIndirect(sc, 128, direct);
  double e256 = directVsIndirect(sc, 256, direct);
  std::printf("direct vs indirect RMSE: 128^3 %.4f, 256^3 %.4f\n", e128, e256);
  EXPECT_LT(e256, 0.03);
  EXPECT_LT(e256, 0.8 * e128);  // converges with resolution
}

// Colour must not bleed from the apron: around an opaque red slab, the voxels of the
// one-voxel apron hold the union's attribute there (a tie at opacity 0 selects the
// first object's, white). Plain trilinear colour would mix that white into the slab's
// surface; the renderer weights the attribute voxels by their density.
TEST(DirectVsIndirect, NoColourBleedingFromTheApron) {
  field::Scene sc = field::parseScene("bleed.cvg", R"(
object ball { opacity = length(p - vec3(0, 0.6, 0)) < 0.2 ? 0.05 : 0  red = 1 green = 1 blue = 1 }
object slab { opacity = abs(y) <= 0.1 && abs(x) <= 0.5 && abs(z) <= 0.5 ? 1 : 0  red = 1 green = 0 blue = 0 }
scene = union(ball, slab)
camera { eye = (0, 2, 0.01)  look_at = (0, 0, 0)  fov = 20 }
render { sampling_distance = 0.01  bounds = (-0.6, -0.2, -0.6, 0.6, 0.9, 0.6) }
)");
  std::string path = "/tmp/fieldvol_bleed_" + std::to_string(::getpid()) + ".vdb";
  voxel::Options vo;
  vo.resolution = 48;
  vo.quiet = true;
  voxel::voxelizeScene(sc, vo, path);
  render::LiveSource live(sc);
  render::GridSource grids(path, render::indirectOptions(sc, live));
  std::remove(path.c_str());
  render::IntegratorSettings s;
  s.width = s.height = 16;
  s.spp = 4;
  s.shading = false;  // colour = albedo
  render::Camera cam = render::cameraFromScene(sc, 16, 16);
  render::Image img = render::renderImage(grids, cam, s);
  // Pixels away from the ball's shadow: the slab seen from above is red.
  const float* p = img.px(2, 2);
  ASSERT_GT(p[3], 0.9f);
  EXPECT_GT(p[0], 0.9f * p[3]);
  EXPECT_LT(p[1], 0.05f * p[3]) << "white bled into the red slab";
}
