#include "field/vdb_dataset.h"

#include "field/reconstruction.h"
#include "fileio/grid_select.h"
#include "fileio/grid_contract.h"
#include "fileio/scene_axes.h"
#include "fileio/vdb_checks.h"
#include "fileio/vdb_read.h"

#include <openvdb/openvdb.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>
#include <unordered_map>

namespace field {

namespace {

using openvdb::Coord;

uint64_t packKey(int x, int y, int z) {
  return (uint64_t(uint32_t(x) & 0x1fffff) << 42) | (uint64_t(uint32_t(y) & 0x1fffff) << 21) |
         uint64_t(uint32_t(z) & 0x1fffff);
}

struct MinMax {
  float mn = INFINITY, mx = -INFINITY;
  uint32_t count = 0;  // leaves inside (for the coarse blocks)
  void add(float v) {
    mn = std::min(mn, v);
    mx = std::max(mx, v);
  }
  void add(const MinMax& o) {
    mn = std::min(mn, o.mn);
    mx = std::max(mx, o.mx);
  }
};

// Boxes whose stencil holds at most this many voxels (6^3) get their range from the
// voxels themselves (trilinear: from the interpolant's values at the box's corners).
constexpr int kExactRangeVoxels = 216;

// Per-leaf and per-128^3-block min/max of one scalar channel of a tree, plus the tiles
// whose value differs from the background.
struct RangeTable {
  static constexpr int kLeafShift = 3, kBlockShift = 7;
  static constexpr uint32_t kLeavesPerBlock = 1u << (3 * (kBlockShift - kLeafShift));
  std::unordered_map<uint64_t, MinMax> leaves, blocks;
  struct Tile {
    openvdb::CoordBBox box;
    float value;
  };
  std::vector<Tile> tiles;
  MinMax all;
  float background = 0;

  void addLeaf(const Coord& origin, const MinMax& m) {
    leaves[packKey(origin.x() >> kLeafShift, origin.y() >> kLeafShift, origin.z() >> kLeafShift)] = m;
    MinMax& b = blocks[packKey(origin.x() >> kBlockShift, origin.y() >> kBlockShift, origin.z() >> kBlockShift)];
    b.add(m);
    ++b.count;
    all.add(m);
  }

  // Range over the inclusive index box.
  void query(const Coord& lo, const Coord& hi, float& mn, float& mx) const {
    MinMax r;
    bool uncovered = false;
    int shift = kLeafShift;
    // Counts in double: a box over the whole clamped index range (+-2^30) holds 2^84 leaves.
    double n = 1;
    for (int k = 0; k < 3; ++k) n *= double((hi[k] >> kLeafShift) - (lo[k] >> kLeafShift) + 1);
    if (n > 4096) shift = kBlockShift;
    double nb = 1;
    for (int k = 0; k < 3; ++k) nb *= double((hi[k] >> kBlockShift) - (lo[k] >> kBlockShift) + 1);
    if (shift == kBlockShift && nb > 4096) {
      r = all;
      uncovered = true;
    } else {
      const auto& table = shift == kLeafShift ? leaves : blocks;
      for (int x = lo.x() >> shift; x <= hi.x() >> shift; ++x)
        for (int y = lo.y() >> shift; y <= hi.y() >> shift; ++y)
          for (int z = lo.z() >> shift; z <= hi.z() >> shift; ++z) {
            auto it = table.find(packKey(x, y, z));
            if (it == table.end()) {
              uncovered = true;
              continue;
            }
            r.add(it->second);
            if (shift == kBlockShift && it->second.count < kLeavesPerBlock) uncovered = true;
          }
    }
    const openvdb::CoordBBox q(lo, hi);
    for (const Tile& t : tiles)
      if (t.box.hasOverlap(q)) {
        r.add(t.value);
        uncovered = true;  // a tile need not cover the whole box
      }
    if (uncovered) r.add(background);
    mn = r.mn;
    mx = r.mx;
  }
};

template <class GridT> float channel(const typename GridT::ValueType& v, int c);
template <> float channel<openvdb::FloatGrid>(const float& v, int) { return v; }
template <> float channel<openvdb::Vec3SGrid>(const openvdb::Vec3s& v, int c) { return v[c]; }

template <class GridT>
class VdbDataset final : public Dataset {
 public:
  VdbDataset(typename GridT::ConstPtr grid, int component, Interpolation interp,
             const std::string& label)
      : grid_(std::move(grid)), c_(component), interp_(interp), label_(label) {
    const auto& xf = grid_->transform();
    const openvdb::math::Mat4d m = xf.baseMap()->getAffineMap()->getMat4();
    // index -> world: p = i * M (row vectors); store world -> index.
    const openvdb::math::Mat4d inv = m.inverse();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        w2i_[r][c] = inv(c, r);
        i2w_[r][c] = m(c, r);
      }
    for (int r = 0; r < 3; ++r) {
      w2iT_[r] = inv(3, r);
      i2wT_[r] = m(3, r);
    }
    const auto& tree = grid_->tree();
    table_.background = channel<GridT>(tree.background(), c_);
    for (auto leaf = tree.cbeginLeaf(); leaf; ++leaf) {
      MinMax mm;
      const auto* buf = leaf->buffer().data();
      for (openvdb::Index i = 0; i < GridT::TreeType::LeafNodeType::SIZE; ++i) {
        float v = channel<GridT>(buf[i], c_);
        if (!std::isfinite(v)) {
          Coord at = leaf->offsetToGlobalCoord(i);
          std::ostringstream m;
          m << label_ << ": non-finite value " << v << " at voxel (" << at.x() << ", " << at.y()
            << ", " << at.z() << ")";
          throw VolumeFileError(m.str());
        }
        mm.add(v);
      }
      table_.addLeaf(leaf->origin(), mm);
    }
    // Tiles: leaf-sized and block-sized tiles join the tables as if they were leaves (so
    // a region inside a constant tile bounds to exactly its value); larger ones are kept
    // in a list. Background tiles are left out (a table miss means background).
    auto it = tree.cbeginValueAll();
    it.setMaxDepth(GridT::TreeType::ValueAllCIter::LEAF_DEPTH - 1);  // tiles only
    for (; it; ++it) {
      float v = channel<GridT>(*it, c_);
      if (!std::isfinite(v)) throw VolumeFileError(label_ + ": non-finite tile value");
      if (v == table_.background) continue;
      openvdb::CoordBBox b;
      it.getBoundingBox(b);
      MinMax mm;
      mm.add(v);
      const int edge = b.dim().x();
      if (edge <= (1 << RangeTable::kBlockShift)) {
        for (int x = b.min().x(); x <= b.max().x(); x += 8)
          for (int y = b.min().y(); y <= b.max().y(); y += 8)
            for (int z = b.min().z(); z <= b.max().z(); z += 8) table_.addLeaf(Coord(x, y, z), mm);
      } else {
        table_.tiles.push_back({b, v});
        table_.all.add(v);
      }
    }
    openvdb::CoordBBox ab = grid_->evalActiveVoxelBoundingBox();
    activeLo_ = ab.min();
    activeHi_ = ab.max();
    empty_ = ab.empty();
    for (int k = 0; k < 3; ++k) voxel_ = std::min(voxel_, xf.voxelSize()[k]);
  }

  std::string describe() const override {
    std::ostringstream s;
    s << label_ << " (" << interpolationName(interp_) << ")";
    return s.str();
  }

  void sample(const float* x, const float* y, const float* z, float* out, size_t n) const override {
    auto acc = grid_->getConstUnsafeAccessor();  // unregistered: no lock per call
    auto fetch = [&](long i, long j, long k) {
      return double(channel<GridT>(acc.getValue(Coord(int(i), int(j), int(k))), c_));
    };
    for (size_t p = 0; p < n; ++p) {
      double idx[3];
      if (!toIndex(x[p], y[p], z[p], idx)) {
        out[p] = table_.background;
        continue;
      }
      out[p] = static_cast<float>(reconstruct(interp_, idx, fetch));
    }
  }

  double sample(double x, double y, double z, double* grad) const override {
    if (grad) grad[0] = grad[1] = grad[2] = 0;
    double idx[3];
    if (!toIndex(x, y, z, idx)) return table_.background;
    auto acc = grid_->getConstUnsafeAccessor();  // unregistered: no lock per call
    auto fetch = [&](long i, long j, long k) {
      return double(channel<GridT>(acc.getValue(Coord(int(i), int(j), int(k))), c_));
    };
    double gi[3];
    double v = reconstruct(interp_, idx, fetch, grad ? gi : nullptr);
    if (grad)
      for (int c = 0; c < 3; ++c)
        grad[c] = w2i_[0][c] * gi[0] + w2i_[1][c] * gi[1] + w2i_[2][c] * gi[2];
    return v;
  }

  Interval range(const Interval& x, const Interval& y, const Interval& z) const override {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    bool finite = std::isfinite(x.lo) && std::isfinite(x.hi) && std::isfinite(y.lo) &&
                  std::isfinite(y.hi) && std::isfinite(z.lo) && std::isfinite(z.hi);
    if (finite)
      indexBoxOf(x, y, z, [this](double a, double b, double c, double* i) { rawIndex(a, b, c, i); },
                 lo, hi);
    float mn, mx;
    bool whole = !finite;
    Coord a, b;
    if (!whole) {
      for (int k = 0; k < 3; ++k) {
        // Outside +-2^30 the grid cannot hold data: clamp (keeps the int conversion safe).
        double l = std::max(lo[k], -1e9), h = std::min(hi[k], 1e9);
        if (l > h) return Interval(table_.background);
        long il = interp_ == Interpolation::Nearest ? std::lround(l) : long(std::floor(l)) + kernelLo(interp_);
        long ih = interp_ == Interpolation::Nearest ? std::lround(h) : long(std::floor(h)) + kernelHi(interp_);
        a[k] = int(il);
        b[k] = int(ih);
      }
      // A box of a few voxels (what a ray segment's bisection asks for) gets the exact
      // range of the voxels its stencil reads; a larger one the per-leaf and per-block
      // tables (over a leaf or more, a smooth field's range is wide: fig1a's F over one
      // 8^3 leaf spans several isobands, so the renderer could prove nothing there).
      const double n = double(b[0] - a[0] + 1) * double(b[1] - a[1] + 1) * double(b[2] - a[2] + 1);
      if (n <= kExactRangeVoxels && interp_ == Interpolation::Trilinear) {
        return trilinearRange(a, b, lo, hi);
      } else if (n <= kExactRangeVoxels) {
        exactRange(a, b, mn, mx);
      } else {
        table_.query(a, b, mn, mx);
      }
    } else {
      mn = std::min(table_.all.mn, table_.background);
      mx = std::max(table_.all.mx, table_.background);
    }
    return reconstructionRange(interp_, mn, mx);
  }

  // The range of the voxels in the inclusive index box (at most kExactRangeVoxels).
  void exactRange(const Coord& a, const Coord& b, float& mn, float& mx) const {
    float v[kExactRangeVoxels];
    fetchBlock(a, b, v);
    const int n = (b[0] - a[0] + 1) * (b[1] - a[1] + 1) * (b[2] - a[2] + 1);
    MinMax r;
    for (int q = 0; q < n; ++q) r.add(v[q]);
    mn = r.mn;
    mx = r.mx;
  }

  // The exact range of the trilinear interpolant over the continuous index box [lo, hi]
  // (its stencil, the voxels a..b, at most kExactRangeVoxels): in each cell the
  // interpolant is multilinear, so over the part of the box inside the cell its extremes
  // are at that part's 8 corners. A bisected ray segment then sees the range of the
  // field along it, not of every voxel beside it. fig1a at 256^2 with its F stored at
  // 128^3 (render --field): 1.85 M opacity and 12.6 M shadow samples, 4.9 s, with the
  // voxels' range; 0.50 M and 2.25 M, 2.0 s, with this (the live F: 0.50 M and 2.35 M).
  Interval trilinearRange(const Coord& a, const Coord& b, const double lo[3], const double hi[3]) const {
    // The corners of the box's parts in all the cells are the tensor grid of, per axis,
    // the box's two ends and the voxel planes between them; the interpolant on that grid
    // is found axis by axis (x, then y, then z), one lerp per point. Against the 8
    // corners of every cell (same images), 256^2 on one thread with F at 512^3: 7.8 ->
    // 6.3 s, at 256^3 5.0 -> 4.8 s, at 128^3 3.9 -> 4.1 s (there most boxes are one cell,
    // which keeps the 8-corner rule: cellRange).
    float v[kExactRangeVoxels], w[kExactRangeVoxels];
    const int n[3] = {b[0] - a[0] + 1, b[1] - a[1] + 1, b[2] - a[2] + 1};
    fetchBlock(a, b, v);
    if (n[0] == 2 && n[1] == 2 && n[2] == 2) return cellRange(v, a, lo, hi);  // one cell
    // The grid's coordinates along each axis, relative to a (at most n[d] of them).
    double pos[3][kExactRangeVoxels];
    int m[3];
    for (int d = 0; d < 3; ++d) {
      if (n[d] == 1) {
        pos[d][0] = 0;
        m[d] = 1;
        continue;
      }
      const double first = std::clamp(lo[d] - a[d], 0.0, double(n[d] - 1));
      const double last = std::clamp(hi[d] - a[d], first, double(n[d] - 1));
      int k = 0;
      pos[d][k++] = first;
      for (int q = int(std::floor(first)) + 1; q < last; ++q) pos[d][k++] = q;
      pos[d][k++] = last;
      m[d] = k;
    }
    // Along one axis: src holds s0 x len x s2 values (len along the axis), dst gets
    // s0 x m x s2, the lerps at pos[].
    auto along = [](const float* src, float* dst, int s0, int len, int s2, const double* p, int mm) {
      for (int i0 = 0; i0 < s0; ++i0)
        for (int q = 0; q < mm; ++q) {
          const int c = len == 1 ? 0 : std::min(int(p[q]), len - 2);
          const float t = len == 1 ? 0.f : float(p[q] - c);
          const float* r0 = src + (i0 * len + c) * s2;
          const float* r1 = len == 1 ? r0 : r0 + s2;
          float* out = dst + (i0 * mm + q) * s2;
          for (int i2 = 0; i2 < s2; ++i2) out[i2] = r0[i2] + t * (r1[i2] - r0[i2]);
        }
    };
    along(v, w, 1, n[0], n[1] * n[2], pos[0], m[0]);       // x: m0 x n1 x n2 in w
    along(w, v, m[0], n[1], n[2], pos[1], m[1]);            // y: m0 x m1 x n2 in v
    along(v, w, m[0] * m[1], n[2], 1, pos[2], m[2]);        // z: m0 x m1 x m2 in w
    float mn = INFINITY, mx = -INFINITY;
    for (int q = 0, e = m[0] * m[1] * m[2]; q < e; ++q) {
      mn = std::min(mn, w[q]);
      mx = std::max(mx, w[q]);
    }
    return reconstructionRange(interp_, mn, mx);
  }

  // trilinearRange inside one cell (the 8 voxels v, x-major, from index a): the
  // interpolant at the 8 corners of the box clipped to the cell.
  Interval cellRange(const float* v, const Coord& a, const double lo[3], const double hi[3]) const {
    double f0[3], f1[3];
    for (int d = 0; d < 3; ++d) {
      f0[d] = std::clamp(lo[d] - a[d], 0.0, 1.0);
      f1[d] = std::clamp(hi[d] - a[d], f0[d], 1.0);
    }
    double mn = INFINITY, mx = -INFINITY;
    for (int q = 0; q < 8; ++q) {
      const double fx = q & 4 ? f1[0] : f0[0], fy = q & 2 ? f1[1] : f0[1], fz = q & 1 ? f1[2] : f0[2];
      const double x00 = v[0] + fx * (v[4] - v[0]), x01 = v[1] + fx * (v[5] - v[1]),
                   x10 = v[2] + fx * (v[6] - v[2]), x11 = v[3] + fx * (v[7] - v[3]);
      const double y0 = x00 + fy * (x10 - x00), y1 = x01 + fy * (x11 - x01);
      const double r = y0 + fz * (y1 - y0);
      mn = std::min(mn, r);
      mx = std::max(mx, r);
    }
    return reconstructionRange(interp_, mn, mx);
  }

  // The voxels of the inclusive index box a..b (at most kExactRangeVoxels) into v,
  // x-major, leaf by leaf.
  void fetchBlock(const Coord& a, const Coord& b, float* v) const {
    using LeafT = typename GridT::TreeType::LeafNodeType;
    auto acc = grid_->getConstUnsafeAccessor();  // unregistered: no lock per call
    const int ny = b[1] - a[1] + 1, nz = b[2] - a[2] + 1;
    constexpr int D = int(LeafT::DIM);
    auto leafLo = [](int x) { return x & ~(D - 1); };
    for (int li = leafLo(a[0]); li <= b[0]; li += D)
      for (int lj = leafLo(a[1]); lj <= b[1]; lj += D)
        for (int lk = leafLo(a[2]); lk <= b[2]; lk += D) {
          const Coord lo(std::max(li, a[0]), std::max(lj, a[1]), std::max(lk, a[2]));
          const Coord hi(std::min(li + D - 1, b[0]), std::min(lj + D - 1, b[1]), std::min(lk + D - 1, b[2]));
          const LeafT* leaf = acc.probeConstLeaf(lo);
          const float none = leaf ? 0.f : channel<GridT>(acc.getValue(lo), c_);
          for (int i = lo[0]; i <= hi[0]; ++i)
            for (int j = lo[1]; j <= hi[1]; ++j)
              for (int k = lo[2]; k <= hi[2]; ++k)
                v[((i - a[0]) * ny + (j - a[1])) * nz + (k - a[2])] =
                    leaf ? channel<GridT>(leaf->getValue(LeafT::coordToOffset(Coord(i, j, k))), c_) : none;
        }
  }

  void bounds(double lo[3], double hi[3]) const override {
    for (int k = 0; k < 3; ++k) {
      lo[k] = INFINITY;
      hi[k] = -INFINITY;
    }
    if (empty_) {
      for (int k = 0; k < 3; ++k) lo[k] = hi[k] = 0;
      return;
    }
    // The leaves' extent (inactive leaf values are read by the sampler too), plus the
    // kernel's reach.
    openvdb::CoordBBox lb;
    grid_->tree().evalLeafBoundingBox(lb);
    lb.expand(activeLo_);
    lb.expand(activeHi_);
    for (const auto& t : table_.tiles) lb.expand(t.box);
    double m = interp_ == Interpolation::Tricubic ? 2 : 1;
    for (int c = 0; c < 8; ++c) {
      double idx[3] = {c & 1 ? lb.max().x() + m : lb.min().x() - m,
                       c & 2 ? lb.max().y() + m : lb.min().y() - m,
                       c & 4 ? lb.max().z() + m : lb.min().z() - m};
      for (int r = 0; r < 3; ++r) {
        double w = i2wT_[r] + i2w_[r][0] * idx[0] + i2w_[r][1] * idx[1] + i2w_[r][2] * idx[2];
        lo[r] = std::min(lo[r], w);
        hi[r] = std::max(hi[r], w);
      }
    }
  }

  double outside() const override { return table_.background; }
  double voxelSize() const override { return voxel_; }

 private:
  void rawIndex(double x, double y, double z, double idx[3]) const {
    for (int r = 0; r < 3; ++r) idx[r] = w2iT_[r] + w2i_[r][0] * x + w2i_[r][1] * y + w2i_[r][2] * z;
  }
  bool toIndex(double x, double y, double z, double idx[3]) const {
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) return false;
    rawIndex(x, y, z, idx);
    for (int k = 0; k < 3; ++k)
      if (!(std::fabs(idx[k]) < 1e9)) return false;
    return true;
  }

  typename GridT::ConstPtr grid_;
  int c_;
  Interpolation interp_;
  std::string label_;
  double w2i_[3][3], w2iT_[3], i2w_[3][3], i2wT_[3];
  RangeTable table_;
  Coord activeLo_, activeHi_;
  bool empty_ = true;
  double voxel_ = INFINITY;
};

}  // namespace

std::vector<DatasetPtr> loadVdbDataset(const std::string& path, const DatasetOptions& o) {
  fileio::VdbContents vc;
  try {
    vc = fileio::readVdbFile(path);
    // A file voxelize wrote: back in the axes of the scene it came from.
    fileio::undoSceneAxes(*vc.grids, vc.metadata.get(), path);
  } catch (const std::exception& e) {
    throw VolumeFileError(e.what());
  }
  const auto& grids = *vc.grids;
  openvdb::GridBase::Ptr g;
  if (!o.grid.empty()) {
    std::size_t i;
    try {
      i = fileio::findGrid(grids, o.grid);
    } catch (const std::exception& e) {
      throw VolumeFileError(path + ": " + e.what());
    }
    if (i >= grids.size())
      throw VolumeFileError(path + ": no grid '" + o.grid + "' (grids: " + fileio::gridList(grids) + ")");
    g = grids[i];
  } else {
    for (const auto& c : grids)
      if (c->getName() == fileio::kDensityGrid && (c->isType<openvdb::FloatGrid>() || c->isType<openvdb::Vec3SGrid>())) {
        g = c;
        break;
      }
    if (!g)
      for (const auto& c : grids)
        if (c->isType<openvdb::FloatGrid>()) {
          g = c;
          break;
        }
    if (!g) throw VolumeFileError(path + ": no float grid (grids: " + fileio::gridList(grids) + "); name one with grid = \"...\"");
  }
  const std::string label = path + ":" + (o.grid.empty() ? g->getName() : o.grid);
  if (fileio::isPointsGrid(*g))
    throw VolumeFileError(label + ": a points grid has no voxel values to sample");
  if (!g->transform().isLinear())
    throw VolumeFileError(label + ": non-linear (frustum) transforms are not supported");
  // NaN / inf voxels (third-party files): read as 0 with a warning, as `render F.vdb`
  // reads them (fileio/vdb_checks.h); the grid is this load's own copy.
  auto repair = [&](auto& grid) {
    const fileio::NonFinite nf = fileio::zeroNonFinite(grid);
    if ((nf.count || nf.background) && o.warnings)
      o.warnings->push_back(nf.describe(path, o.grid.empty() ? g->getName() : o.grid));
  };
  if (auto fg = openvdb::gridPtrCast<openvdb::FloatGrid>(g)) {
    repair(*fg);
    return {std::make_shared<VdbDataset<openvdb::FloatGrid>>(fg, 0, o.interp, label)};
  }
  if (auto vg = openvdb::gridPtrCast<openvdb::Vec3SGrid>(g)) {
    repair(*vg);
    std::vector<DatasetPtr> out;
    for (int c = 0; c < 3; ++c)
      out.push_back(std::make_shared<VdbDataset<openvdb::Vec3SGrid>>(vg, c, o.interp, label + "[" + std::to_string(c) + "]"));
    return out;
  }
  throw VolumeFileError(label + ": grid type '" + g->valueType() +
                        "' cannot be sampled (expected a float or vec3s grid)");
}

void registerVdbDatasetLoader() {
  static std::once_flag once;
  std::call_once(once, [] { registerDatasetLoader(".vdb", loadVdbDataset); });
}

}  // namespace field
