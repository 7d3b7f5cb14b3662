// OpenVDB grids as datasets (field_vdb): values against OpenVDB's own samplers in world
// space (non-cubic voxels included), interval bounds from the tree's min/max tables
// (enclosing, and exactly the background in empty space) and, for boxes of a few voxels,
// the trilinear interpolant's exact range, vec3 grids as three
// components, and the errors for missing grids, points grids and unsupported types.
#include "field/scene.h"
#include "field/vdb_dataset.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <openvdb/tools/LevelSetUtil.h>

#include <gtest/gtest.h>

#include "support/temp_file.h"

#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <unistd.h>

namespace fs = std::filesystem;
using namespace field;

namespace {

std::string writeSphereFile(const std::string& tag, const openvdb::Vec3d& voxel) {
  openvdb::initialize();
  auto ls = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(1.0f, openvdb::Vec3f(0.5f, 0, 0), 0.05f);
  openvdb::tools::sdfToFogVolume(*ls);
  ls->setName("density");
  // A non-cubic transform: resample by rewriting the transform (values keep their index).
  ls->setTransform(openvdb::math::Transform::createLinearTransform(openvdb::math::Mat4d(
      voxel[0], 0., 0., 0., 0., voxel[1], 0., 0., 0., 0., voxel[2], 0., 0.1, -0.2, 0.3, 1.)));
  auto col = openvdb::Vec3SGrid::create(openvdb::Vec3s(0, 0, 0));
  col->setName("color");
  col->setTransform(ls->transform().copy());
  auto acc = col->getAccessor();
  for (int i = 0; i < 20; ++i) acc.setValue(openvdb::Coord(i, -4, 6), openvdb::Vec3s(i * 0.01f, 1.0f, 0.5f));
  auto heat = openvdb::Int32Grid::create(0);
  heat->setName("labels");
  std::string path = testsupport::tempPath("vdbds_" + tag + ".vdb");
  openvdb::io::File f(path);
  f.write({ls, col, heat});
  f.close();
  return path;
}

// `boxes` random boxes in [-2, 2]^3 with sides in [minW, maxW): the dataset's range over
// each encloses its samples at `samples` random points inside.
void expectRangesEnclose(const Dataset& ds, std::mt19937& rng, double minW, double maxW,
                         int boxes, int samples, const std::string& label) {
  std::uniform_real_distribution<double> lo(-2, 2), w(minW, maxW), t(0, 1);
  for (int n = 0; n < boxes; ++n) {
    double a[3], b[3];
    for (int k = 0; k < 3; ++k) {
      a[k] = lo(rng);
      b[k] = a[k] + w(rng);
    }
    Interval r = ds.range({a[0], b[0]}, {a[1], b[1]}, {a[2], b[2]});
    for (int s = 0; s < samples; ++s) {
      double v = ds.sample(a[0] + (b[0] - a[0]) * t(rng), a[1] + (b[1] - a[1]) * t(rng),
                           a[2] + (b[2] - a[2]) * t(rng));
      ASSERT_GE(v, r.lo) << label << ", box " << n;
      ASSERT_LE(v, r.hi) << label << ", box " << n;
    }
  }
}

}  // namespace

TEST(VdbDataset, MatchesOpenVdbSamplersInWorldSpaceWithNonCubicVoxels) {
  const openvdb::Vec3d voxel(0.05, 0.04, 0.07);
  std::string path = writeSphereFile("a", voxel);
  DatasetOptions o;
  auto ds = loadVdbDataset(path, o);
  ASSERT_EQ(ds.size(), 1u);
  openvdb::io::File f(path);
  f.open();
  auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(f.readGrid("density"));
  f.close();
  openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> box(*grid);
  openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::PointSampler> point(*grid);
  o.interp = Interpolation::Nearest;
  auto near = loadVdbDataset(path, o);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3, 3);
  int inside = 0;
  for (int n = 0; n < 2000; ++n) {
    openvdb::Vec3d p(u(rng), u(rng), u(rng));
    double ref = box.wsSample(p);
    EXPECT_NEAR(ds[0]->sample(p.x(), p.y(), p.z()), ref, 1e-5);
    EXPECT_NEAR(near[0]->sample(p.x(), p.y(), p.z()), point.wsSample(p), 1e-6);
    inside += ref > 0;
  }
  EXPECT_GT(inside, 20);  // the test saw the object, not only background
  std::remove(path.c_str());
}

TEST(VdbDataset, IntervalsEncloseAndEmptySpaceIsExactlyBackground) {
  std::string path = writeSphereFile("b", openvdb::Vec3d(0.05, 0.05, 0.05));
  for (Interpolation in : {Interpolation::Nearest, Interpolation::Trilinear, Interpolation::Tricubic}) {
    DatasetOptions o;
    o.interp = in;
    auto ds = loadVdbDataset(path, o)[0];
    // The sphere has radius ~1.15 (with the narrow band) around (0.6, -0.2, 0.3) in world.
    Interval far = ds->range({4, 5}, {4, 5}, {4, 5});
    EXPECT_EQ(far.lo, 0);
    EXPECT_LE(far.hi, 1e-20);
    Interval centre = ds->range({0.55, 0.65}, {-0.25, -0.15}, {0.25, 0.35});
    EXPECT_GT(centre.lo, 0.5) << interpolationName(in);  // inside: not widened to 0
    std::mt19937 rng(6);
    expectRangesEnclose(*ds, rng, 0.01, 1.0, 200, 30, interpolationName(in));
    // A box past the index range a grid can hold (the clamp at +-2^30) encloses the whole
    // grid. Found by fuzz_scene: the leaf count of such a box overflowed a long (UBSan).
    Interval huge = ds->range({-1e30, 1e30}, {-1e30, 1e30}, {-1e30, 1e30});
    EXPECT_LE(huge.lo, 0);
    EXPECT_GE(huge.hi, centre.hi);
  }
  std::remove(path.c_str());
}

// Boxes of a few voxels (a ray segment's bisection) get the trilinear interpolant's own
// range (its values at the corners of the box's part in each cell), not the voxels':
// enclosing in any transform, and exact inside one cell.
TEST(VdbDataset, SmallBoxesGetTheInterpolantsExactRange) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-2, 2), t(0, 1);
  for (const openvdb::Vec3d voxel : {openvdb::Vec3d(0.05, 0.04, 0.07), openvdb::Vec3d(0.05, 0.05, 0.05)}) {
    std::string path = writeSphereFile("c", voxel);
    DatasetOptions o;
    o.interp = Interpolation::Trilinear;
    auto ds = loadVdbDataset(path, o)[0];
    int varying = 0;
    expectRangesEnclose(*ds, rng, 0.0005, 0.12, 3000, 40, "small boxes");
    // Inside one cell (cubic voxels, no rotation: the world box is the index box) the
    // range is that of the box's 8 corners.
    if (voxel[0] == voxel[1] && voxel[1] == voxel[2]) {
      const double h = voxel[0], off[3] = {0.1, -0.2, 0.3};  // writeSphereFile's transform
      for (int n = 0; n < 3000; ++n) {
        double a[3], b[3];
        for (int k = 0; k < 3; ++k) {
          const double cell = std::floor((pos(rng) - off[k]) / h);
          const double u0 = t(rng), u1 = t(rng);
          a[k] = off[k] + (cell + std::min(u0, u1)) * h;
          b[k] = off[k] + (cell + std::max(u0, u1)) * h;
        }
        Interval r = ds->range({a[0], b[0]}, {a[1], b[1]}, {a[2], b[2]});
        double mn = INFINITY, mx = -INFINITY;
        for (int c = 0; c < 8; ++c) {
          const double q = ds->sample(c & 4 ? b[0] : a[0], c & 2 ? b[1] : a[1], c & 1 ? b[2] : a[2]);
          mn = std::min(mn, q);
          mx = std::max(mx, q);
        }
        EXPECT_NEAR(r.lo, mn, 1e-5) << "box " << n;
        EXPECT_NEAR(r.hi, mx, 1e-5) << "box " << n;
        varying += mx - mn > 1e-3;
      }
      EXPECT_GT(varying, 50);  // the boxes met the field where it varies
    }
    std::remove(path.c_str());
  }
}

TEST(VdbDataset, Vec3GridsAreThreeComponentsAndErrorsNameTheGrids) {
  std::string path = writeSphereFile("c", openvdb::Vec3d(0.05, 0.05, 0.05));
  DatasetOptions o;
  o.grid = "color";
  o.interp = Interpolation::Nearest;
  auto c = loadVdbDataset(path, o);
  ASSERT_EQ(c.size(), 3u);
  // voxel (10, -4, 6) sits at world (0.5+0.1, -0.2-0.2, 0.3+0.3)
  EXPECT_NEAR(c[0]->sample(0.6, -0.4, 0.6), 0.1, 1e-6);
  EXPECT_NEAR(c[1]->sample(0.6, -0.4, 0.6), 1.0, 1e-6);
  o.grid = "nope";
  try {
    loadVdbDataset(path, o);
    FAIL();
  } catch (const VolumeFileError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("no grid 'nope'"), std::string::npos) << m;
    EXPECT_NE(m.find("'density'"), std::string::npos) << m;
    EXPECT_NE(m.find("'labels'"), std::string::npos) << m;
  }
  o.grid = "labels";
  EXPECT_THROW(loadVdbDataset(path, o), VolumeFileError);
  // In a scene: a vec3 value, usable as colour.
  registerVdbDatasetLoader();
  Scene s = parseScene("t.cvg", "fn c() = volume(\"" + path + "\", grid = \"color\", interp = \"nearest\")\n"
                                "object o { opacity = volume(\"" + path + "\")  red = c().x  green = c().y }\n");
  EXPECT_NEAR(s.dag->evalReference(*s.objects.at("o").get("green"), 0.6, -0.4, 0.6), 1.0, 1e-6);
  std::remove(path.c_str());
}

TEST(VdbDataset, ThirdPartyFiles) {
  const fs::path data = fs::path(FIELDVOL_SOURCE_DIR) / "../shared/data/vdb";
  if (!fs::exists(data)) GTEST_SKIP() << "skipped: ../shared/data not present";
  DatasetOptions o;
  try {
    loadVdbDataset((data / "arnoldusd_pointgrid.vdb").string(), o);
    FAIL() << "points grid accepted";
  } catch (const VolumeFileError& e) {
    EXPECT_NE(std::string(e.what()).find("arnoldusd_pointgrid.vdb"), std::string::npos) << e.what();
  }
  // Non-cubic Blender smoke: loads and has a sensible voxel size and value range.
  auto smoke = loadVdbDataset((data / "openusd_smoke_000002.vdb").string(), o)[0];
  double lo[3], hi[3];
  smoke->bounds(lo, hi);
  for (int k = 0; k < 3; ++k) EXPECT_LT(lo[k], hi[k]);
  Interval all = smoke->range({lo[0], hi[0]}, {lo[1], hi[1]}, {lo[2], hi[2]});
  EXPECT_EQ(all.lo < 1e-6, true);
  EXPECT_GT(all.hi, 0.1);
  // The grid not named density is found as the first float grid.
  auto torus = loadVdbDataset((data / "arnoldusd_torus01.vdb").string(), o);
  EXPECT_NE(torus[0]->describe().find("voxel_fog_density"), std::string::npos);
}
