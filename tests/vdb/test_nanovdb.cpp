// NanoVDB output (fileio/nanovdb_write.h): the moving ball (tests/data/moving_ball.cvg:
// density, color and a user attribute) voxelised to a .vdb and to a .nvdb, and the
// .vdb converted by `vdbtools convert` to another .nvdb; each .nvdb read back with
// NanoVDB's own reader must hold every grid of the .vdb (found by name) with its value
// type, class, voxel size, index-to-world map and active voxel count, and the same
// value at every active voxel (exactly: both are 32-bit floats) and no other active
// voxel. Skipped when fieldvol is built without NanoVDB (FIELDVOL_HAVE_NANOVDB 0);
// then a .nvdb output must be refused with "built without NanoVDB support".
#include "fileio/nanovdb_write.h"
#include "fileio/vdb_read.h"
#include "vdbtools/convert.h"
#include "voxel/voxelizer.h"

#include "field/scene.h"

#include <openvdb/openvdb.h>

#if FIELDVOL_HAVE_NANOVDB
#include <nanovdb/util/IO.h>
#endif

#include <gtest/gtest.h>

#include "support/temp_file.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

namespace {

std::string tmpPath(const std::string& name) {
  return (testsupport::tempDir("nanovdb") / name).string();
}

field::Scene movingBall(int frame) {
  return field::loadScene(std::string(FIELDVOL_SOURCE_DIR) + "/tests/data/moving_ball.cvg",
                          {{"frame", std::to_string(frame)}});
}

voxel::Options quiet(int res) {
  voxel::Options o;
  o.resolution = res;
  o.quiet = true;
  return o;
}

#if FIELDVOL_HAVE_NANOVDB

// Every active voxel of `grid` (tiles expanded) has the same value in `nano` and is
// active there, and `nano` has no more active voxels; returns the voxels compared.
template <typename OpenGridT, typename NanoValueT, typename Equal>
uint64_t compareValues(const OpenGridT& grid, const nanovdb::NanoGrid<NanoValueT>& nano,
                       Equal equal) {
  auto acc = nano.getAccessor();
  uint64_t compared = 0, mismatches = 0;
  for (auto it = grid.cbeginValueOn(); it; ++it) {
    const openvdb::CoordBBox box = it.getBoundingBox();
    for (auto c = box.begin(); c; ++c) {
      const nanovdb::Coord nc((*c).x(), (*c).y(), (*c).z());
      if (!acc.isActive(nc) || !equal(*it, acc.getValue(nc))) {
        if (++mismatches <= 5)
          ADD_FAILURE() << grid.getName() << ": voxel " << *c << " differs in the .nvdb";
      }
      ++compared;
    }
  }
  EXPECT_EQ(mismatches, 0u) << grid.getName();
  EXPECT_EQ(nano.activeVoxelCount(), grid.activeVoxelCount()) << grid.getName();
  return compared;
}

// The .nvdb at `nvdbPath` against the .vdb at `vdbPath` (above).
void expectSameGrids(const std::string& vdbPath, const std::string& nvdbPath) {
  fileio::VdbContents vdb = fileio::readVdbFile(vdbPath);
  auto handles = nanovdb::io::readGrids(nvdbPath);
  ASSERT_EQ(handles.size(), vdb.grids->size());
  for (const openvdb::GridBase::Ptr& gp : *vdb.grids) {
    const openvdb::GridBase& g = *gp;
    SCOPED_TRACE(g.getName());
    size_t i = 0;
    while (i < handles.size() && handles[i].gridMetaData()->shortGridName() != g.getName()) ++i;
    ASSERT_LT(i, handles.size()) << "no grid of that name in the .nvdb";
    const nanovdb::GridMetaData* meta = handles[i].gridMetaData();
    EXPECT_EQ(meta->isFogVolume(), g.getGridClass() == openvdb::GRID_FOG_VOLUME);
    EXPECT_DOUBLE_EQ(meta->voxelSize()[0], g.voxelSize()[0]);
    const openvdb::Vec3d w = g.indexToWorld(openvdb::Vec3d(3, -5, 7));
    const nanovdb::Vec3d nw = meta->map().applyMap(nanovdb::Vec3d(3, -5, 7));
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(nw[d], w[d], 1e-12);
    uint64_t compared = 0;
    if (auto f = openvdb::GridBase::constGrid<openvdb::FloatGrid>(g.copyGrid())) {
      const nanovdb::FloatGrid* nf = handles[i].grid<float>();
      ASSERT_NE(nf, nullptr) << "not a float grid in the .nvdb";
      compared = compareValues(*f, *nf, [](float a, float b) { return a == b; });
    } else if (auto v = openvdb::GridBase::constGrid<openvdb::Vec3SGrid>(g.copyGrid())) {
      const nanovdb::Vec3fGrid* nv = handles[i].grid<nanovdb::Vec3f>();
      ASSERT_NE(nv, nullptr) << "not a vec3s grid in the .nvdb";
      compared = compareValues(*v, *nv, [](const openvdb::Vec3s& a, const nanovdb::Vec3f& b) {
        return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
      });
    } else {
      ADD_FAILURE() << "unexpected grid type " << g.type();
    }
    EXPECT_GT(compared, 100u);
  }
}

TEST(NanoVdb, VoxelizeWritesEveryGridWithItsValues) {
  openvdb::initialize();
  const field::Scene scene = movingBall(2);
  const std::string vdb = tmpPath("ball.vdb"), nvdb = tmpPath("ball.nvdb");
  voxel::voxelizeScene(scene, quiet(40), vdb);
  voxel::voxelizeScene(scene, quiet(40), nvdb);
  fileio::VdbContents contents = fileio::readVdbFile(vdb);
  std::vector<std::string> names;
  for (const auto& g : *contents.grids) names.push_back(g->getName());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"color", "density", "temperature"}));
  expectSameGrids(vdb, nvdb);
  // No temporary file left beside it.
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(nvdb).parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
}

TEST(NanoVdb, ConvertWritesTheSameGrids) {
  openvdb::initialize();
  const std::string vdb = tmpPath("conv.vdb"), nvdb = tmpPath("conv.nvdb");
  voxel::voxelizeScene(movingBall(3), quiet(32), vdb);
  vdbtools::ConvertResult r = vdbtools::convertVdb(vdb, nvdb, vdbtools::ConvertOptions());
  EXPECT_EQ(r.grids.size(), 3u);
  expectSameGrids(vdb, nvdb);
  // --grid selects grids for a .nvdb too.
  vdbtools::ConvertOptions one;
  one.grids = {"temperature"};
  vdbtools::convertVdb(vdb, nvdb, one);
  auto handles = nanovdb::io::readGrids(nvdb);
  ASSERT_EQ(handles.size(), 1u);
  EXPECT_EQ(std::string(handles[0].gridMetaData()->shortGridName()), "temperature");
}

#else

TEST(NanoVdb, RefusedWithoutSupport) {
  openvdb::initialize();
  EXPECT_FALSE(fileio::nanoVdbSupported());
  const std::string nvdb = tmpPath("ball.nvdb");
  try {
    voxel::voxelizeScene(movingBall(1), quiet(16), nvdb);
    ADD_FAILURE() << "a .nvdb was written without NanoVDB support";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("built without NanoVDB support"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(nvdb));
}

#endif

// Options of .vdb files are refused for a .nvdb, before the output is touched.
TEST(NanoVdb, ConvertRefusesVdbOnlyOptions) {
  openvdb::initialize();
  const std::string vdb = tmpPath("opts.vdb"), nvdb = tmpPath("opts.nvdb");
  voxel::voxelizeScene(movingBall(1), quiet(16), vdb);
  vdbtools::ConvertOptions half;
  half.precision = vdbtools::ConvertOptions::Precision::Half;
  EXPECT_THROW(vdbtools::convertVdb(vdb, nvdb, half), std::runtime_error);
  vdbtools::ConvertOptions zip;
  zip.codec = vdbtools::ConvertOptions::Codec::Zip;
  EXPECT_THROW(vdbtools::convertVdb(vdb, nvdb, zip), std::runtime_error);
  EXPECT_FALSE(std::filesystem::exists(nvdb));
}

}  // namespace
