#include "render/grid_source.h"

#include "render/vdb_read.h"
#include "render/vdb_file_check.h"
#include "tree_dda.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace render {

namespace {

// Float attribute grids the shading reads (the block arrays in the same order below).
constexpr int kNumAttr = 8;
const char* kAttrNames[kNumAttr] = {"ambient",    "diffuse",    "specular", "shininess",
                                    "reflection", "refraction", "ior",      "receives_shadows"};
// What each class of rays sees, in our files of scenes with effect flags (voxelize
// writes them; `density` is then what any class sees).
const char* kViewNames[field::kNumRayClasses] = {"density_primary", "density_secondary",
                                                 "density_shadow"};

std::string gridList(const openvdb::GridPtrVec& grids) {
  std::ostringstream s;
  for (size_t i = 0; i < grids.size(); ++i) {
    if (i) s << ", ";
    s << "'" << grids[i]->getName() << "' (" << grids[i]->valueType() << ")";
  }
  return grids.empty() ? std::string("none") : s.str();
}

bool isPoints(const openvdb::GridBase& g) {
  return g.valueType().find("ptdata") != std::string::npos || g.isType<openvdb::points::PointDataGrid>();
}

bool finiteValue(float v) { return std::isfinite(v); }
bool finiteValue(const openvdb::Vec3s& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

// Refuse a grid holding NaN or inf, naming the file, the grid and the first voxel.
// Leaf buffers are scanned directly (fast); tiles through a value iterator that stops
// above the leaves.
template <class GridT>
void checkFinite(const GridT& grid, const std::string& path) {
  using TreeT = typename GridT::TreeType;
  auto fail = [&](const openvdb::Coord& c, const typename GridT::ValueType& v) {
    std::ostringstream s;
    s << "'" << path << "': grid '" << grid.getName() << "' holds a non-finite value (" << v
      << ") at voxel (" << c.x() << ", " << c.y() << ", " << c.z() << "); refusing to render it";
    throw std::runtime_error(s.str());
  };
  // In parallel: touching every buffer also loads a delay-loaded file's leaves.
  std::vector<const typename TreeT::LeafNodeType*> leaves;
  leaves.reserve(grid.tree().leafCount());
  grid.tree().getNodes(leaves);
  std::atomic<size_t> firstBad{leaves.size()};
  tbb::parallel_for(tbb::blocked_range<size_t>(0, leaves.size(), 64),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t l = r.begin(); l < r.end(); ++l) {
                        const auto* buf = leaves[l]->buffer().data();
                        bool ok = true;
                        for (openvdb::Index i = 0; i < TreeT::LeafNodeType::SIZE; ++i)
                          ok &= finiteValue(buf[i]);
                        if (ok) continue;
                        for (auto v = leaves[l]->cbeginValueOn(); v; ++v)
                          if (!finiteValue(*v)) {
                            size_t cur = firstBad.load();
                            while (l < cur && !firstBad.compare_exchange_weak(cur, l)) {
                            }
                            break;
                          }
                      }
                    });
  if (firstBad.load() < leaves.size())
    for (auto v = leaves[firstBad.load()]->cbeginValueOn(); v; ++v)
      if (!finiteValue(*v)) fail(v.getCoord(), *v);
  auto it = grid.tree().cbeginValueOn();
  it.setMaxDepth(TreeT::ValueOnCIter::LEAF_DEPTH - 1);
  for (; it; ++it)
    if (!finiteValue(*it)) fail(it.getCoord(), *it);
}

// A dense table over a grid's leaf bounding box (dilated by one block) at 8^3-block
// resolution: block -> its 512 values in leaf order (the leaf's own buffer, or a shared
// buffer filled with the tile's or the background's value where there is no leaf).
// Built once per grid and shared by every sampler: a sample's blocks are found with an
// index computation and one load instead of a tree descent. Blocks outside the table
// (active tiles beyond the leaves) go through the accessor as before.
template <class TreeT>
class BlockTable {
 public:
  using ValueT = typename TreeT::ValueType;
  using LeafT = typename TreeT::LeafNodeType;
  static constexpr size_t kMaxEntries = size_t(1) << 22;  // 32 MB of pointers at most
  static constexpr int kMaxConstants = 4096;              // distinct tile values

  explicit BlockTable(const TreeT& tree) {
    std::vector<const LeafT*> leaves;
    leaves.reserve(tree.leafCount());
    tree.getNodes(leaves);
    if (leaves.empty()) return;
    openvdb::Coord lo = openvdb::Coord::max(), hi = openvdb::Coord::min();
    for (const LeafT* l : leaves) {
      const openvdb::Coord b(l->origin().x() >> 3, l->origin().y() >> 3, l->origin().z() >> 3);
      lo.minComponent(b);
      hi.maxComponent(b);
    }
    size_t total = 1;
    for (int a = 0; a < 3; ++a) {
      lo_[a] = lo[a] - 1;
      n_[a] = hi[a] - lo[a] + 3;
      total *= size_t(n_[a]);
      if (total > kMaxEntries) return;  // too sparse or too large: the accessor serves
    }
    const ValueT bg = tree.background();
    const ValueT* bgBlock = constant(bg);
    ptr_.assign(total, bgBlock);
    // Tiles (active or not) with a value other than the background, clipped to the
    // table: the root's, then the internal nodes' slots inside the table only.
    const openvdb::CoordBBox box(
        openvdb::Coord(lo_[0] * 8, lo_[1] * 8, lo_[2] * 8),
        openvdb::Coord((lo_[0] + n_[0]) * 8 - 1, (lo_[1] + n_[1]) * 8 - 1, (lo_[2] + n_[2]) * 8 - 1));
    bool ok = true;
    auto tile = [&](openvdb::CoordBBox bb, const ValueT& v) {
      if (!ok || openvdb::math::isExactlyEqual(v, bg)) return;
      bb.intersect(box);
      if (bb.empty()) return;
      const ValueT* c = constant(v);
      if (!c) {  // too many distinct tile values: no table
        ok = false;
        return;
      }
      for (int x = bb.min().x() >> 3; x <= bb.max().x() >> 3; ++x)
        for (int y = bb.min().y() >> 3; y <= bb.max().y() >> 3; ++y)
          for (int z = bb.min().z() >> 3; z <= bb.max().z() >> 3; ++z) ptr_[index(x, y, z)] = c;
    };
    using Node2 = typename TreeT::RootNodeType::ChildNodeType;
    for (auto it = tree.root().cbeginValueAll(); it; ++it)
      tile(openvdb::CoordBBox::createCube(it.getCoord(), Node2::DIM), *it);
    using Node1 = typename Node2::ChildNodeType;
    std::vector<const Node2*> n2;
    std::vector<const Node1*> n1;
    tree.getNodes(n2);
    tree.getNodes(n1);
    for (const Node2* n : n2) tiles(*n, box, tile);
    for (const Node1* n : n1) tiles(*n, box, tile);
    if (!ok) {
      ptr_.clear();
      return;
    }
    for (const LeafT* l : leaves)
      ptr_[index(l->origin().x() >> 3, l->origin().y() >> 3, l->origin().z() >> 3)] =
          l->buffer().data();
  }

  bool empty() const { return ptr_.empty(); }
  // The values of block (bx, by, bz) (block coordinates = voxel coordinates >> 3), or
  // nullptr outside the table.
  __attribute__((always_inline)) const ValueT* block(int bx, int by, int bz) const {
    const unsigned x = unsigned(bx - lo_[0]), y = unsigned(by - lo_[1]), z = unsigned(bz - lo_[2]);
    if (x >= unsigned(n_[0]) || y >= unsigned(n_[1]) || z >= unsigned(n_[2])) return nullptr;
    return ptr_[(size_t(x) * unsigned(n_[1]) + y) * unsigned(n_[2]) + z];
  }

  // The blocks of a trilinear stencil: P[(i<<2)|(j<<1)|k] = block (bx + i*sx, by + j*sy,
  // bz + k*sz) for s* in {0, 1}; false when one is outside the table.
  __attribute__((always_inline)) bool stencil(int bx, int by, int bz, int sx, int sy, int sz,
                                              const ValueT* P[8]) const {
    const unsigned x = unsigned(bx - lo_[0]), y = unsigned(by - lo_[1]), z = unsigned(bz - lo_[2]);
    // x and x + sx in [0, n) (s* is 0 or 1): x < n - sx, in unsigned arithmetic.
    if (x >= unsigned(n_[0]) - unsigned(sx) || y >= unsigned(n_[1]) - unsigned(sy) ||
        z >= unsigned(n_[2]) - unsigned(sz))
      return false;
    const size_t nz = unsigned(n_[2]), dy = nz * unsigned(sy), dx = nz * unsigned(n_[1]) * unsigned(sx);
    const ValueT* const* p = ptr_.data() + (size_t(x) * unsigned(n_[1]) + y) * nz + z;
    P[0] = p[0];
    P[1] = p[sz];
    P[2] = p[dy];
    P[3] = p[dy + sz];
    P[4] = p[dx];
    P[5] = p[dx + sz];
    P[6] = p[dx + dy];
    P[7] = p[dx + dy + sz];
    return true;
  }

 private:
  // The tile slots of an internal node that overlap `box`: f(tile box, value).
  template <class NodeT, class F>
  static void tiles(const NodeT& node, const openvdb::CoordBBox& box, F&& f) {
    constexpr int L = NodeT::LOG2DIM, C = NodeT::ChildNodeType::TOTAL;
    openvdb::CoordBBox nb = node.getNodeBoundingBox();
    nb.intersect(box);
    if (nb.empty()) return;
    const openvdb::Coord o = node.origin();
    const openvdb::Coord lo = (nb.min() - o) >> C, hi = (nb.max() - o) >> C;
    const auto* table = node.getTable();
    for (int x = lo.x(); x <= hi.x(); ++x)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int z = lo.z(); z <= hi.z(); ++z) {
          const openvdb::Index n = (openvdb::Index(x) << 2 * L) + (openvdb::Index(y) << L) + openvdb::Index(z);
          if (node.isChildMaskOn(n)) continue;
          const openvdb::Coord t0 = o + openvdb::Coord(x << C, y << C, z << C);
          f(openvdb::CoordBBox(t0, t0 + openvdb::Coord((1 << C) - 1)), table[n].getValue());
        }
  }
  size_t index(int bx, int by, int bz) const {
    return (size_t(bx - lo_[0]) * n_[1] + size_t(by - lo_[1])) * n_[2] + size_t(bz - lo_[2]);
  }
  const ValueT* constant(const ValueT& v) {
    for (const auto& c : constants_)
      if (openvdb::math::isExactlyEqual(c[0], v)) return c.get();
    if (int(constants_.size()) >= kMaxConstants) return nullptr;
    constants_.emplace_back(new ValueT[LeafT::SIZE]);
    std::fill(constants_.back().get(), constants_.back().get() + LeafT::SIZE, v);
    return constants_.back().get();
  }
  int lo_[3] = {0, 0, 0}, n_[3] = {0, 0, 0};
  std::vector<const ValueT*> ptr_;
  std::vector<std::unique_ptr<ValueT[]>> constants_;
};

using FloatTable = BlockTable<openvdb::FloatTree>;

}  // namespace

struct GridSource::Impl {
  std::string path;
  openvdb::FloatGrid::Ptr density;  // or the level set
  openvdb::Vec3SGrid::Ptr color;
  openvdb::FloatGrid::Ptr attr[kNumAttr];
  openvdb::FloatGrid::Ptr views[field::kNumRayClasses];  // per ray class, when present
  openvdb::FloatGrid::Ptr geometry;
  bool levelSet = false;
  bool ours = false;
  bool fallbackGeometry = false;
  double delta = 1;          // the sampling distance opacity is defined for
  double extinction = 1;     // third-party: absorb + scatter
  float albedo = 1;          // third-party: scatter / (absorb + scatter)
  double voxel = 1;
  Aabb box;
  dvec3 origin{0, 0, 0};  // of the samplers' local frame
  std::vector<GridInfo> infos;
  const FieldSource* fallback = nullptr;
  std::unique_ptr<TreeDda> dda;  // empty-space skipping (linear transforms)
  // Dense block tables (nullptr or empty: the accessors serve).
  std::unique_ptr<FloatTable> densityTable, geometryTable, attrTable[kNumAttr];
  std::unique_ptr<FloatTable> viewTable[field::kNumRayClasses];
  std::unique_ptr<BlockTable<openvdb::Vec3STree>> colorTable;

  // Optical depth per Delta from a sampled density (or distance, for level sets).
  float tauOf(float v) const {
    if (levelSet) return v < 0.f ? INFINITY : 0.f;
    if (!(v > 0.f)) return 0.f;
    return v * float(ours ? delta : extinction);
  }
  // Whether a voxel can make a sample visible: any non-zero opacity (the same as
  // opacityOf(v) > 0, without its exp), and for level sets the whole band.
  bool visible(float v) const { return levelSet || tauOf(v) > 0.f; }
  // Opacity from a sampled density (or distance, for level sets).
  float opacityOf(float v) const {
    if (levelSet) return v < 0.f ? 1.f : 0.f;
    if (!(v > 0.f)) return 0.f;
    return -std::expm1(-v * float(ours ? delta : extinction));
  }
};

namespace {

using FloatSampler =
    openvdb::tools::GridSampler<openvdb::FloatGrid::ConstAccessor, openvdb::tools::BoxSampler>;
using VecSampler =
    openvdb::tools::GridSampler<openvdb::Vec3SGrid::ConstAccessor, openvdb::tools::BoxSampler>;

struct FloatChannel {
  using LeafT = openvdb::FloatTree::LeafNodeType;
  openvdb::FloatGrid::ConstAccessor acc;
  FloatSampler s;
  const openvdb::math::Transform& xf;
  openvdb::Vec3d origin;  // positions are relative to it (local frame)
  bool linear;
  const FloatTable* table;  // nullptr: the block cache and the accessor only
  double w2i[4][3];  // local -> index for linear transforms (row-vector convention)
  bool diagonal = false;  // w2i scales each axis on its own (the usual voxel transforms)
  FloatChannel(const openvdb::FloatGrid& g, const dvec3& o, const FloatTable* t)
      : acc(g.getConstAccessor()), s(acc, g.transform()), xf(g.transform()),
        origin(o.x, o.y, o.z), linear(g.transform().isLinear()),
        table(t && !t->empty() ? t : nullptr) {
    if (linear) {
      openvdb::Mat4d inv = xf.baseMap()->getAffineMap()->getMat4().inverse();
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 3; ++c) w2i[r][c] = inv(r, c);
      // fold the origin into the translation, in double
      for (int c = 0; c < 3; ++c)
        w2i[3][c] += origin.x() * w2i[0][c] + origin.y() * w2i[1][c] + origin.z() * w2i[2][c];
      diagonal = w2i[1][0] == 0 && w2i[2][0] == 0 && w2i[0][1] == 0 && w2i[2][1] == 0 &&
                 w2i[0][2] == 0 && w2i[1][2] == 0;
    }
  }
  // The leaves (or, where there is none, the constant tile or background value of the
  // 8^3 block) of the last blocks sampled: one per parity of the block coordinates, so
  // the up to 8 blocks a trilinear stencil straddles never evict each other and the
  // accessor is asked once per block, not once per voxel.
  struct Block {
    openvdb::Coord origin{openvdb::Coord::max()};
    const float* buf = nullptr;  // nullptr: constant `value`
    float value = 0.f;
  };
  mutable Block blocks_[8];
  __attribute__((always_inline)) const Block& block(const openvdb::Coord& c) const {
    const openvdb::Coord o(c.x() & ~7, c.y() & ~7, c.z() & ~7);
    Block& b = blocks_[((o.x() >> 3) & 1) | (((o.y() >> 3) & 1) << 1) | (((o.z() >> 3) & 1) << 2)];
    if (b.origin != o) {
      b.origin = o;
      const LeafT* leaf = acc.probeConstLeaf(o);
      b.buf = leaf ? leaf->buffer().data() : nullptr;
      b.value = leaf ? 0.f : acc.getValue(o);
    }
    return b;
  }
  float voxel(const openvdb::Coord& c) const {
    if (table)
      if (const float* t = table->block(c.x() >> 3, c.y() >> 3, c.z() >> 3))
        return t[((c.x() & 7) << 6) | ((c.y() & 7) << 3) | (c.z() & 7)];
    const Block& b = block(c);
    return b.buf ? b.buf[((c.x() & 7) << 6) | ((c.y() & 7) << 3) | (c.z() & 7)] : b.value;
  }
  openvdb::Vec3d world(float x, float y, float z) const {
    return openvdb::Vec3d(origin.x() + x, origin.y() + y, origin.z() + z);
  }
  // Trilinear sample at a world position: the same values as OpenVDB's BoxSampler
  // (which interpolates the raw values of the 8 voxels), read straight from the leaf
  // buffers through the block cache.
  __attribute__((always_inline)) float at(float x, float y, float z) const {
    if (!linear) return atNonLinear(x, y, z);
    double ix, iy, iz;
    if (diagonal) {  // (the same values: the other terms are exact zeros)
      ix = x * w2i[0][0] + w2i[3][0];
      iy = y * w2i[1][1] + w2i[3][1];
      iz = z * w2i[2][2] + w2i[3][2];
    } else {
      ix = x * w2i[0][0] + y * w2i[1][0] + z * w2i[2][0] + w2i[3][0];
      iy = x * w2i[0][1] + y * w2i[1][1] + z * w2i[2][1] + w2i[3][1];
      iz = x * w2i[0][2] + y * w2i[1][2] + z * w2i[2][2] + w2i[3][2];
    }
    const int cx = floorInt(ix), cy = floorInt(iy), cz = floorInt(iz);
    const float u = float(ix - cx), v = float(iy - cy), t = float(iz - cz);
    const int ox = cx & 7, oy = cy & 7, oz = cz & 7;
    if (table) {  // the dense table: one load per block
      float d[8];  // d[(i<<2)|(j<<1)|k] = value at c + (i, j, k)
      const float* P[8];
      if (table->stencil(cx >> 3, cy >> 3, cz >> 3, ox == 7, oy == 7, oz == 7, P)) {
        const int x0 = ox << 6, x1 = ((ox + 1) & 7) << 6, y0 = oy << 3, y1 = ((oy + 1) & 7) << 3,
                  z0 = oz, z1 = (oz + 1) & 7;
        d[0] = P[0][x0 | y0 | z0];
        d[1] = P[1][x0 | y0 | z1];
        d[2] = P[2][x0 | y1 | z0];
        d[3] = P[3][x0 | y1 | z1];
        d[4] = P[4][x1 | y0 | z0];
        d[5] = P[5][x1 | y0 | z1];
        d[6] = P[6][x1 | y1 | z0];
        d[7] = P[7][x1 | y1 | z1];
        return lerp8(d, u, v, t);
      }
    }
    return atCached(openvdb::Coord(cx, cy, cz), u, v, t);
  }
  __attribute__((noinline)) float atNonLinear(float x, float y, float z) const {
    return s.wsSample(world(x, y, z));
  }
  // floor for the index range of a grid (|v| < 2^31): the same value as std::floor.
  static __attribute__((always_inline)) int floorInt(double v) {
    const int i = static_cast<int>(v);
    return i - (v < double(i));
  }
  // Outside the table (or without one): the block cache.
  __attribute__((noinline)) float atCached(const openvdb::Coord& c, float u, float v, float t) const {
    float d[8];  // d[(i<<2)|(j<<1)|k] = value at c + (i, j, k)
    const int ox = c.x() & 7, oy = c.y() & 7, oz = c.z() & 7;
    if (ox < 7 && oy < 7 && oz < 7) {
      const Block& bl = block(c);
      if (bl.buf) {
        const float* b = bl.buf;
        const int o = (ox << 6) | (oy << 3) | oz;
        d[0] = b[o];      d[1] = b[o + 1];      d[2] = b[o + 8];      d[3] = b[o + 9];
        d[4] = b[o + 64]; d[5] = b[o + 65];     d[6] = b[o + 72];     d[7] = b[o + 73];
      } else {
        return bl.value;  // inside a tile: constant
      }
    } else {
      // The stencil straddles blocks: look each block up once (up to 8).
      const int cx = ox == 7, cy = oy == 7, cz = oz == 7;
      const Block* B[8];
      for (int q = 0; q < 8; ++q) {
        const int i = (q >> 2) & cx, j = ((q >> 1) & 1) & cy, k = q & 1 & cz;
        const int key = (i << 2) | (j << 1) | k;
        B[q] = key == q || q == 0 ? &block(c.offsetBy(i * (8 - ox), j * (8 - oy), k * (8 - oz)))
                                  : B[key];
      }
      for (int q = 0; q < 8; ++q) {
        const Block& bl = *B[q];
        const int vx = (ox + (q >> 2)) & 7, vy = (oy + ((q >> 1) & 1)) & 7, vz = (oz + (q & 1)) & 7;
        d[q] = bl.buf ? bl.buf[(vx << 6) | (vy << 3) | vz] : bl.value;
      }
    }
    return lerp8(d, u, v, t);
  }
  static __attribute__((always_inline)) float lerp8(const float* d, float u, float v, float t) {
    float a00 = d[0] + (d[1] - d[0]) * t, a01 = d[2] + (d[3] - d[2]) * t;
    float a10 = d[4] + (d[5] - d[4]) * t, a11 = d[6] + (d[7] - d[6]) * t;
    float b0 = a00 + (a01 - a00) * v, b1 = a10 + (a11 - a10) * v;
    return b0 + (b1 - b0) * u;
  }
  // Normalised weights trilinear(q) * max(value(q), 0) of the 8 voxels around p
  // (x fastest in q = (i << 2) | (j << 1) | k), and the cell's first voxel. False where
  // every weight is 0. All grids of our files share this grid's transform.
  bool weights(float x, float y, float z, openvdb::Coord& c, float w[8]) const {
    openvdb::Vec3d ip = xf.worldToIndex(world(x, y, z));
    openvdb::Vec3d f(std::floor(ip.x()), std::floor(ip.y()), std::floor(ip.z()));
    c = openvdb::Coord(static_cast<int>(f.x()), static_cast<int>(f.y()), static_cast<int>(f.z()));
    double u = ip.x() - f.x(), v = ip.y() - f.y(), t = ip.z() - f.z();
    float total = 0.f;
    for (int q = 0; q < 8; ++q) {
      int i = q >> 2, j = (q >> 1) & 1, k = q & 1;
      double tri = (i ? u : 1 - u) * (j ? v : 1 - v) * (k ? t : 1 - t);
      float d = voxel(c.offsetBy(i, j, k));
      w[q] = d > 0.f ? float(tri) * d : 0.f;
      total += w[q];
    }
    if (!(total > 0.f)) return false;
    for (int q = 0; q < 8; ++q) w[q] /= total;
    return true;
  }
  // Gradient of the trilinear interpolant in the cell that contains p, in world
  // space. It reads the same 8 voxels as the value (so the one-voxel apron voxelize
  // writes suffices, where central differences a voxel apart would read past it).
  openvdb::Vec3d gradient(float x, float y, float z) const {
    openvdb::Vec3d w = world(x, y, z), ip = xf.worldToIndex(w);
    openvdb::Coord c(int(std::floor(ip.x())), int(std::floor(ip.y())), int(std::floor(ip.z())));
    double u = ip.x() - c.x(), v = ip.y() - c.y(), t = ip.z() - c.z();
    double f[2][2][2];
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) f[i][j][k] = voxel(c.offsetBy(i, j, k));
    auto lerp = [](double a, double b, double s) { return a + (b - a) * s; };
    double gx = lerp(lerp(f[1][0][0] - f[0][0][0], f[1][1][0] - f[0][1][0], v),
                     lerp(f[1][0][1] - f[0][0][1], f[1][1][1] - f[0][1][1], v), t);
    double gy = lerp(lerp(f[0][1][0] - f[0][0][0], f[1][1][0] - f[1][0][0], u),
                     lerp(f[0][1][1] - f[0][0][1], f[1][1][1] - f[1][0][1], u), t);
    double gz = lerp(lerp(f[0][0][1] - f[0][0][0], f[1][0][1] - f[1][0][0], u),
                     lerp(f[0][1][1] - f[0][1][0], f[1][1][1] - f[1][1][0], u), v);
    // index-space gradient to world space: the inverse-transpose Jacobian
    return xf.baseMap()->applyIJT(openvdb::Vec3d(gx, gy, gz), w);
  }
};

class GridSampler : public FieldSampler {
 public:
  GridSampler(const GridSource::Impl& m, RayClass cls)
      : m_(m), density_(*m.density, m.origin, m.densityTable.get()) {
    if (m.views[int(cls)])
      view_ = std::make_unique<FloatChannel>(*m.views[int(cls)], m.origin,
                                             m.viewTable[int(cls)].get());
    if (m.color) color_ = std::make_unique<VecSampler>(colorAcc(), m.color->transform());
    if (m.colorTable && !m.colorTable->empty()) colorTable_ = m.colorTable.get();
    for (int i = 0; i < kNumAttr; ++i)
      if (m.attr[i])
        attr_[i] = std::make_unique<FloatChannel>(*m.attr[i], m.origin, m.attrTable[i].get());
    if (m.geometry)
      geometry_ = std::make_unique<FloatChannel>(*m.geometry, m.origin, m.geometryTable.get());
    if (m.fallback) fallback_ = m.fallback->makeSampler();
  }

  void opacity(const float* x, const float* y, const float* z, float* out, size_t n) override {
    const FloatChannel& d = view_ ? *view_ : density_;
    for (size_t i = 0; i < n; ++i) out[i] = m_.opacityOf(d.at(x[i], y[i], z[i]));
  }
  void opticalDepth(const float* x, const float* y, const float* z, float* out,
                    size_t n) override {
    const FloatChannel& d = view_ ? *view_ : density_;
    if (m_.levelSet) {
      for (size_t i = 0; i < n; ++i) out[i] = m_.tauOf(d.at(x[i], y[i], z[i]));
      return;
    }
    // Fog: tauOf without its per-sample branches (the same values).
    const float k = float(m_.ours ? m_.delta : m_.extinction);
    for (size_t i = 0; i < n; ++i) {
      const float v = d.at(x[i], y[i], z[i]);
      out[i] = v > 0.f ? v * k : 0.f;
    }
  }

  void scalar(const float* x, const float* y, const float* z, float* out, size_t n) override {
    for (size_t i = 0; i < n; ++i) out[i] = geometryValue(x[i], y[i], z[i]);
  }

  void shading(const float* x, const float* y, const float* z, size_t n,
               ShadingBlock& o) override {
    if (fallback_) {
      fallback_->shading(x, y, z, n, o);
    } else {
      const bool thirdPartyFog = !m_.ours && !m_.levelSet;
      for (size_t i = 0; i < n; ++i) {
        o.r[i] = o.g[i] = o.b[i] = thirdPartyFog ? m_.albedo : 1.f;
        // Third-party fog: isotropic single scattering (no ambient, no normal).
        o.ka[i] = thirdPartyFog ? 0.f : 0.2f;
        o.kd[i] = thirdPartyFog ? 1.f : 0.8f;
        o.ks[i] = thirdPartyFog ? 0.f : 0.2f;
        o.shin[i] = 20.f;
        o.refl[i] = 0.f;
        o.refr[i] = 0.f;
        o.ior[i] = 1.f;
      }
    }
    // Attributes are interpolated with weights trilinear x density of each of the 8
    // voxels: the apron voxels voxelize writes around an object (density 0) hold
    // whatever the scene's field is there — another object's colour, a CVG tie — and
    // plain trilinear interpolation would bleed it into the object's surface.
    float* dst[kNumAttr] = {o.ka, o.kd, o.ks, o.shin, o.refl, o.refr, o.ior, o.recv};
    bool anyAttr = bool(color_);
    for (int a = 0; a < kNumAttr; ++a) anyAttr |= bool(attr_[a]);
    for (size_t i = 0; anyAttr && i < n; ++i) {
      openvdb::Coord c0;
      float w[8];
      if (!density_.weights(x[i], y[i], z[i], c0, w)) {  // no density: plain trilinear
        if (color_) {
          openvdb::Vec3s c = color_->wsSample(density_.world(x[i], y[i], z[i]));
          o.r[i] = c[0];
          o.g[i] = c[1];
          o.b[i] = c[2];
        }
        for (int a = 0; a < kNumAttr; ++a)
          if (attr_[a]) dst[a][i] = attr_[a]->at(x[i], y[i], z[i]);
        continue;
      }
      if (color_) {
        openvdb::Vec3s sum(0.f);
        for (int q = 0; q < 8; ++q)
          if (w[q] > 0.f) sum += colorVoxel(c0.offsetBy(q >> 2, (q >> 1) & 1, q & 1)) * w[q];
        o.r[i] = sum[0];
        o.g[i] = sum[1];
        o.b[i] = sum[2];
      }
      for (int a = 0; a < kNumAttr; ++a) {
        if (!attr_[a]) continue;
        float sum = 0.f;
        for (int q = 0; q < 8; ++q)
          if (w[q] > 0.f) sum += attr_[a]->voxel(c0.offsetBy(q >> 2, (q >> 1) & 1, q & 1)) * w[q];
        dst[a][i] = sum;
      }
    }
    // Normals: the gradient of the trilinear interpolant of the geometry grid (the
    // density when there is none; for our files that is a monotone map of opacity, so
    // the direction is the opacity gradient's).
    const bool gradientFromGrid =
        geometry_ || (!m_.fallbackGeometry && (m_.ours || m_.levelSet));
    for (size_t i = 0; i < n; ++i) {
      if (!gradientFromGrid) {
        if (!fallback_) o.gx[i] = o.gy[i] = o.gz[i] = 0.f;
        continue;
      }
      openvdb::Vec3d g = geometry_ ? geometry_->gradient(x[i], y[i], z[i])
                                   : density_.gradient(x[i], y[i], z[i]);
      if (!geometry_ && m_.levelSet) g = -g;  // geometry = -distance: inside is higher
      o.gx[i] = float(g.x());
      o.gy[i] = float(g.y());
      o.gz[i] = float(g.z());
    }
  }

  double maxOpacity(const Aabb&) override { return 1.0; }  // fillOccupancy serves

 private:
  openvdb::Vec3s colorVoxel(const openvdb::Coord& c) const {
    if (colorTable_)
      if (const openvdb::Vec3s* t = colorTable_->block(c.x() >> 3, c.y() >> 3, c.z() >> 3))
        return t[((c.x() & 7) << 6) | ((c.y() & 7) << 3) | (c.z() & 7)];
    return colorAcc_->getValue(c);
  }
  openvdb::Vec3SGrid::ConstAccessor& colorAcc() {
    colorAcc_ = std::make_unique<openvdb::Vec3SGrid::ConstAccessor>(m_.color->getConstAccessor());
    return *colorAcc_;
  }
  float geometryValue(float x, float y, float z) const {
    if (geometry_) return geometry_->at(x, y, z);
    float v = density_.at(x, y, z);
    return m_.levelSet ? -v : m_.opacityOf(v);
  }

  const GridSource::Impl& m_;
  FloatChannel density_;               // what any class of rays sees; attribute weights
  std::unique_ptr<FloatChannel> view_;  // this sampler's class, when the file has views
  std::unique_ptr<openvdb::Vec3SGrid::ConstAccessor> colorAcc_;
  std::unique_ptr<VecSampler> color_;
  const BlockTable<openvdb::Vec3STree>* colorTable_ = nullptr;
  std::unique_ptr<FloatChannel> attr_[kNumAttr];
  std::unique_ptr<FloatChannel> geometry_;
  std::unique_ptr<FieldSampler> fallback_;
};

}  // namespace

VdbContents readVdbFile(const std::string& path) {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
  checkVdbFile(path);
  VdbContents c;
  try {
    openvdb::io::File file(path);
    file.open();  // delay-loaded: checkFinite loads the leaves in parallel
    c.grids = file.getGrids();
    c.metadata = file.getMetadata();
    file.close();
  } catch (const std::exception& e) {
    std::string what = e.what();
    if (what.size() > 300) what = what.substr(0, 300) + "...";
    throw std::runtime_error("'" + path + "': cannot read OpenVDB file (" + what + ")");
  }
  if (!c.grids) c.grids = std::make_shared<openvdb::GridPtrVec>();
  return c;
}

GridSource::GridSource(const std::string& path, const GridSourceOptions& opt)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.path = path;
  m.fallback = opt.fallback;
  m.fallbackGeometry = opt.fallback && opt.fallbackSetsGeometry;
  VdbContents contents = readVdbFile(path);
  openvdb::GridPtrVecPtr grids = contents.grids;
  openvdb::MetaMap::Ptr fileMeta = contents.metadata;
  if (!grids || grids->empty()) throw std::runtime_error("'" + path + "': the file holds no grids");
  for (const auto& g : *grids) {
    GridInfo gi;
    gi.name = g->getName();
    gi.type = g->valueType();
    gi.gridClass = openvdb::GridBase::gridClassToString(g->getGridClass());
    // activeVoxels: counted below, concurrently with the tables
    openvdb::Vec3d vs = g->transform().voxelSize();
    for (int k = 0; k < 3; ++k) gi.voxelSize[k] = vs[k];
    gi.cubic = g->transform().hasUniformScale();
    m.infos.push_back(gi);
  }
  // Choose the density grid.
  openvdb::GridBase::Ptr chosen;
  if (!opt.gridName.empty()) {
    for (const auto& g : *grids)
      if (g->getName() == opt.gridName) {
        chosen = g;
        break;
      }
    if (!chosen)
      throw std::runtime_error("'" + path + "': no grid named '" + opt.gridName +
                               "'; the file has " + gridList(*grids));
  } else {
    for (const auto& g : *grids)
      if (g->getName() == "density" && g->isType<openvdb::FloatGrid>()) {
        chosen = g;
        break;
      }
    if (!chosen)
      for (const auto& g : *grids)
        if (g->isType<openvdb::FloatGrid>()) {
          chosen = g;
          break;
        }
    if (!chosen) {
      bool allPoints = std::all_of(grids->begin(), grids->end(),
                                   [](const openvdb::GridBase::Ptr& g) { return isPoints(*g); });
      throw std::runtime_error("'" + path + "': " +
                               (allPoints ? std::string("holds only points grids, no volume to render")
                                          : "no float grid to render; the file has " + gridList(*grids)));
    }
  }
  if (isPoints(*chosen))
    throw std::runtime_error("'" + path + "': grid '" + chosen->getName() +
                             "' is a points grid, not a volume");
  if (!chosen->isType<openvdb::FloatGrid>())
    throw std::runtime_error("'" + path + "': grid '" + chosen->getName() + "' holds " +
                             chosen->valueType() + " values; a density must be a float grid");
  m.density = openvdb::gridPtrCast<openvdb::FloatGrid>(chosen);
  m.levelSet = m.density->getGridClass() == openvdb::GRID_LEVEL_SET;
  checkFinite(*m.density, path);
  openvdb::Vec3d vs = m.density->transform().voxelSize();
  m.voxel = std::min(vs[0], std::min(vs[1], vs[2]));
  // Our own files carry Delta.
  auto deltaMeta = m.density->getMetadata<openvdb::DoubleMetadata>("fieldvol_sampling_distance");
  if (!deltaMeta && fileMeta) deltaMeta = fileMeta->getMetadata<openvdb::DoubleMetadata>("fieldvol_sampling_distance");
  if (deltaMeta && deltaMeta->value() > 0 && !m.levelSet) {
    m.ours = true;
    m.delta = deltaMeta->value();
    for (const auto& g : *grids) {
      if (g->getName() == "color" && g->isType<openvdb::Vec3SGrid>())
        m.color = openvdb::gridPtrCast<openvdb::Vec3SGrid>(g);
      if (g->getName() == "geometry" && g->isType<openvdb::FloatGrid>())
        m.geometry = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
      for (int a = 0; a < kNumAttr; ++a)
        if (g->getName() == kAttrNames[a] && g->isType<openvdb::FloatGrid>())
          m.attr[a] = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
      for (int c = 0; c < field::kNumRayClasses; ++c)
        if (g->getName() == kViewNames[c] && g->isType<openvdb::FloatGrid>())
          m.views[c] = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
    }
    for (const auto& v : m.views)
      if (v) checkFinite(*v, path);
    // Attribute grids feed the image too: the same refusal as for the density.
    if (m.color) checkFinite(*m.color, path);
    if (m.geometry) checkFinite(*m.geometry, path);
    for (const auto& a : m.attr)
      if (a) checkFinite(*a, path);
  } else {
    m.delta = m.voxel;
    m.extinction = std::max(0.0, opt.absorb + opt.scatter);
    m.albedo = m.extinction > 0 ? float(opt.scatter / m.extinction) : 0.f;
  }
  // World bounds of the active voxels, plus one voxel for trilinear support.
  openvdb::CoordBBox bb = m.density->evalActiveVoxelBoundingBox();
  if (!bb.empty()) {
    const openvdb::math::Transform& xf = m.density->transform();
    for (int c = 0; c < 8; ++c) {
      openvdb::Vec3d ip((c & 1) ? bb.max().x() + 1.5 : bb.min().x() - 1.5,
                        (c & 2) ? bb.max().y() + 1.5 : bb.min().y() - 1.5,
                        (c & 4) ? bb.max().z() + 1.5 : bb.min().z() - 1.5);
      openvdb::Vec3d w = xf.indexToWorld(ip);
      m.box.extend({w.x(), w.y(), w.z()});
    }
  }
  // Dense block tables for the samplers (after checkFinite: the leaves are loaded) and
  // the empty-space skipping (the space where a sample may read a visible voxel: any
  // non-zero opacity; for level sets the whole band; or a visible tile), built
  // concurrently.
  tbb::task_group build;
  build.run([&m] { m.densityTable = std::make_unique<FloatTable>(m.density->tree()); });
  if (m.geometry) build.run([&m] { m.geometryTable = std::make_unique<FloatTable>(m.geometry->tree()); });
  for (int a = 0; a < kNumAttr; ++a)
    if (m.attr[a]) build.run([&m, a] { m.attrTable[a] = std::make_unique<FloatTable>(m.attr[a]->tree()); });
  for (int v = 0; v < field::kNumRayClasses; ++v)
    if (m.views[v]) build.run([&m, v] { m.viewTable[v] = std::make_unique<FloatTable>(m.views[v]->tree()); });
  if (m.color)
    build.run([&m] { m.colorTable = std::make_unique<BlockTable<openvdb::Vec3STree>>(m.color->tree()); });
  if (m.density->transform().isLinear())
    build.run([&m] {
      m.dda = std::make_unique<TreeDda>(*m.density, [&m](float v) { return m.visible(v); });
    });
  build.run([&m, grids] {
    for (size_t i = 0; i < grids->size(); ++i) m.infos[i].activeVoxels = (*grids)[i]->activeVoxelCount();
  });
  build.wait();
  // One local frame with the fallback (their samples are taken at the same points).
  m.origin = m.fallback ? m.fallback->origin() : localFrameOrigin(m.box);
}

GridSource::~GridSource() = default;

std::unique_ptr<FieldSampler> GridSource::makeSampler() const {
  return std::make_unique<GridSampler>(*impl_, RayClass::Primary);
}
std::unique_ptr<FieldSampler> GridSource::makeSampler(RayClass c) const {
  return std::make_unique<GridSampler>(*impl_, c);
}
bool GridSource::hasViews() const {
  for (const auto& v : impl_->views)
    if (v) return true;
  return false;
}
Aabb GridSource::bounds() const { return impl_->box; }
dvec3 GridSource::origin() const { return impl_->origin; }
RayTreeLimits GridSource::rayTree() const {
  return impl_->fallback ? impl_->fallback->rayTree() : RayTreeLimits();
}
double GridSource::samplingDistance() const { return impl_->delta; }
double GridSource::defaultStep() const { return impl_->voxel; }
double GridSource::minCellSize() const { return impl_->voxel * 8; }
std::unique_ptr<SpanWalker> GridSource::makeSpanWalker() const {
  return impl_->dda ? impl_->dda->makeWalker() : nullptr;
}
double GridSource::occupiedFraction() const {
  return impl_->dda ? impl_->dda->occupiedFraction() : 1.0;
}
bool GridSource::isLevelSet() const { return impl_->levelSet; }
bool GridSource::writtenByFieldvol() const { return impl_->ours; }
double GridSource::voxelSize() const { return impl_->voxel; }
const std::vector<GridInfo>& GridSource::grids() const { return impl_->infos; }

bool GridSource::fillOccupancy(const dvec3& origin, const dvec3& cell, const int* n,
                               unsigned char* occ) const {
  const Impl& m = *impl_;
  const openvdb::math::Transform& xf = m.density->transform();
  auto mark = [&](const openvdb::CoordBBox& ib) {
    // World box of the index box, dilated by one voxel (trilinear support).
    Aabb w;
    for (int c = 0; c < 8; ++c) {
      openvdb::Vec3d ip((c & 1) ? ib.max().x() + 1.5 : ib.min().x() - 1.5,
                        (c & 2) ? ib.max().y() + 1.5 : ib.min().y() - 1.5,
                        (c & 4) ? ib.max().z() + 1.5 : ib.min().z() - 1.5);
      openvdb::Vec3d p = xf.indexToWorld(ip);
      w.extend({p.x(), p.y(), p.z()});
    }
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max(0, int(std::floor((w.lo[a] - origin[a]) / cell[a])));
      hi[a] = std::min(n[a] - 1, int(std::floor((w.hi[a] - origin[a]) / cell[a])));
    }
    for (int k = lo[2]; k <= hi[2]; ++k)
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (int i = lo[0]; i <= hi[0]; ++i) occ[(size_t(k) * n[1] + j) * n[0] + i] = 1;
  };
  // Leaves with a visible voxel (any non-zero opacity; for level sets the band).
  for (auto it = m.density->tree().cbeginLeaf(); it; ++it) {
    bool any = false;
    for (auto v = it->cbeginValueOn(); v && !any; ++v) any = m.visible(*v);
    if (any) mark(it->getNodeBoundingBox());
  }
  // Active tiles above the leaf level (the iterator stops above the leaves).
  auto it = m.density->tree().cbeginValueOn();
  it.setMaxDepth(openvdb::FloatTree::ValueOnCIter::LEAF_DEPTH - 1);
  for (; it; ++it) {
    if (!m.visible(*it)) continue;
    openvdb::CoordBBox bb;
    it.getBoundingBox(bb);
    mark(bb);
  }
  return true;
}

std::string GridSource::describe() const {
  std::ostringstream s;
  s << "grid '" << impl_->density->getName() << "' of " << impl_->path;
  return s.str();
}

}  // namespace render
