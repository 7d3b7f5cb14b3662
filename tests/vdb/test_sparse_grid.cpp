// GridSource on very sparse grids: when the leaves' bounding box is too large for the
// dense block tables (over 4M blocks) and the marked blocks' box too large for the dense
// walker (over 16M blocks), both fall back to the tree (accessor lookups, the
// hierarchical DDA). The fallbacks must give the same samples as the dense paths, and
// the walker must still report every span that holds matter.
#include "render/grid_source.h"

#include <gtest/gtest.h>

#include "support/temp_file.h"
#include <openvdb/openvdb.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <sys/resource.h>
#include <unistd.h>

namespace {

// A fog ball of radius r voxels (density falling linearly to 0 at the rim) at index c.
void addBall(openvdb::FloatGrid& g, const openvdb::Coord& c, int r) {
  auto acc = g.getAccessor();
  for (int i = -r; i <= r; ++i)
    for (int j = -r; j <= r; ++j)
      for (int k = -r; k <= r; ++k) {
        double d = std::sqrt(double(i * i + j * j + k * k));
        if (d < r) acc.setValue(c.offsetBy(i, j, k), float(1.0 - d / r));
      }
}

std::string writeGrid(openvdb::FloatGrid::Ptr g, const char* tag) {
  g->setName("density");
  g->setGridClass(openvdb::GRID_FOG_VOLUME);
  g->setTransform(openvdb::math::Transform::createLinearTransform(0.01));
  std::string path = testsupport::tempPath(std::string("sparse_") + tag + ".vdb");
  openvdb::io::File(path).write({g});
  return path;
}

}  // namespace

TEST(SparseGrid, TreeFallbacksSampleAndSkipLikeTheDensePaths) {
  openvdb::initialize();
  auto near = openvdb::FloatGrid::create(0.f);
  addBall(*near, openvdb::Coord(0, 0, 0), 12);
  auto sparse = near->deepCopy();
  // Far balls: the leaves span 375^3 blocks (> 4M table entries, > 16M walker blocks).
  for (const openvdb::Coord& c : {openvdb::Coord(3000, 0, 0), openvdb::Coord(0, 3000, 0),
                                  openvdb::Coord(0, 0, 3000)})
    addBall(*sparse, c, 6);
  const std::string pa = writeGrid(near, "near"), pb = writeGrid(sparse, "sparse");
  render::GridSource a(pa, render::GridSourceOptions()), b(pb, render::GridSourceOptions());
  std::remove(pa.c_str());
  std::remove(pb.c_str());
  auto sa = a.makeSampler(), sb = b.makeSampler();
  ASSERT_EQ(a.origin(), render::dvec3(0));
  ASSERT_EQ(b.origin(), render::dvec3(0));

  // Samples around the near ball: the same trilinear values either way.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-0.14f, 0.14f);
  int inside = 0;
  for (int i = 0; i < 4000; ++i) {
    float x = u(rng), y = u(rng), z = u(rng), ta, tb;
    sa->opticalDepth(&x, &y, &z, &ta, 1);
    sb->opticalDepth(&x, &y, &z, &tb, 1);
    ASSERT_EQ(ta, tb) << x << " " << y << " " << z;
    inside += ta > 0.f;
  }
  EXPECT_GT(inside, 1000);
  // And at the far balls the fallback still finds the matter.
  float fx = 30.f, fy = 0.f, fz = 0.f, tf;
  sb->opticalDepth(&fx, &fy, &fz, &tf, 1);
  EXPECT_GT(tf, 0.f);

  // Rays through the near ball and towards a far one: every point with matter lies in a
  // span the walker reported.
  auto walker = b.makeSpanWalker();
  ASSERT_TRUE(walker);
  std::uniform_real_distribution<double> dir(-1, 1);
  int checked = 0;
  for (int r = 0; r < 200; ++r) {
    render::dvec3 target(u(rng), u(rng), u(rng));
    if (r % 4 == 0) target = render::dvec3(30, 0, 0);
    render::dvec3 o = target + 0.5 * glm::normalize(render::dvec3(dir(rng), dir(rng), dir(rng)));
    render::Ray ray{o, glm::normalize(target - o)};
    const double t1 = 1.0;
    walker->begin(ray, 0.0, t1);
    std::vector<std::pair<double, double>> spans;
    double s0, s1;
    while (walker->next(s0, s1)) spans.push_back({s0, s1});
    for (double t = 0; t < t1; t += 0.0025) {
      render::dvec3 p = ray.origin + t * ray.dir;
      float x = float(p.x), y = float(p.y), z = float(p.z), tau;
      sb->opticalDepth(&x, &y, &z, &tau, 1);
      if (!(tau > 0.f)) continue;
      ++checked;
      bool covered = false;
      for (auto& s : spans) covered |= t >= s.first && t <= s.second;
      ASSERT_TRUE(covered) << "matter at t = " << t << " outside every span (ray " << r << ")";
    }
  }
  EXPECT_GT(checked, 1000);
}

// Active tiles over a huge index space (issue 15): 4096 root tiles of 4096^3 voxels
// cover 65536^3 in a 70 KB file. The walker's block mask marks them without leaves
// (before: 10 GB of mask leaves and 36 s along the tiles' one-block margins), and still
// reports the margin where a trilinear sample reads the tile: the half voxel just below
// the grid's low corner.
TEST(SparseGrid, HugeTiledGridLoadsInBoundedMemoryAndTheWalkerCoversItsMargin) {
  openvdb::initialize();
  auto g = openvdb::FloatGrid::create(0.f);
  g->tree().fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(65535)), 0.5f, true);
  ASSERT_EQ(g->tree().activeTileCount(), 4096u);
  ASSERT_EQ(g->tree().leafCount(), 0u);
  const std::string path = writeGrid(g, "tiles");
  rusage before{};
  getrusage(RUSAGE_SELF, &before);
  render::GridSource src(path, render::GridSourceOptions());
  rusage after{};
  getrusage(RUSAGE_SELF, &after);
  std::remove(path.c_str());
  EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 1L << 20) << "KB of peak memory to load";
  auto walker = src.makeSpanWalker();
  ASSERT_TRUE(walker);
  // A ray along +x from below the grid, through voxel row (y, z) = (100, 100): the
  // first sample that reads the tile is at index x = -1 (voxel 0 at +1), world -0.01.
  render::Ray ray{render::dvec3(-1.0, 1.0, 1.0), render::dvec3(1, 0, 0)};
  walker->begin(ray, 0.0, 2.0);
  double s0, s1, first = -1, reach = -1;
  while (walker->next(s0, s1)) {
    if (first < 0) first = reach = s0;
    EXPECT_LE(s0, reach + 1e-9) << "a gap in the spans before t = " << s0;
    reach = std::max(reach, s1);
  }
  EXPECT_GE(first, 0.0);
  EXPECT_LE(first, 1.0 - 0.01) << "the spans must start by the sample cell below voxel 0";
  EXPECT_GE(reach, 2.0 - 1e-9);
  auto s = src.makeSampler();
  float x = 1.5f, y = 1.0f, z = 1.0f, tau;
  s->opticalDepth(&x, &y, &z, &tau, 1);
  EXPECT_GT(tau, 0.f);
}
