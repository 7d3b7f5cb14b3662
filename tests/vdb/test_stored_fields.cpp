// Post-classification: a scene field stored by the voxeliser (Options::storedFields,
// voxelize --store-fields) and read back in place of its definition (a --field
// override, field/scene.h). The grid holds the field's own values where it is not 0 and
// the background 0 elsewhere; fig1a rendered with its F from the grid agrees with the live render
// within 2E where the classified density grid cannot (its isoband shells are a step
// function, sampled); the errors name the option, the field and the grids.
#include "field/scene.h"
#include "field/vdb_dataset.h"
#include "fileio/grid_contract.h"
#include "render/camera.h"
#include "render/integrator.h"
#include "render/live_source.h"
#include "render/scene_setup.h"
#include "vdbtools/image_compare.h"
#include "voxel/voxelizer.h"

#include <gtest/gtest.h>

#include "support/render_settings.h"
#include "support/temp_file.h"
#include "support/vdb_support.h"
#include <openvdb/openvdb.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace {

const char* kBlob = R"(
param r = 0.6
field F = wyvill(length(p - vec3(0.1, 0, 0)) / r)
field G = x
object o { opacity = 2 * F * isoband(F, [0.3, 0.6], 0.05)  geometry = F }
render { bounds = (-1, -1, -1, 1, 1, 1)  sampling_distance = 0.02 }
)";

openvdb::FloatGrid::Ptr readGrid(const std::string& path, const std::string& name) {
  openvdb::io::File f(path);
  f.open();
  auto g = openvdb::gridPtrCast<openvdb::FloatGrid>(f.readGrid(name));
  f.close();
  return g;
}

std::string storeFields(const field::Scene& sc, int res, const std::string& tag,
                        std::vector<std::string> fields = {"F"}, voxel::Stats* stats = nullptr) {
  openvdb::initialize();
  field::registerVdbDatasetLoader();  // volume("x.vdb"), as the tools do at start-up
  voxel::Options o;
  o.resolution = res;
  o.quiet = true;
  o.sceneAxes = true;  // index (i, j, k) at scene (i, j, k) h
  o.storedFields = std::move(fields);
  const std::string path = testsupport::tempPath("stored_" + tag + ".vdb");
  voxel::Stats st = voxel::voxelizeScene(sc, o, path);
  if (stats) *stats = st;
  return path;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(StoredFields, TheGridHoldsTheFieldWhereItIsNotZero) {
  field::Scene sc = field::parseScene("blob.cvg", kBlob);
  voxel::Stats st;
  const std::string path = storeFields(sc, 40, "support", {"F", "G"}, &st);
  auto grid = readGrid(path, "F");
  ASSERT_TRUE(grid);
  EXPECT_EQ(grid->metaValue<std::string>(fileio::kMetaStoredField), "F");
  EXPECT_EQ(grid->background(), 0.f);
  const double h = grid->voxelSize()[0];
  // Wyvill's kernel of the distance to (0.1, 0, 0) over 0.6, at voxel centres.
  auto F = [&](int i, int j, int k) {
    const double x = i * h - 0.1, y = j * h, z = k * h;
    const double d = std::sqrt(x * x + y * y + z * z) / 0.6;
    return d >= 1 ? 0.0 : (-4 * std::pow(d, 6) + 17 * std::pow(d, 4) - 22 * d * d + 9) / 9;
  };
  auto acc = grid->getConstAccessor();
  int active = 0;
  for (int i = -22; i <= 22; ++i)
    for (int j = -22; j <= 22; ++j)
      for (int k = -22; k <= 22; ++k) {
        const openvdb::Coord c(i, j, k);
        ASSERT_NEAR(acc.getValue(c), F(i, j, k), 2e-6) << i << " " << j << " " << k;
        // (on the kernel's edge, d = 1 within rounding, the field may be 1e-8 and stored)
        if (std::fabs(F(i, j, k)) > 1e-6) {
          ASSERT_TRUE(acc.isValueOn(c)) << i << " " << j << " " << k;
        }
        active += acc.isValueOn(c);
      }
  EXPECT_GT(active, 6000);  // 4/3 pi 0.6^3 / h^3 = 7238
  // G = x goes on beyond the bounds, where its grid reads 0: a warning; F is 0 there.
  ASSERT_EQ(st.warnings.size(), 1u);
  EXPECT_NE(st.warnings[0].find("stored field 'G' is not 0 on the bounds' faces (low x, high x, "
                                "low y, high y, low z, high z)"),
            std::string::npos)
      << st.warnings[0];
  // A field of either sign (G = x) is stored where it is negative too.
  auto g = readGrid(path, "G");
  ASSERT_TRUE(g);
  auto ga = g->getConstAccessor();
  for (int i : {-20, -7, -1, 1, 20}) {
    EXPECT_TRUE(ga.isValueOn(openvdb::Coord(i, 3, -2))) << i;
    EXPECT_NEAR(ga.getValue(openvdb::Coord(i, 3, -2)), i * h, 1e-6) << i;
  }
  // The density grid is the classified opacity, as without --store-fields.
  EXPECT_TRUE(readGrid(path, fileio::kDensityGrid));
  std::remove(path.c_str());
}

// fig1a, the bundled 0.02-wide shells: with its F stored at 128^3 and classified after
// reconstruction, the render is within 2E of the live one; the density grid of the same
// resolution (classified before) is nowhere near.
TEST(StoredFields, Fig1aClassifiedAfterReconstructionAgreesWithTheLiveRender) {
  const std::string scenePath = FIELDVOL_SOURCE_DIR "/data/scenes/fig1a.cvg";
  field::Scene sc = field::loadScene(scenePath);
  const std::string path = storeFields(sc, 128, "fig1a");
  field::ParamOverrides ov;
  field::parseFieldOverride("F=" + path, ov);
  field::Scene post = field::loadScene(scenePath, ov);
  EXPECT_EQ(post.datasets.size(), 1u);  // F is the grid, not the expression

  render::IntegratorSettings s = testsupport::litSettings(sc, 96, 96, sc.render.samplingDistance);
  render::Camera cam = render::cameraFromScene(sc, 96, 96);
  render::LiveSource live(sc), livePost(post);
  fileio::Image direct = render::renderImage(live, cam, s);
  fileio::Image fromF = render::renderImage(livePost, cam, s);
  voxel::Options vo;
  vo.resolution = 128;
  auto grids = testsupport::voxeliseToGrids(sc, vo, render::indirectOptions(sc, live));
  fileio::Image fromDensity = render::renderImage(*grids, cam, s);
  double peak = 0;
  for (float v : direct.rgba) peak = std::max<double>(peak, v);
  ASSERT_GT(peak, 0.2);  // the scene is in view
  const double E = 1.0 / 255;
  const auto post128 = vdbtools::compareImages(direct, fromF);
  const auto pre128 = vdbtools::compareImages(direct, fromDensity);
  std::printf("fig1a 96^2 against the live render: F stored at 128^3 RMSE %.4f (p99 %.4f), "
              "density grid RMSE %.4f\n", post128.rmse, post128.p99, pre128.rmse);
  EXPECT_LE(post128.rmse, 2 * E);
  EXPECT_GT(pre128.rmse, 4 * post128.rmse);
  std::remove(path.c_str());
}

// voxelize --tolerance with --store-fields measures the stored fields alone, in their
// own units (fig1a's opacity, a step function, is out of reach of any tolerance): the
// trilinear F against the live one, smaller E, finer grid.
TEST(StoredFields, ATolerancePicksTheVoxelSizeForTheStoredFields) {
  field::Scene sc = field::loadScene(FIELDVOL_SOURCE_DIR "/data/scenes/fig1a.cvg");
  openvdb::initialize();
  voxel::Options o;
  o.quiet = true;
  o.storedFields = {"F"};
  int previous = 0;
  for (double E : {4e-3, 2.5e-4}) {
    voxel::ToleranceOptions t;
    t.tolerance = E;
    t.samples = 1 << 15;
    const std::string path = testsupport::tempPath("stored_tol.vdb");
    voxel::ToleranceStats ts = voxel::voxelizeToTolerance(sc, o, t, path);
    ASSERT_TRUE(ts.met) << E;
    ASSERT_EQ(ts.errors.size(), 1u);
    EXPECT_EQ(ts.errors[0].quantity, "F");
    EXPECT_LE(ts.errors[0].rms, E);
    EXPECT_GT(ts.errors[0].samples, 10000u);
    EXPECT_GT(ts.stats.resolution, previous);
    previous = ts.stats.resolution;
    std::remove(path.c_str());
  }
}

TEST(StoredFields, ErrorsNameTheOptionTheFieldAndTheGrids) {
  field::Scene sc = field::parseScene("blob.cvg", kBlob);
  // --store-fields: a name that is no field, and one taken by another grid.
  std::string e = errorOf([&] { storeFields(sc, 16, "e1", {"H"}); });
  EXPECT_NE(e.find("unknown field 'H' in --store-fields"), std::string::npos) << e;
  EXPECT_NE(e.find("F, G"), std::string::npos) << e;
  field::Scene clash = field::parseScene("clash.cvg", R"(
field geometry = x
object o { opacity = 0.5  geometry = geometry }
render { bounds = (-1, -1, -1, 1, 1, 1) }
)");
  e = errorOf([&] { storeFields(clash, 16, "e2", {"geometry"}); });
  EXPECT_NE(e.find("a grid of that name is written already"), std::string::npos) << e;

  // --field: no such field (a param), no such grid, no such file, bad syntax.
  const std::string path = storeFields(sc, 16, "e3");
  field::ParamOverrides ov;
  field::parseFieldOverride("r=" + path, ov);
  e = errorOf([&] { field::parseScene("blob.cvg", kBlob, ov); });
  EXPECT_NE(e.find("--field r="), std::string::npos) << e;
  EXPECT_NE(e.find("the scene has no field 'r' (fields: F, G)"), std::string::npos) << e;
  ov.clear();
  field::parseFieldOverride("G=" + path, ov);
  e = errorOf([&] { field::parseScene("blob.cvg", kBlob, ov); });
  EXPECT_NE(e.find("--field G="), std::string::npos) << e;
  EXPECT_NE(e.find("density"), std::string::npos) << e;  // the grids the file has
  ov.clear();
  field::parseFieldOverride("F=/nonexistent/f.vdb", ov);
  e = errorOf([&] { field::parseScene("blob.cvg", kBlob, ov); });
  EXPECT_NE(e.find("--field F=/nonexistent/f.vdb"), std::string::npos) << e;
  e = errorOf([&] { field::parseFieldOverride("F", ov); });
  EXPECT_NE(e.find("--field expects NAME=FILE.vdb"), std::string::npos) << e;
  e = errorOf([&] { field::parseFieldOverride("1F=x.vdb", ov); });
  EXPECT_NE(e.find("is not a field name"), std::string::npos) << e;
  std::remove(path.c_str());
}
