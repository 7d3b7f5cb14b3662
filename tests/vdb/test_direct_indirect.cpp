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

#include "support/render_settings.h"
#include "support/vdb_support.h"
#include <openvdb/openvdb.h>

#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>
#include <unistd.h>

namespace {

render::IntegratorSettings settings(const field::Scene& sc) {
  render::IntegratorSettings s = testsupport::litSettings(sc, 64, 64, sc.render.samplingDistance);
  s.spp = 8;
  return s;
}

double directVsIndirect(const field::Scene& sc, int res, const fileio::Image& direct) {
  voxel::Options vo;
  vo.resolution = res;
  render::LiveSource live(sc);
  auto grids = testsupport::voxeliseToGrids(sc, vo, render::indirectOptions(sc, live));
  render::Camera cam = render::cameraFromScene(sc, 64, 64);
  fileio::Image img = render::renderImage(*grids, cam, settings(sc));
  return vdbtools::compareImages(direct, img).rmse;
}

// Every span the walker reports along the ray over [t0, t1).
std::vector<std::pair<double, double>> spansAlong(render::SpanWalker& walker, const render::Ray& ray,
                                                  double t0, double t1) {
  std::vector<std::pair<double, double>> spans;
  walker.begin(ray, t0, t1);
  double a, b;
  while (walker.next(a, b)) spans.push_back({a, b});
  return spans;
}

}  // namespace

TEST(DirectVsIndirect, Fig1aAgreesAndConverges) {
  // Shells 0.1 wide in F (5x the bundled scene's) are a few voxels thick at 256^3;
  // the bundled 0.02 shells are thinner than a voxel until about 1000^3.
  field::Scene sc = field::loadScene(FIELDVOL_SOURCE_DIR "/data/scenes/fig1a.cvg", {{"band", "0.1"}});
  render::LiveSource live(sc);
  render::Camera cam = render::cameraFromScene(sc, 64, 64);
  fileio::Image direct = render::renderImage(live, cam, settings(sc));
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
  voxel::Options vo;
  vo.resolution = 48;
  render::LiveSource live(sc);
  auto gridsPtr = testsupport::voxeliseToGrids(sc, vo, render::indirectOptions(sc, live));
  const render::GridSource& grids = *gridsPtr;
  render::IntegratorSettings s;
  s.width = s.height = 16;
  s.spp = 4;
  s.shading = false;  // colour = albedo
  render::Camera cam = render::cameraFromScene(sc, 16, 16);
  fileio::Image img = render::renderImage(grids, cam, s);
  // Pixels away from the ball's shadow: the slab seen from above is red.
  const float* p = img.px(2, 2);
  ASSERT_GT(p[3], 0.9f);
  EXPECT_GT(p[0], 0.9f * p[3]);
  EXPECT_LT(p[1], 0.05f * p[3]) << "white bled into the red slab";
}

// The hierarchical DDA over a grid's topology (GridSource's own empty-space skipping)
// must never skip a sample that has non-zero opacity: scattered voxels at leaf corners
// and faces, a tile, and rays in every direction (axis-parallel ones included), marched
// at a tenth of a voxel, every sample with opacity > 0 inside a reported span.
TEST(GridSpans, HierarchicalDdaNeverSkipsAVisibleSample) {
  openvdb::initialize();
  auto grid = openvdb::FloatGrid::create(0.f);
  grid->setTransform(openvdb::math::Transform::createLinearTransform(0.05));
  grid->setName("density");
  auto acc = grid->getAccessor();
  for (const openvdb::Coord& c : {openvdb::Coord(0, 0, 0), openvdb::Coord(7, 7, 7),
                                  openvdb::Coord(8, -1, 3), openvdb::Coord(-9, 15, -8),
                                  openvdb::Coord(23, 4, -17), openvdb::Coord(-1, -1, -1),
                                  // on the faces of the walker's 4^3-voxel cells
                                  openvdb::Coord(4, 4, 4), openvdb::Coord(3, -4, 12),
                                  openvdb::Coord(-5, 8, 4), openvdb::Coord(12, 3, -4)})
    acc.setValue(c, 0.7f);
  acc.setValueOn(openvdb::Coord(16, 16, 16), 0.f);  // active but invisible
  grid->tree().addTile(1, openvdb::Coord(-32, -32, 8), 0.4f, true);  // an 8^3 tile
  auto srcPtr = testsupport::gridSourceOf(*grid);
  const render::GridSource& src = *srcPtr;
  auto walker = src.makeSpanWalker();
  ASSERT_TRUE(walker);
  EXPECT_LT(src.occupiedFraction(), 0.5);
  auto sampler = src.makeSampler();
  const render::Aabb box = src.bounds();
  uint32_t seed = 99;
  auto rnd = [&] {
    seed = seed * 1664525u + 1013904223u;
    return (seed >> 8) * (1.0 / 16777216.0);
  };
  int visible = 0;
  const double h = 0.005;  // a tenth of a voxel
  for (int r = 0; r < 3000; ++r) {
    render::dvec3 o = box.lo + (box.hi - box.lo) * render::dvec3(rnd(), rnd(), rnd());
    render::dvec3 d(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5);
    if (r % 5 == 0) d[r % 3] = 0;  // axis-parallel components
    if (r % 11 == 0) d = render::dvec3(r % 2 ? 1 : -1, 0, 0);
    if (!(glm::length(d) > 0)) continue;
    render::Ray ray{o, glm::normalize(d)};
    double t0, t1;
    if (!render::intersect(ray, box, 0.0, 1e30, t0, t1)) continue;
    const auto spans = spansAlong(*walker, ray, t0, t1);
    for (double t = t0; t < t1; t += h) {
      render::dvec3 p = ray.origin + t * ray.dir - src.origin();
      float x = float(p.x), y = float(p.y), z = float(p.z), op = 0.f;
      sampler->opacity(&x, &y, &z, &op, 1);
      if (!(op > 0.f)) continue;
      ++visible;
      bool in = false;
      for (auto& s : spans) in |= t >= s.first && t < s.second;
      ASSERT_TRUE(in) << "ray " << r << ": a visible sample at t = " << t << " was skipped";
    }
  }
  EXPECT_GT(visible, 200);
}

// The walker's cells are finer than the 8^3 leaves: a ray through a leaf that passes
// more than a voxel from its only visible voxels gets no span, and a ray through those
// voxels gets one that covers them (with the 8^3 blocks of before, the whole leaf was
// one span).
TEST(GridSpans, CellsFinerThanLeavesSkipAnEmptyCorner) {
  openvdb::initialize();
  auto grid = openvdb::FloatGrid::create(0.f);
  const double h = 0.05;
  grid->setTransform(openvdb::math::Transform::createLinearTransform(h));
  grid->setName("density");
  auto acc = grid->getAccessor();
  acc.setValue(openvdb::Coord(0, 0, 0), 0.7f);  // one leaf: voxels 0..7
  acc.setValue(openvdb::Coord(7, 7, 7), 0.7f);
  auto src = testsupport::gridSourceOf(*grid);  // (outlives its walker)
  auto walker = src->makeSpanWalker();
  ASSERT_TRUE(walker);
  auto spans = [&](double iy, double iz) {
    return spansAlong(*walker, {render::dvec3(-20 * h, iy * h, iz * h), render::dvec3(1, 0, 0)},
                      0.0, 40 * h);
  };
  // Through the leaf at index y >= 4 (the upper cells), away from voxel (7, 7, 7): no
  // visible voxel within reach.
  EXPECT_TRUE(spans(4.5, 0.5).empty());
  EXPECT_TRUE(spans(5.5, 2.5).empty());
  EXPECT_TRUE(spans(0.5, 6.5).empty());
  // Through voxel (0, 0, 0): a span over index x in [-1, 1] at least, and no further
  // than the cells around it (x < 4).
  auto s0 = spans(0.25, 0.25);
  ASSERT_FALSE(s0.empty());
  const double x0 = s0.front().first / h - 20, x1 = s0.back().second / h - 20;
  EXPECT_LE(x0, -1.0);
  EXPECT_GE(x1, 1.0);
  EXPECT_LE(x1, 4.0 + 1e-6);
  // Through voxel (7, 7, 7): index x in [6, 8] covered.
  auto s7 = spans(7.0, 7.0);
  ASSERT_FALSE(s7.empty());
  EXPECT_LE(s7.front().first / h - 20, 6.0);
  EXPECT_GE(s7.back().second / h - 20, 8.0 - 1e-6);
}
