// The axes of voxelize's files (issue 16; fileio/scene_axes.h): the rotation for each
// signed up axis maps that axis onto +Z and is a proper rotation; voxelize writes it
// into the transform and the metadata (the identity with --scene-axes); undoing it
// gives back exactly the transform voxelize built, so the renderer and volume("x.vdb")
// see the same data either way; a corrupt record is refused with the file and grid.
#include "fileio/grid_contract.h"
#include "fileio/scene_axes.h"
#include "voxel/voxelizer.h"

#include "field/scene.h"

#include <openvdb/openvdb.h>

#include <gtest/gtest.h>

#include "support/temp_file.h"

#include <algorithm>
#include <string>

namespace {

openvdb::Vec3d apply(const fileio::SceneAxes& a, const openvdb::Vec3d& scene) {
  // file = scene * M (row vectors)
  openvdb::Vec4d r = openvdb::Vec4d(scene.x(), scene.y(), scene.z(), 1) * a.matrix();
  return {r.x(), r.y(), r.z()};
}

TEST(SceneAxes, EachUpAxisGoesOntoPlusZByAProperRotation) {
  const double ups[6][3] = {{0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}};
  for (const auto& u : ups) {
    const fileio::SceneAxes a = fileio::sceneAxesForUp(u);
    const openvdb::Vec3d z = apply(a, openvdb::Vec3d(u[0], u[1], u[2]));
    EXPECT_EQ(z, openvdb::Vec3d(0, 0, 1)) << a.describe();
    EXPECT_EQ(a.sceneUp(), openvdb::Vec3d(u[0], u[1], u[2]));
    EXPECT_DOUBLE_EQ(a.matrix().getMat3().det(), 1.0) << a.describe();
  }
  // +Y up: the glTF convention, (x, y, z) -> (x, -z, y).
  const double y[3] = {0, 1, 0};
  const fileio::SceneAxes a = fileio::sceneAxesForUp(y);
  EXPECT_EQ(apply(a, openvdb::Vec3d(1, 2, 3)), openvdb::Vec3d(1, -3, 2));
  EXPECT_EQ(a.describe(), "file +x = scene +x, file +y = scene -z, file +z = scene +y");
  // A tilted up snaps to its largest component; zero or NaN is +Y.
  const double tilted[3] = {0.3, -0.2, 0.9}, zero[3] = {0, 0, 0}, nan[3] = {NAN, 1, 0};
  EXPECT_TRUE(fileio::sceneAxesForUp(tilted).identity());
  EXPECT_EQ(fileio::sceneAxesForUp(zero).sceneUp(), openvdb::Vec3d(0, 1, 0));
  EXPECT_EQ(fileio::sceneAxesForUp(nan).sceneUp(), openvdb::Vec3d(0, 1, 0));
}

const char* kScene =
    "object ball { opacity = length(p - (0.3, 0.5, -0.2)) < 0.25 ? 0.5 : 0  red = x + 0.5 }\n"
    "scene = ball\n"
    "render { bounds = (-0.2, 0, -0.7, 0.8, 1, 0.3) }\n";

struct Written {
  openvdb::GridPtrVecPtr grids;
  openvdb::MetaMap::Ptr meta;
};

Written write(const std::string& text, bool sceneAxes, const std::string& name) {
  voxel::Options o;
  o.resolution = 24;
  o.quiet = true;
  o.sceneAxes = sceneAxes;
  testsupport::TempFile out(name);
  voxel::voxelizeScene(field::parseScene("<axes test>", text), o, out.path);
  openvdb::initialize();
  openvdb::io::File f(out.path);
  f.open();
  Written w{f.getGrids(), f.getMetadata()};
  f.close();
  return w;
}

TEST(SceneAxes, VoxelizeTurnsYUpOntoZAndTheUndoGivesItsTransformBack) {
  const Written turned = write(kScene, false, "turned.vdb");
  const Written kept = write(kScene, true, "kept.vdb");
  ASSERT_EQ(turned.grids->size(), kept.grids->size());
  // The file's world: the ball's centre (0.3, 0.5, -0.2) at (0.3, 0.2, 0.5).
  const auto& d = **std::find_if(turned.grids->begin(), turned.grids->end(),
                                 [](const auto& g) { return g->getName() == fileio::kDensityGrid; });
  const openvdb::CoordBBox bb = d.evalActiveVoxelBoundingBox();
  const openvdb::Vec3d c = d.transform().indexToWorld(0.5 * (bb.min().asVec3d() + bb.max().asVec3d()));
  EXPECT_NEAR(c.x(), 0.3, 0.05);
  EXPECT_NEAR(c.y(), 0.2, 0.05);
  EXPECT_NEAR(c.z(), 0.5, 0.05);
  EXPECT_FALSE(d.transform().mapType() == kept.grids->front()->transform().mapType() &&
               d.transform() == kept.grids->front()->transform());
  // Recorded on the file and on each grid.
  fileio::SceneAxes a;
  ASSERT_TRUE(fileio::readSceneAxes(d, nullptr, "turned.vdb", a));
  EXPECT_EQ(a.sceneUp(), openvdb::Vec3d(0, 1, 0));
  ASSERT_TRUE(turned.meta->getMetadata<openvdb::StringMetadata>(fileio::kMetaAxes));
  ASSERT_TRUE(fileio::readSceneAxes(*kept.grids->front(), nullptr, "kept.vdb", a));
  EXPECT_TRUE(a.identity());
  // Undone: the same transform (map type included) and the same voxels as --scene-axes.
  EXPECT_TRUE(fileio::undoSceneAxes(*turned.grids, turned.meta.get(), "turned.vdb"));
  for (size_t g = 0; g < turned.grids->size(); ++g) {
    const auto& t = (*turned.grids)[g]->transform();
    const auto& k = (*kept.grids)[g]->transform();
    EXPECT_EQ(t.mapType(), k.mapType()) << (*turned.grids)[g]->getName();
    EXPECT_TRUE(t == k) << (*turned.grids)[g]->getName();
    EXPECT_EQ((*turned.grids)[g]->activeVoxelCount(), (*kept.grids)[g]->activeVoxelCount());
  }
}

TEST(SceneAxes, AnUpAlongXOrZIsTurnedToo) {
  std::string zUp = std::string(kScene) + "camera { eye = (0, -3, 0)  look_at = (0, 0, 0)  up = (0, 0, 1) }\n";
  std::string xUp = std::string(kScene) + "camera { eye = (0, 0, 3)  look_at = (0, 0, 0)  up = (1, 0, 0) }\n";
  const Written z = write(zUp, false, "zup.vdb");
  fileio::SceneAxes a;
  ASSERT_TRUE(fileio::readSceneAxes(*z.grids->front(), z.meta.get(), "zup.vdb", a));
  EXPECT_TRUE(a.identity());
  const Written x = write(xUp, false, "xup.vdb");
  ASSERT_TRUE(fileio::readSceneAxes(*x.grids->front(), x.meta.get(), "xup.vdb", a));
  EXPECT_EQ(a.sceneUp(), openvdb::Vec3d(1, 0, 0));
  EXPECT_EQ(apply(a, openvdb::Vec3d(1, 0, 0)), openvdb::Vec3d(0, 0, 1));
}

TEST(SceneAxes, ARecordThatIsNotAnAxisRotationIsRefused) {
  openvdb::initialize();
  openvdb::GridPtrVec grids{openvdb::FloatGrid::create()};
  grids[0]->setName("density");
  openvdb::Mat4d m = openvdb::Mat4d::identity();
  m(0, 1) = 0.5;
  grids[0]->insertMeta(fileio::kMetaSceneToFile, openvdb::Mat4DMetadata(m));
  try {
    fileio::undoSceneAxes(grids, nullptr, "bad.vdb");
    FAIL() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'bad.vdb': grid 'density'"), std::string::npos) << e.what();
  }
}

}  // namespace
