// Attribute values outside matter (issue 16; voxelize/src/attribute_apron.h): scenes of
// two objects of different colours, voxelised and sampled with plain trilinear weights
// (OpenVDB's BoxSampler: how Blender, Houdini, vdb_render and NanoVDB's samplers read
// a grid). Wherever the plain-trilinear density is above a small threshold and only one
// object has matter within reach of the cell, the plain-trilinear colour (and a float
// attribute) is that object's own, with no fringe of the other. Also: the apron holds an
// extrapolation of the matter beside it (in tiles too), the geometry and view grids keep
// their fields, the metadata says which grids were extrapolated, and the grids are the
// same bits for 1 and 2 threads.
#include "fileio/grid_contract.h"
#include "fileio/scene_axes.h"
#include "voxel/voxelizer.h"

#include "field/scene.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>

#include <gtest/gtest.h>

#include "support/temp_file.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

namespace {

// A red box and a blue box, with a gap of 0.2 between them along x (4 voxels at --res
// 40) or touching (`gap` 0). The union takes the first operand's attributes where
// neither has matter, so on main the blue box's apron held red.
std::string twoBoxes(double gap) {
  const double c = 0.26 + 0.5 * gap;  // box centres at -c, c; half-width 0.26
  return "object red_box {\n"
         "  opacity = abs(x + " + std::to_string(c) + ") <= 0.26 && abs(y) <= 0.3 && abs(z) <= 0.3 ? 0.8 : 0\n"
         "  red = 1  green = 0  blue = 0  diffuse = 0.2\n"
         "}\n"
         "object blue_box {\n"
         "  opacity = abs(x - " + std::to_string(c) + ") <= 0.26 && abs(y) <= 0.3 && abs(z) <= 0.3 ? 0.8 : 0\n"
         "  red = 0  green = 0  blue = 1  diffuse = 0.9\n"
         "}\n"
         "scene = union(red_box, blue_box)\n"
         "render { sampling_distance = 0.01  bounds = (-1, -1, -1, 1, 1, 1) }\n";
}

// After smoke.cvg: a soft fog ball resting on (and dipping into) an opaque floor slab
// whose colour varies smoothly; the ball first, so the floor's apron held white.
const char* kFogOnFloor =
    "object smoke {\n"
    "  opacity = 0.06 * smoothstep(0, 0.3, 1 - length(p - vec3(0, -0.2, 0)) / 0.35)\n"
    "  red = 0.9  green = 0.9  blue = 0.95  diffuse = 0.9\n"
    "}\n"
    "object ground {\n"
    "  opacity = abs(y + 0.5) <= 0.03 && abs(x) <= 0.8 && abs(z) <= 0.8 ? 1 : 0\n"
    "  red = 0.3 + 0.2 * x  green = 0.45  blue = 0.4 - 0.1 * z  diffuse = 0.3\n"
    "}\n"
    "scene = union(smoke, ground)\n"
    "render { sampling_distance = 0.01  bounds = (-1, -0.6, -1, 1, 0.2, 1) }\n";

struct Voxelised {
  field::Scene scene;
  voxel::Stats stats;
  openvdb::GridPtrVecPtr grids;
  template <class GridT> typename GridT::Ptr grid(const std::string& name) const {
    for (auto& g : *grids)
      if (g->getName() == name) return openvdb::gridPtrCast<GridT>(g);
    return nullptr;
  }
};

// The scene voxelised at --res `res` with `threads` threads (0: all), read back.
Voxelised voxelise(field::Scene scene, int res, int threads = 0) {
  Voxelised v;
  v.scene = std::move(scene);
  voxel::Options o;
  o.resolution = res;
  o.threads = threads;
  o.quiet = true;
  testsupport::TempFile out("apron.vdb");
  v.stats = voxel::voxelizeScene(v.scene, o, out.path);
  openvdb::initialize();
  openvdb::io::File f(out.path);
  f.open();
  v.grids = f.getGrids();
  // In the scene's axes, where the live fields are (Blender samples the file's rotated
  // world; the same voxels either way).
  fileio::undoSceneAxes(*v.grids, f.getMetadata().get(), out.path);
  f.close();
  return v;
}
Voxelised voxelise(const std::string& text, int res) {
  return voxelise(field::parseScene("<apron test>", text), res);
}

struct FringeResult {
  uint64_t tested = 0;    // points with density, one object within reach
  uint64_t boundary = 0;  // of them, in a cell with an apron corner
  uint64_t contact = 0;   // points with both objects within reach (not tested)
  double colorError = 0, attrError = 0;  // the largest, over the tested points
  double at[3] = {0, 0, 0};              // where the colour error is largest
};

// Plain-trilinear colour and `attr` (a float attribute; "" for none) against each point's own object (live fields), at
// `samples` uniform points in the bounds where the trilinear opacity exceeds 1e-3 (and
// `skip`, if given, is false). A
// cell's reach is the 4^3 voxels its corners and their neighbours cover: what its
// trilinear stencil reads, and what the apron voxels among them are extrapolated from.
FringeResult fringe(const Voxelised& v, const std::vector<std::string>& objects,
                    const std::string& attr, int samples,
                    const std::function<bool(const openvdb::Vec3d&)>& skip = nullptr) {
  const field::Dag& dag = *v.scene.dag;
  auto density = v.grid<openvdb::FloatGrid>(fileio::kDensityGrid);
  auto color = v.grid<openvdb::Vec3SGrid>(fileio::kColorGrid);
  auto fattr = attr.empty() ? nullptr : v.grid<openvdb::FloatGrid>(attr);
  EXPECT_TRUE(density && color && (fattr || attr.empty()));
  if (!density || !color || (!fattr && !attr.empty())) return {};
  const double h = v.stats.voxelSize, delta = v.scene.render.samplingDistance;
  // Whether object k has matter at voxel c (its own opacity > 0 there), evaluated once
  // per voxel, on demand, over the index box and a margin.
  const int pad = 3;
  int lo[3], n[3];
  for (int d = 0; d < 3; ++d) {
    lo[d] = v.stats.indexMin[d] - pad;
    n[d] = v.stats.indexMax[d] - v.stats.indexMin[d] + 1 + 2 * pad;
  }
  std::vector<std::vector<signed char>> memo(
      objects.size(), std::vector<signed char>(size_t(n[0]) * n[1] * n[2], -1));
  auto matter = [&](size_t k, const openvdb::Coord& c) {
    signed char& m = memo[k][(size_t(c[0] - lo[0]) * n[1] + (c[1] - lo[1])) * n[2] + (c[2] - lo[2])];
    if (m < 0)
      m = dag.evalReference(v.scene.objects.at(objects[k]).opacity, c[0] * h, c[1] * h, c[2] * h) > 0;
    return m == 1;
  };
  auto own = [&](size_t k, const std::string& a, double x, double y, double z) {
    auto node = v.scene.objects.at(objects[k]).get(a);
    return node ? dag.evalReference(*node, x, y, z) : field::attributeDefault(a);
  };
  openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> ds(*density),
      as(fattr ? *fattr : *density);
  openvdb::tools::GridSampler<openvdb::Vec3SGrid, openvdb::tools::BoxSampler> cs(*color);
  auto dacc = density->getConstAccessor();
  std::mt19937_64 rng(16);
  std::uniform_real_distribution<double> ux(v.stats.boundsMin[0], v.stats.boundsMax[0]),
      uy(v.stats.boundsMin[1], v.stats.boundsMax[1]), uz(v.stats.boundsMin[2], v.stats.boundsMax[2]);
  FringeResult r;
  for (int s = 0; s < samples; ++s) {
    const openvdb::Vec3d p(ux(rng), uy(rng), uz(rng));
    if ((skip && skip(p)) || !(fileio::densityToOpacity(ds.wsSample(p), delta) > 1e-3)) continue;
    const openvdb::Coord c = openvdb::Coord::floor(density->worldToIndex(p));
    std::vector<size_t> near;
    for (size_t k = 0; k < objects.size(); ++k) {
      bool any = false;
      for (int i = -1; i <= 2 && !any; ++i)
        for (int j = -1; j <= 2 && !any; ++j)
          for (int l = -1; l <= 2 && !any; ++l)
            any = matter(k, c.offsetBy(i, j, l));
      if (any) near.push_back(k);
    }
    if (near.size() != 1) {
      r.contact += near.size() > 1;
      continue;
    }
    const size_t k = near[0];
    ++r.tested;
    bool apronCorner = false;
    for (int q = 0; q < 8; ++q)
      apronCorner |= !(dacc.getValue(c.offsetBy(q >> 2, (q >> 1) & 1, q & 1)) > 0.f);
    r.boundary += apronCorner;
    const openvdb::Vec3s col = cs.wsSample(p);
    double e = 0;
    for (int ch = 0; ch < 3; ++ch)
      e = std::max(e, std::fabs(col[ch] - own(k, fileio::kColorComponents[ch], p[0], p[1], p[2])));
    if (e > r.colorError) {
      r.colorError = e;
      for (int d = 0; d < 3; ++d) r.at[d] = p[d];
    }
    if (fattr)
      r.attrError = std::max(r.attrError, std::fabs(as.wsSample(p) - own(k, attr, p[0], p[1], p[2])));
  }
  return r;
}

std::string where(const FringeResult& r) {
  return "largest colour error " + std::to_string(r.colorError) + " at (" + std::to_string(r.at[0]) +
         ", " + std::to_string(r.at[1]) + ", " + std::to_string(r.at[2]) + "); " +
         std::to_string(r.tested) + " points tested, " + std::to_string(r.boundary) +
         " in boundary cells, " + std::to_string(r.contact) + " at contacts";
}

// Every active value of a and b (voxels and tiles) is the same, bit for bit.
template <class GridT> bool sameBits(const GridT& a, const GridT& b) {
  if (a.activeVoxelCount() != b.activeVoxelCount() ||
      a.tree().activeTileCount() != b.tree().activeTileCount() ||
      a.tree().leafCount() != b.tree().leafCount())
    return false;
  auto acc = b.getConstAccessor();
  for (auto it = a.cbeginValueOn(); it; ++it) {
    typename GridT::ValueType v;
    if (!acc.probeValue(it.getCoord(), v) || acc.getValueDepth(it.getCoord()) !=
                                                 a.getConstAccessor().getValueDepth(it.getCoord()))
      return false;
    const typename GridT::ValueType w = *it;
    if (std::memcmp(&v, &w, sizeof v) != 0) return false;
  }
  return true;
}

}  // namespace

TEST(AttributeApron, NoFringeBetweenBoxesWithAGap) {
  Voxelised v = voxelise(twoBoxes(0.2), 40);
  FringeResult r = fringe(v, {"red_box", "blue_box"}, "diffuse", 60000);
  EXPECT_GT(r.boundary, 500u) << where(r);
  EXPECT_EQ(r.contact, 0u) << where(r);
  EXPECT_LT(r.colorError, 1e-5) << where(r);
  EXPECT_LT(r.attrError, 1e-5) << where(r);
}

TEST(AttributeApron, NoFringeBetweenTouchingBoxes) {
  Voxelised v = voxelise(twoBoxes(0), 40);
  FringeResult r = fringe(v, {"red_box", "blue_box"}, "diffuse", 60000);
  EXPECT_GT(r.boundary, 500u) << where(r);
  EXPECT_GT(r.contact, 100u) << where(r);  // the shared face: colour mixes there, untested
  EXPECT_LT(r.colorError, 1e-5) << where(r);
  EXPECT_LT(r.attrError, 1e-5) << where(r);
}

TEST(AttributeApron, NoFringeOfTheFogOnTheFloor) {
  Voxelised v = voxelise(kFogOnFloor, 48);
  FringeResult r = fringe(v, {"smoke", "ground"}, "diffuse", 80000);
  EXPECT_GT(r.boundary, 500u) << where(r);
  EXPECT_GT(r.contact, 10u) << where(r);
  // The floor's colour changes by 0.2 per unit: an apron voxel continues its neighbours,
  // within 0.2 * sqrt(3) * h of the field there.
  EXPECT_LT(r.colorError, 0.2 * std::sqrt(3.0) * v.stats.voxelSize) << where(r);
  EXPECT_LT(r.attrError, 1e-5) << where(r);
}

TEST(AttributeApron, ApronContinuesMatterGeometryAndViewsKeepTheirFields) {
  // A ball whose red rises along x, with a geometry field, and a second ball that casts
  // no shadow (so a density_shadow view grid is written). Radii off the voxel centres'
  // distances, so float and double agree on which voxels hold matter.
  Voxelised v = voxelise(
      "object ball {\n"
      "  opacity = max(0, 0.605 - length(p - vec3(-0.35, 0, 0)))\n"
      "  red = 0.5 + 0.4 * x  geometry = 0.605 - length(p - vec3(-0.35, 0, 0))\n"
      "}\n"
      "object ghost {\n"
      "  opacity = max(0, 0.255 - length(p - vec3(0.65, 0, 0)))  casts_shadows = 0\n"
      "  red = 0.2  geometry = 0.255 - length(p - vec3(0.65, 0, 0))\n"
      "}\n"
      "scene = union(ball, ghost)\n"
      "render { sampling_distance = 0.01  bounds = (-1, -1, -1, 1, 1, 1) }\n",
      40);
  const field::Dag& dag = *v.scene.dag;
  auto density = v.grid<openvdb::FloatGrid>(fileio::kDensityGrid);
  auto color = v.grid<openvdb::Vec3SGrid>(fileio::kColorGrid);
  auto geometry = v.grid<openvdb::FloatGrid>(fileio::kGeometryGrid);
  auto shadow = v.grid<openvdb::FloatGrid>(fileio::kViewGrids[2]);
  ASSERT_TRUE(density && color && geometry && shadow);
  auto apron = [](const openvdb::GridBase& g) {
    auto m = g.getMetadata<openvdb::StringMetadata>(fileio::kMetaAttributeApron);
    return m ? m->value() : std::string("(none)");
  };
  EXPECT_EQ(apron(*color), fileio::kApronExtrapolated);
  EXPECT_EQ(apron(*geometry), fileio::kApronField);
  EXPECT_EQ(apron(*shadow), fileio::kApronField);
  EXPECT_EQ(apron(*density), "(none)");
  const double h = v.stats.voxelSize;
  auto dacc = density->getConstAccessor();
  auto sacc = shadow->getConstAccessor();
  auto gacc = geometry->getConstAccessor();
  uint64_t apronVoxels = 0;
  for (auto it = color->cbeginValueOn(); it; ++it) {
    const openvdb::Coord c = it.getCoord();
    const double x = c[0] * h, y = c[1] * h, z = c[2] * h;
    const double live = dag.evalReference(v.scene.root.attributes.at("red"), x, y, z);
    const double geo = dag.evalReference(v.scene.root.attributes.at("geometry"), x, y, z);
    EXPECT_NEAR(gacc.getValue(c), geo, 1e-5) << c;  // the live field, apron included
    if (dacc.getValue(c) > 0.f) {
      EXPECT_NEAR((*it)[0], live, 1e-6) << c;  // matter: its own value
      continue;
    }
    ++apronVoxels;
    EXPECT_EQ(sacc.getValue(c), 0.f) << c;  // a density: none outside matter
    // The ball's apron: a mean of its neighbours, within 0.4 h of the field at c. (The
    // ghost's apron holds 0.2, the ghost's colour, where on main it held the ball's.)
    const double ownRed = x < 0.325 ? live : 0.2;
    EXPECT_NEAR((*it)[0], ownRed, 0.4 * h + 1e-6) << c;
  }
  EXPECT_GT(apronVoxels, 1000u);
}

TEST(AttributeApron, TheRuleHoldsInTilesToo) {
  // A slab exactly six voxels thick inside one leaf (x index 1..6 at voxel size 1/32):
  // its support fills the leaf, which the dilation prunes to a tile, two voxels of apron
  // included; its colour is constant in each 8^3 block but changes at y = 0, so the
  // apron of the blocks beside y = 0 must be split off their tiles and come out
  // different. And a fog ball with a constant interior: density and colour tiles next
  // to leaves.
  Voxelised v = voxelise(
      "object slab {\n"
      "  opacity = x > 0.5 / 32 && x < 6.5 / 32 && abs(y) < 0.5 && abs(z) < 0.5 ? 1 : 0\n"
      "  red = y < 0 ? 0.2 : 0.6  green = 0.8  blue = 0.1\n"
      "}\n"
      "object ball {\n"
      "  opacity = 0.5 * clamp((0.7 - length(p - vec3(-1.2, 0, 0))) / 0.1, 0, 1)\n"
      "  red = 0.9  green = 0.2  blue = 0.2\n"
      "}\n"
      "scene = union(slab, ball)\n"
      "render { sampling_distance = 0.01  bounds = (-2, -1, -1, 0.5, 1, 1) }\n",
      80);  // voxel size 2.5 / 80 = 1/32
  ASSERT_DOUBLE_EQ(v.stats.voxelSize, 1.0 / 32);
  auto density = v.grid<openvdb::FloatGrid>(fileio::kDensityGrid);
  auto color = v.grid<openvdb::Vec3SGrid>(fileio::kColorGrid);
  ASSERT_TRUE(density && color);
  EXPECT_GT(color->tree().activeTileCount(), 0u);
  // Every apron voxel of the colour, in leaves and in tiles, is the mean of its
  // neighbours in matter weighted by density / |offset|^2.
  auto dacc = density->getConstAccessor();
  auto cacc = color->getConstAccessor();
  uint64_t apron = 0, inTiles = 0, wrong = 0;
  for (auto it = color->cbeginValueOn(); it; ++it) {
    openvdb::CoordBBox bb;
    it.getBoundingBox(bb);
    for (auto ci = bb.begin(); ci; ++ci) {
      const openvdb::Coord c = *ci;
      if (dacc.getValue(c) > 0.f) continue;
      ++apron;
      inTiles += !it.isVoxelValue();
      double sum[3] = {0, 0, 0}, W = 0;
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const openvdb::Coord q = c.offsetBy(dx, dy, dz);
            const int n = (dx != 0) + (dy != 0) + (dz != 0);
            if (n == 0 || !(dacc.getValue(q) > 0.f)) continue;
            const double w = dacc.getValue(q) / double(n);
            for (int k = 0; k < 3; ++k) sum[k] += w * cacc.getValue(q)[k];
            W += w;
          }
      bool ok = W > 0;
      for (int k = 0; k < 3 && ok; ++k) ok = std::fabs(cacc.getValue(c)[k] - sum[k] / W) < 1e-6;
      wrong += !ok;
      if (!ok && wrong < 5) ADD_FAILURE() << "apron voxel " << c << " holds " << cacc.getValue(c);
    }
  }
  EXPECT_GT(apron, 3000u);
  EXPECT_GT(inTiles, 0u);  // blocks of constant colour made tiles again
  EXPECT_EQ(wrong, 0u) << "of " << apron << " apron voxels";
  // Not within the reach (two voxels) of the slab's own step in colour at y = 0.
  FringeResult r = fringe(v, {"slab", "ball"}, "", 40000, [](const openvdb::Vec3d& p) {
    return std::fabs(p[1]) < 2.0 / 32;
  });
  EXPECT_GT(r.boundary, 300u) << where(r);
  EXPECT_LT(r.colorError, 1e-5) << where(r);
}

TEST(AttributeApron, SameBitsForOneAndTwoThreads) {
  const field::Scene sc = field::loadScene(FIELDVOL_SOURCE_DIR "/data/scenes/smoke.cvg");
  openvdb::GridPtrVecPtr g[2];
  for (int t = 0; t < 2; ++t) g[t] = voxelise(sc, 64, t + 1).grids;
  ASSERT_EQ(g[0]->size(), g[1]->size());
  for (size_t i = 0; i < g[0]->size(); ++i) {
    const auto& a = (*g[0])[i];
    const auto& b = (*g[1])[i];
    ASSERT_EQ(a->getName(), b->getName());
    bool same = false;
    if (auto fa = openvdb::gridConstPtrCast<openvdb::FloatGrid>(a))
      same = sameBits(*fa, *openvdb::gridConstPtrCast<openvdb::FloatGrid>(b));
    else
      same = sameBits(*openvdb::gridConstPtrCast<openvdb::Vec3SGrid>(a),
                      *openvdb::gridConstPtrCast<openvdb::Vec3SGrid>(b));
    EXPECT_TRUE(same) << a->getName();
  }
}
