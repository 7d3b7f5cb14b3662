// The rendering policy (render/render_policy.h): the step, shadow-step and light-cache
// defaults per input kind, and the automatic framing of a grid file.
#include "field/scene.h"
#include "render/camera.h"
#include "render/render_policy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

using namespace render;

namespace {

IntegratorSettings settle(InputKind kind, const InputScales& scales, const StepRequest& req = {}) {
  IntegratorSettings s;
  applyStepPolicy(kind, scales, req, s);
  return s;
}

InputScales scales(double sceneStep, double liveStep, double voxelSize) {
  InputScales s;
  s.sceneStep = sceneStep;
  s.liveStep = liveStep;
  s.voxelSize = voxelSize;
  return s;
}

}  // namespace

TEST(RenderPolicy, InputKindFollowsTheFileAndTheVolume) {
  EXPECT_EQ(inputKind("a.cvg", ""), InputKind::Scene);
  EXPECT_EQ(inputKind("a.cvg", "g.vdb"), InputKind::SceneGrids);
  EXPECT_EQ(inputKind("dir/smoke.vdb", ""), InputKind::GridFile);
  EXPECT_EQ(inputKind("dir/SMOKE.VDB", ""), InputKind::GridFile);  // any case
  EXPECT_EQ(inputKind("a.Vdb", ""), InputKind::GridFile);
  EXPECT_EQ(inputKind("vdb", ""), InputKind::Scene);
}

TEST(RenderPolicy, ScenesMarchTheSceneStepElseDeltaWithTheCachedShadows) {
  for (InputKind kind : {InputKind::Scene, InputKind::SceneGrids}) {
    IntegratorSettings s = settle(kind, scales(0, 0.01, 0.02));
    EXPECT_EQ(s.step, 0.01);
    EXPECT_EQ(s.shadowStepFactor, 2.0);
    EXPECT_EQ(s.shadowCacheSpread, 0.3);
    EXPECT_EQ(settle(kind, scales(0.005, 0.01, 0.02)).step, 0.005);
    StepRequest req;
    req.step = 0.003;
    req.shadowStepFactor = 3;
    req.shadowSpread = 0.5;
    s = settle(kind, scales(0.005, 0.01, 0.02), req);
    EXPECT_EQ(s.step, 0.003);
    EXPECT_EQ(s.shadowStepFactor, 3.0);
    EXPECT_EQ(s.shadowCacheSpread, 0.5);
  }
  // --step-voxels: voxels of the grids, over --step; the direct path has no grids.
  StepRequest vox;
  vox.step = 0.003;
  vox.stepVoxels = 1.5;
  EXPECT_DOUBLE_EQ(settle(InputKind::SceneGrids, scales(0, 0.01, 0.02), vox).step, 0.03);
  EXPECT_THROW(settle(InputKind::Scene, scales(0, 0.01, 0), vox), std::runtime_error);
  vox.stepVoxels = -1;
  EXPECT_THROW(settle(InputKind::SceneGrids, scales(0, 0.01, 0.02), vox), std::runtime_error);
}

TEST(RenderPolicy, AGridFileMarchesTwoVoxelsWithShadowsAtTheSameStepAndNoExactRays) {
  IntegratorSettings s = settle(InputKind::GridFile, scales(0, 0, 0.25));
  EXPECT_EQ(s.step, 0.5);
  EXPECT_EQ(s.shadowStepFactor, 1.0);
  EXPECT_EQ(s.shadowCacheSpread, 1.0);
  // A step asked for: the shadow step keeps its usual factor.
  StepRequest req;
  req.step = 0.1;
  s = settle(InputKind::GridFile, scales(0, 0, 0.25), req);
  EXPECT_EQ(s.step, 0.1);
  EXPECT_EQ(s.shadowStepFactor, 2.0);
  req = {};
  req.stepVoxels = 1;
  s = settle(InputKind::GridFile, scales(0, 0, 0.25), req);
  EXPECT_EQ(s.step, 0.25);
  EXPECT_EQ(s.shadowStepFactor, 2.0);
  req = {};
  req.shadowStepFactor = 4;
  req.shadowSpread = 0.3;
  s = settle(InputKind::GridFile, scales(0, 0, 0.25), req);
  EXPECT_EQ(s.step, 0.5);
  EXPECT_EQ(s.shadowStepFactor, 4.0);
  EXPECT_EQ(s.shadowCacheSpread, 0.3);
}

TEST(RenderPolicy, FramingPutsTheBoundsInViewAndFillsIt) {
  Aabb b;
  b.extend({-3, 1, 10});
  b.extend({5, 2.5, 14});
  for (double fov : {20.0, 40.0, 90.0}) {
    for (const dvec3 upAxis : {dvec3(0, 1, 0), dvec3(0, 0, 1)}) {
      View v = defaultView(InputKind::GridFile, field::Scene(), b, fov, upAxis);
      EXPECT_EQ(v.lookAt, b.center());
      EXPECT_EQ(v.up, upAxis);
      // A three-quarter view: from the front (+z for Y-up, -y for Z-up) and +x, 30 degrees
      // above the horizontal.
      const dvec3 front = upAxis.y > 0 ? dvec3(0, 0, 1) : dvec3(0, -1, 0);
      const dvec3 dir = glm::normalize(v.eye - v.lookAt);
      EXPECT_NEAR(glm::dot(dir, upAxis), 0.5, 1e-12);
      EXPECT_NEAR(glm::dot(dir, front), glm::dot(dir, dvec3(1, 0, 0)), 1e-12);
      EXPECT_GT(glm::dot(dir, front), 0.5);
      // Every corner projects into the image; the widest reaches past a third of it.
      const int w = 64, h = 64;
      Camera cam(v.eye, v.lookAt, v.up, fov, w, h);
      const double halfH = std::tan(fov * M_PI / 360.0);
      const dvec3 fwd = cam.forward(), right = glm::normalize(glm::cross(fwd, v.up)),
                  up = glm::cross(right, fwd);
      double widest = 0;
      for (int c = 0; c < 8; ++c) {
        const dvec3 p((c & 1) ? b.hi.x : b.lo.x, (c & 2) ? b.hi.y : b.lo.y, (c & 4) ? b.hi.z : b.lo.z);
        const dvec3 d = p - v.eye;
        const double z = glm::dot(d, fwd);
        ASSERT_GT(z, 0) << "corner " << c << " behind the camera";
        const double sx = glm::dot(d, right) / z / halfH, sy = glm::dot(d, up) / z / halfH;
        EXPECT_LE(std::fabs(sx), 1.0) << "corner " << c << " fov " << fov;
        EXPECT_LE(std::fabs(sy), 1.0) << "corner " << c << " fov " << fov;
        widest = std::max({widest, std::fabs(sx), std::fabs(sy)});
      }
      EXPECT_GT(widest, 1.0 / 3) << "fov " << fov << ": the bounds are a speck";
    }
  }
}

TEST(RenderPolicy, AFileIsFramedWithItsUpAxis) {
  Aabb cube, tall;
  cube.extend({-1, -1, -1});
  cube.extend({1, 1, 1});
  tall.extend({-3.4, -3.3, -1.3});
  tall.extend({3.4, 3.3, 9.3});  // the Blender smoke of ../shared/data
  FileAxesFacts f;
  EXPECT_EQ(fileUpAxis(f, cube).up, dvec3(0, 1, 0));
  EXPECT_EQ(fileUpAxis(f, tall).up, dvec3(0, 0, 1));
  f.creator = "Blender/Smoke";
  EXPECT_EQ(fileUpAxis(f, cube).up, dvec3(0, 0, 1));
  f.creator = "Houdini 20.5.654/GEO_VDBTranslator";
  EXPECT_EQ(fileUpAxis(f, tall).up, dvec3(0, 1, 0));
  f.recorded = true;
  f.sceneUp = {-1, 0, 0};
  EXPECT_EQ(fileUpAxis(f, tall).up, dvec3(-1, 0, 0));
  EXPECT_NE(fileUpAxis(f, tall).reason.find("recorded"), std::string::npos);
}

TEST(RenderPolicy, ScenesKeepTheirCameraAndAnEmptyGridFileToo) {
  field::Scene sc;
  sc.camera.eye = {1, 2, 3};
  sc.camera.lookAt = {0, 1, 0};
  sc.camera.up = {0, 0, 1};
  Aabb b;
  b.extend({-1, -1, -1});
  b.extend({1, 1, 1});
  for (InputKind kind : {InputKind::Scene, InputKind::SceneGrids}) {
    View v = defaultView(kind, sc, b, 40);
    EXPECT_EQ(v.eye, dvec3(1, 2, 3));
    EXPECT_EQ(v.lookAt, dvec3(0, 1, 0));
    EXPECT_EQ(v.up, dvec3(0, 0, 1));
  }
  View v = defaultView(InputKind::GridFile, sc, Aabb(), 40);
  EXPECT_EQ(v.eye, dvec3(1, 2, 3));
}
