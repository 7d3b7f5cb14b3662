// Tests of the voxeliser: accuracy, support, the density mapping, empty scenes,
// non-finite values, bad input and atomic output.
#include "fileio/scene_axes.h"
#include "fileio/grid_contract.h"
#include "voxel/voxelizer.h"

#include "field/dag.h"
#include "field/scene.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>

#include <gtest/gtest.h>

#include "support/temp_file.h"

#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <unistd.h>

namespace fs = std::filesystem;
using field::Dag;
using field::NodeId;
using field::Op;

namespace {

std::string tmpPath(const std::string& name) {
  return (testsupport::tempDir("voxelize") / name).string();
}

field::Scene makeScene() {
  field::Scene s;
  s.dag = std::make_shared<Dag>();
  s.render.samplingDistance = 0.01;
  s.path = "<test>";
  return s;
}

NodeId length(Dag& d) {
  NodeId r2 = d.add(d.add(d.mul(d.x(), d.x()), d.mul(d.y(), d.y())), d.mul(d.z(), d.z()));
  return d.make(Op::Sqrt, r2);
}

voxel::Options boundsOpt(double lo, double hi, int res) {
  voxel::Options o;
  o.resolution = res;
  o.hasBounds = true;
  for (int d = 0; d < 3; ++d) o.boundsMin[d] = lo, o.boundsMax[d] = hi;
  o.quiet = true;
  return o;
}

openvdb::GridPtrVecPtr readGrids(const std::string& path) {
  openvdb::initialize();
  openvdb::io::File f(path);
  f.open();
  auto grids = f.getGrids();
  // In the scene's axes, as our readers see the file (fileio/scene_axes.h).
  fileio::undoSceneAxes(*grids, f.getMetadata().get(), path);
  f.close();
  return grids;
}

template <class GridT> typename GridT::Ptr findGrid(const openvdb::GridPtrVecPtr& grids,
                                                    const std::string& name) {
  for (auto& g : *grids)
    if (g->getName() == name) return openvdb::gridPtrCast<GridT>(g);
  return nullptr;
}

// A smooth field with bounded derivatives: opacity in [0.1, 0.5], red in [0, 1].
struct Smooth {
  field::Scene scene = makeScene();
  NodeId opacity, red;
  Smooth() {
    Dag& d = *scene.dag;
    NodeId s = d.mul(d.mul(d.make(Op::Sin, d.mul(d.constant(2), d.x())),
                           d.make(Op::Cos, d.mul(d.constant(3), d.y()))),
                     d.make(Op::Sin, d.add(d.z(), d.constant(0.3))));
    opacity = d.add(d.constant(0.3), d.mul(d.constant(0.2), s));
    red = d.add(d.constant(0.5), d.mul(d.constant(0.5), d.make(Op::Cos, d.add(d.x(), d.y()))));
    scene.root.opacity = opacity;
    scene.root.attributes["red"] = red;
  }
};

}  // namespace

TEST(DensityMapping, RoundTripAndCap) {
  const double delta = 0.01;
  for (double o : {0.0, 1e-7, 1e-3, 0.1, 0.5, 0.9, 0.999, 0.99999}) {
    double s = fileio::opacityToDensity(o, delta);
    EXPECT_GE(s, 0.0);
    EXPECT_NEAR(fileio::densityToOpacity(s, delta), o, 1e-12 + 1e-9 * o) << o;
  }
  // sigma = -ln(1 - O) / Delta
  EXPECT_NEAR(fileio::opacityToDensity(0.5, delta), std::log(2.0) / delta, 1e-9);
  // the cap: O = 1 (and beyond) gives a finite maximum density
  double cap = fileio::maxDensity(delta);
  EXPECT_TRUE(std::isfinite(cap));
  EXPECT_NEAR(cap, -std::log(1e-6) / delta, 1e-6);
  EXPECT_DOUBLE_EQ(fileio::opacityToDensity(1.0, delta), cap);
  EXPECT_DOUBLE_EQ(fileio::opacityToDensity(7.0, delta), cap);
  EXPECT_DOUBLE_EQ(fileio::densityToOpacity(cap, delta), fileio::kMaxOpacity);
  EXPECT_DOUBLE_EQ(fileio::densityToOpacity(1e30, delta), fileio::kMaxOpacity);
  // non-positive and NaN opacities are transparent
  EXPECT_EQ(fileio::opacityToDensity(-0.5, delta), 0.0);
  EXPECT_EQ(fileio::opacityToDensity(std::nan(""), delta), 0.0);
  EXPECT_EQ(fileio::densityToOpacity(-1.0, delta), 0.0);
  // monotone
  double prev = -1;
  for (int i = 0; i <= 1000; ++i) {
    double s = fileio::opacityToDensity(i / 1000.0, delta);
    EXPECT_GE(s, prev);
    prev = s;
  }
}

TEST(Voxelize, SecondOrderAccuracy) {
  Smooth sm;
  double err[2][2] = {{0, 0}, {0, 0}};  // [resolution][density, red]
  int resolutions[2] = {24, 48};
  for (int k = 0; k < 2; ++k) {
    std::string out = tmpPath("smooth" + std::to_string(k) + ".vdb");
    voxel::Stats st = voxel::voxelizeScene(sm.scene, boundsOpt(-1, 1, resolutions[k]), out);
    EXPECT_EQ(st.grids.size(), 2u);
    auto grids = readGrids(out);
    auto density = findGrid<openvdb::FloatGrid>(grids, "density");
    auto color = findGrid<openvdb::Vec3SGrid>(grids, "color");
    ASSERT_TRUE(density && color);
    EXPECT_EQ(density->getGridClass(), openvdb::GRID_FOG_VOLUME);
    openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> ds(*density);
    openvdb::tools::GridSampler<openvdb::Vec3SGrid, openvdb::tools::BoxSampler> cs(*color);
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> u(-0.8, 0.8);
    for (int i = 0; i < 4000; ++i) {
      double x = u(rng), y = u(rng), z = u(rng);
      double o = sm.scene.dag->evalReference(sm.opacity, x, y, z);
      double r = sm.scene.dag->evalReference(sm.red, x, y, z);
      double dv = ds.wsSample(openvdb::Vec3d(x, y, z));
      double cv = cs.wsSample(openvdb::Vec3d(x, y, z))[0];
      err[k][0] = std::max(err[k][0], std::fabs(dv - fileio::opacityToDensity(o, 0.01)));
      err[k][1] = std::max(err[k][1], std::fabs(cv - r));
    }
    fs::remove(out);
  }
  for (int f = 0; f < 2; ++f) {
    double ratio = err[0][f] / err[1][f];
    EXPECT_GT(ratio, 3.0) << "field " << f << ": " << err[0][f] << " -> " << err[1][f];
    EXPECT_LT(ratio, 5.5) << "field " << f << ": " << err[0][f] << " -> " << err[1][f];
  }
}

TEST(Voxelize, SupportHasNoMissingVoxels) {
  field::Scene s = makeScene();
  Dag& d = *s.dag;
  s.root.opacity = d.max(d.constant(0), d.sub(d.constant(0.6), length(d)));
  NodeId red = d.add(d.constant(0.5), d.mul(d.constant(0.4), d.x()));
  s.root.attributes["red"] = red;
  s.root.attributes["temperature"] = d.mul(d.y(), d.y());
  std::string out = tmpPath("support.vdb");
  voxel::Stats st = voxel::voxelizeScene(s, boundsOpt(-1, 1, 40), out);
  auto grids = readGrids(out);
  auto density = findGrid<openvdb::FloatGrid>(grids, "density");
  auto color = findGrid<openvdb::Vec3SGrid>(grids, "color");
  auto temp = findGrid<openvdb::FloatGrid>(grids, "temperature");
  ASSERT_TRUE(density && color && temp);
  // One shared transform, cubic voxels, centres at i*h.
  EXPECT_EQ(density->transform(), color->transform());
  double h = density->voxelSize()[0];
  EXPECT_DOUBLE_EQ(h, 2.0 / 40);
  EXPECT_NEAR(density->indexToWorld(openvdb::Vec3d(3, 0, 0))[0], 3 * h, 1e-12);
  auto dacc = density->getConstAccessor();
  auto cacc = color->getConstAccessor();
  auto tacc = temp->getConstAccessor();
  uint64_t positive = 0;
  for (int i = st.indexMin[0]; i <= st.indexMax[0]; ++i)
    for (int j = st.indexMin[1]; j <= st.indexMax[1]; ++j)
      for (int k = st.indexMin[2]; k <= st.indexMax[2]; ++k) {
        double o = d.evalReference(s.root.opacity, i * h, j * h, k * h);
        openvdb::Coord c(i, j, k);
        if (o > 1e-5) {
          ++positive;
          ASSERT_TRUE(dacc.isValueOn(c)) << c;
          EXPECT_NEAR(dacc.getValue(c), fileio::opacityToDensity(o, 0.01), 1e-3);
          for (int di = -1; di <= 1; ++di)
            for (int dj = -1; dj <= 1; ++dj)
              for (int dk = -1; dk <= 1; ++dk) {
                openvdb::Coord n = c.offsetBy(di, dj, dk);
                ASSERT_TRUE(cacc.isValueOn(n)) << n;
                ASSERT_TRUE(tacc.isValueOn(n)) << n;
                // Matter holds the field; the apron (density 0) a mean of its
                // neighbours in matter (test_attribute_apron.cpp), within 0.4 h of it.
                const bool matter = dacc.getValue(n) > 0.f;
                EXPECT_NEAR(cacc.getValue(n)[0], 0.5 + 0.4 * n[0] * h, matter ? 1e-5 : 0.4 * h + 1e-5);
                EXPECT_NEAR(cacc.getValue(n)[1], field::attributeDefault("green"), 1e-6);
              }
        } else if (o <= 0) {
          EXPECT_FALSE(dacc.isValueOn(c)) << c;
        }
      }
  EXPECT_GT(positive, 1000u);
  // Attributes only near the support: no more than the dilated sphere.
  EXPECT_LT(color->activeVoxelCount(), 1.6 * density->activeVoxelCount());
  fs::remove(out);
}

TEST(Voxelize, ConstantInteriorBecomesTiles) {
  // A fog sphere as sdfToFogVolume makes it: 0.5 inside, a linear ramp over 0.1 at the rim.
  field::Scene s = makeScene();
  Dag& d = *s.dag;
  NodeId ramp = d.div(d.sub(d.constant(0.9), length(d)), d.constant(0.1));
  s.root.opacity = d.mul(d.constant(0.5), d.clamp(ramp, d.constant(0), d.constant(1)));
  std::string out = tmpPath("tiles.vdb");
  voxel::Stats st = voxel::voxelizeScene(s, boundsOpt(-1, 1, 256), out);
  ASSERT_EQ(st.grids.size(), 1u);
  EXPECT_GT(st.activeTiles, 0u);
  EXPECT_LE(st.evaluationsPerActiveVoxel, 1.5);
  auto grids = readGrids(out);
  auto density = findGrid<openvdb::FloatGrid>(grids, "density");
  ASSERT_TRUE(density);
  EXPECT_NEAR(density->tree().getValue(openvdb::Coord(0, 0, 0)),
              fileio::opacityToDensity(0.5, 0.01), 1e-3);
  fs::remove(out);
}

TEST(Voxelize, EmptySceneGivesEmptyValidGrid) {
  field::Scene s = makeScene();
  Dag& d = *s.dag;
  // provably <= 0 everywhere
  s.root.opacity = d.sub(d.constant(-1), d.mul(d.x(), d.x()));
  s.root.attributes["red"] = d.x();
  double lo[3], hi[3];
  EXPECT_FALSE(voxel::deriveBounds(s, lo, hi));
  std::string out = tmpPath("empty.vdb");
  voxel::Options o;
  o.quiet = true;
  voxel::Stats st = voxel::voxelizeScene(s, o, out);
  EXPECT_EQ(st.activeVoxels, 0u);
  EXPECT_EQ(st.fieldEvaluations, 0u);
  auto grids = readGrids(out);
  auto density = findGrid<openvdb::FloatGrid>(grids, "density");
  ASSERT_TRUE(density);
  EXPECT_EQ(density->activeVoxelCount(), 0u);
  EXPECT_EQ(density->getGridClass(), openvdb::GRID_FOG_VOLUME);
  EXPECT_TRUE(findGrid<openvdb::Vec3SGrid>(grids, "color"));
  fs::remove(out);
}

TEST(Voxelize, DerivedBoundsEncloseSupport) {
  field::Scene s = makeScene();
  Dag& d = *s.dag;
  // a ball of radius 0.5 around (1, 0, 0)
  NodeId dx = d.sub(d.x(), d.constant(1));
  NodeId r = d.make(Op::Sqrt, d.add(d.add(d.mul(dx, dx), d.mul(d.y(), d.y())), d.mul(d.z(), d.z())));
  s.root.opacity = d.max(d.constant(0), d.sub(d.constant(0.5), r));
  double lo[3], hi[3];
  ASSERT_TRUE(voxel::deriveBounds(s, lo, hi));
  EXPECT_LE(lo[0], 0.5);
  EXPECT_GE(hi[0], 1.5);
  EXPECT_GT(lo[0], 0.0);  // reasonably tight
  EXPECT_LT(hi[0], 2.0);
  EXPECT_LE(lo[1], -0.5);
  EXPECT_GE(hi[2], 0.5);
}

TEST(Voxelize, UnboundedOpacityIsAnError) {
  field::Scene s = makeScene();
  s.root.opacity = s.dag->add(s.dag->constant(0.2), s.dag->mul(s.dag->constant(0), s.dag->x()));
  s.root.opacity = s.dag->constant(0.2);
  std::string out = tmpPath("unbounded.vdb");
  voxel::Options o;
  o.quiet = true;
  try {
    voxel::voxelizeScene(s, o, out);
    FAIL() << "expected an error";
  } catch (const voxel::VoxelizeError& e) {
    EXPECT_NE(std::string(e.what()).find("bounds"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST(Voxelize, NonFiniteValuesAreReported) {
  field::Scene s = makeScene();
  Dag& d = *s.dag;
  s.root.opacity = d.constant(0.5);
  // exp(200 x) overflows float for x > 0.44: inf - inf = NaN
  NodeId e1 = d.make(Op::Exp, d.mul(d.constant(200), d.x()));
  NodeId e2 = d.make(Op::Exp, d.mul(d.constant(200), d.y()));
  s.root.attributes["red"] = d.sub(e1, e2);
  std::string out = tmpPath("nan.vdb");
  voxel::Options o = boundsOpt(0.5, 1, 16);
  try {
    voxel::voxelizeScene(s, o, out);
    FAIL() << "expected an error";
  } catch (const voxel::VoxelizeError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("'red'"), std::string::npos) << m;
    EXPECT_NE(m.find("at ("), std::string::npos) << m;
    EXPECT_NE(m.find("written as"), std::string::npos) << m;
  }
  EXPECT_FALSE(fs::exists(out));
  o.allowNonFinite = true;
  voxel::Stats st = voxel::voxelizeScene(s, o, out);
  ASSERT_EQ(st.nonFinite.size(), 1u);
  EXPECT_EQ(st.nonFinite[0].field, "red");
  EXPECT_GT(st.nonFinite[0].count, 0u);
  EXPECT_GE(st.nonFinite[0].x, 0.44);
  EXPECT_TRUE(fs::exists(out));
  fs::remove(out);
}

TEST(Voxelize, UnwritableOutputLeavesNoFile) {
  Smooth sm;
  std::string out = "/nonexistent_fieldvol_dir/out.vdb";
  EXPECT_THROW(voxel::voxelizeScene(sm.scene, boundsOpt(-1, 1, 8), out), voxel::VoxelizeError);
  EXPECT_FALSE(fs::exists(out));
  // a directory as output
  std::string dir = tmpPath("a_directory");
  fs::create_directories(dir);
  EXPECT_THROW(voxel::voxelizeScene(sm.scene, boundsOpt(-1, 1, 8), dir), voxel::VoxelizeError);
  // no temporary files left behind in the test directory
  for (auto& e : fs::directory_iterator(fs::path(dir).parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
}

TEST(Voxelize, BadInputIsRejected) {
  Smooth sm;
  std::string out = tmpPath("bad.vdb");
  voxel::Options o = boundsOpt(-1, 1, 0);
  EXPECT_THROW(voxel::voxelizeScene(sm.scene, o, out), voxel::VoxelizeError);
  o = boundsOpt(1, -1, 16);  // inverted bounds
  EXPECT_THROW(voxel::voxelizeScene(sm.scene, o, out), voxel::VoxelizeError);
  o = boundsOpt(-1, 1, 16);
  o.boundsMax[1] = std::nan("");
  EXPECT_THROW(voxel::voxelizeScene(sm.scene, o, out), voxel::VoxelizeError);
  o = boundsOpt(-1, 1, 16);
  o.fields = {"density", "temperature"};
  try {
    voxel::voxelizeScene(sm.scene, o, out);
    FAIL();
  } catch (const voxel::VoxelizeError& e) {
    EXPECT_NE(std::string(e.what()).find("temperature"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("available: density, color"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST(Voxelize, MemoryLimitRefusesWithAResolutionThatFits) {
  Smooth sm;
  std::string out = tmpPath("mem.vdb");
  voxel::Options o = boundsOpt(-1, 1, 256);
  o.maxMemoryBytes = 8u << 20;  // 8 MiB: a dense 257^3 field with colour does not fit
  try {
    voxel::voxelizeScene(sm.scene, o, out);
    FAIL();
  } catch (const voxel::VoxelizeError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("memory limit"), std::string::npos) << m;
    auto pos = m.find("--res ");
    ASSERT_NE(pos, std::string::npos) << m;
    int fit = std::stoi(m.substr(pos + 6));
    EXPECT_GT(fit, 0);
    EXPECT_LT(fit, 256);
    o.resolution = fit;
    voxel::Stats st = voxel::voxelizeScene(sm.scene, o, out);  // the suggestion fits
    EXPECT_LE(double(st.memoryBytes), 2.0 * double(o.maxMemoryBytes));
  }
  fs::remove(out);
}

TEST(Voxelize, FieldSelectionAndHalf) {
  Smooth sm;
  std::string out = tmpPath("fields.vdb");
  voxel::Options o = boundsOpt(-1, 1, 16);
  o.fields = {"color"};
  o.half = true;
  voxel::Stats st = voxel::voxelizeScene(sm.scene, o, out);
  ASSERT_EQ(st.grids.size(), 1u);
  auto grids = readGrids(out);
  ASSERT_EQ(grids->size(), 1u);
  EXPECT_EQ((*grids)[0]->getName(), "color");
  EXPECT_TRUE((*grids)[0]->saveFloatAsHalf());
  openvdb::io::File f(out);
  f.open();
  auto meta = f.getMetadata();
  EXPECT_EQ(meta->metaValue<std::string>("creator").rfind("fieldvol voxelize ", 0), 0u);
  EXPECT_DOUBLE_EQ(meta->metaValue<double>("fieldvol_sampling_distance"), 0.01);
  f.close();
  fs::remove(out);
}
