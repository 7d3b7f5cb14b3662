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
    auto acc = grid_->getConstAccessor();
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
    auto acc = grid_->getConstAccessor();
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
      // Entirely outside the data's bounding box (active voxels, leaves and tiles)?
      table_.query(a, b, mn, mx);
    } else {
      mn = std::min(table_.all.mn, table_.background);
      mx = std::max(table_.all.mx, table_.background);
    }
    return reconstructionRange(interp_, mn, mx);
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
