#include "tree_dda.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace render {

namespace {

// The ray in block coordinates (index / size, size = 8 for blocks or the dense form's
// cell size; the map is affine, checked by the owner): block(t) = bo + t bd, inv = 1 / bd
// per axis (+inf where the ray does not move), and eps a millionth of a block along the
// fastest axis (steps past a node's face).
void blockRay(const openvdb::math::Transform& xf, const Ray& ray, double size, double bo[3],
              double bd[3], double inv[3], double& eps) {
  const openvdb::Vec3d o(ray.origin.x, ray.origin.y, ray.origin.z);
  const openvdb::Vec3d d(ray.dir.x, ray.dir.y, ray.dir.z);
  const openvdb::Vec3d io = xf.worldToIndex(o), id = xf.worldToIndex(o + d) - io;
  double maxd = 0;
  for (int a = 0; a < 3; ++a) {
    bo[a] = io[a] / size;
    bd[a] = id[a] / size;
    inv[a] = bd[a] != 0 ? 1.0 / bd[a] : std::numeric_limits<double>::infinity();
    maxd = std::max(maxd, std::fabs(bd[a]));
  }
  eps = maxd > 0 ? 1e-6 / maxd : 1e-9;
}

class TreeWalker : public SpanWalker {
 public:
  explicit TreeWalker(const TreeDda& dda) : dda_(dda), acc_(dda.blocks()) {}

  void begin(const Ray& ray, double t0, double t1) override {
    blockRay(dda_.transform(), ray, 8.0, bo_, bd_, inv_, eps_);
    t_ = t0;
    t1_ = t1;
    // Nothing marked, or an unbounded interval: never walk background to infinity.
    if (dda_.blocks().empty() || !std::isfinite(t1)) t1_ = t_;
  }

  // One marked node per call (a block inside leaves, a whole tile above them): the
  // integrator asks for the next span only when its samples get there, so a ray that
  // terminates early never walks the rest of its path.
  bool next(double& a, double& b) override {
    double exit = 0;
    for (;;) {  // skip unmarked nodes, one step per node at its own level
      if (!(t_ < t1_)) return false;
      if (node(t_, exit)) break;
      t_ = std::max(exit, t_ + eps_);
    }
    a = t_;
    t_ = std::max(exit, t_ + eps_);
    b = std::min(t_, t1_);
    return true;
  }

 private:
  // Whether the node containing r(t) (probed just past t) is marked, and the parameter
  // at which the ray leaves that node.
  bool node(double t, double& exit) {
    double te = t + eps_;
    openvdb::Coord q;
    for (int a = 0; a < 3; ++a) q[a] = int(std::floor(bo_[a] + te * bd_[a]));
    int s = 1;
    bool on;
    const openvdb::Coord lo(q.x() & ~7, q.y() & ~7, q.z() & ~7);
    if (lo != leafOrigin_) {  // the last leaf of blocks, cached
      leafOrigin_ = lo;
      leaf_ = acc_.probeConstLeaf(q);
    }
    if (leaf_) {
      on = leaf_->isValueOn(q);
    } else {  // a tile or the background: one step over the whole node
      int depth = acc_.getValueDepth(q);
      static const int kSize[4] = {4096, 128, 8, 1};
      s = kSize[depth < 0 ? 0 : std::min(depth, 3)];
      on = depth >= 0 && acc_.isValueOn(q);
    }
    exit = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      if (bd_[a] == 0) continue;
      int lo = q[a] & ~(s - 1);
      double face = bd_[a] > 0 ? double(lo) + s : double(lo);
      exit = std::min(exit, (face - bo_[a]) * inv_[a]);
    }
    return on;
  }

  const TreeDda& dda_;
  openvdb::tree::ValueAccessor<const openvdb::MaskTree> acc_;
  double bo_[3], bd_[3], inv_[3];
  double eps_ = 1e-9, t_ = 0, t1_ = 0;
  openvdb::Coord leafOrigin_{openvdb::Coord::max()};
  const openvdb::MaskTree::LeafNodeType* leaf_ = nullptr;
};

// The walk over the dense form: a node's status is one load per level, and each call
// reports a whole run of marked cells (up to a run length that doubles from 16 to 512
// voxels along a ray, so a ray that terminates early walks little ahead of its
// samples), so the integrator asks for a span per run instead of per cell.
class DenseWalker : public SpanWalker {
 public:
  explicit DenseWalker(const TreeDda& dda) : dda_(dda), d_(dda.dense()) {
    runStart_ = std::max(1, 16 >> d_.shift);
    runMax_ = std::max(1, 512 >> d_.shift);
  }

  void begin(const Ray& ray, double t0, double t1) override {
    blockRay(dda_.transform(), ray, double(1 << d_.shift), bo_, bd_, inv_, eps_);
    for (int a = 0; a < 3; ++a) {
      pos_[a] = !(bd_[a] < 0);
      tDelta_[a] = std::fabs(inv_[a]);
    }
    const TreeDda::Dense::Level& L0 = d_.level[0];
    const ptrdiff_t stride[3] = {ptrdiff_t(L0.n[1]) * L0.n[2], L0.n[2], 1};
    for (int a = 0; a < 3; ++a) step_[a] = pos_[a] ? stride[a] : -stride[a];
    t_ = t0;
    t1_ = std::isfinite(t1) ? t1 : t0;
    maxRun_ = runStart_;
    valid_ = false;
    // Clip to the cells' box (nothing is marked outside it).
    for (int a = 0; a < 3 && t_ < t1_; ++a) {
      const double lo = L0.lo[a], hi = double(L0.lo[a]) + L0.n[a];
      if (bd_[a] == 0) {
        if (!(bo_[a] >= lo && bo_[a] <= hi)) t1_ = t_;
        continue;
      }
      double ta = (lo - bo_[a]) * inv_[a], tb = (hi - bo_[a]) * inv_[a];
      if (ta > tb) std::swap(ta, tb);
      // Entering: start a millionth of a cell before the face (the lookups probe just
      // past t, and the empty nodes before the box would have ended there).
      if (ta - eps_ > t_) t_ = ta - eps_;
      if (tb + eps_ < t1_) t1_ = tb + eps_;
    }
  }

  // Uniform supergroups and groups are crossed in one step (the cell coordinates are
  // then found again where the ray leaves them); inside partial groups the ray steps
  // from cell to cell incrementally (Amanatides and Woo): one comparison per face, the
  // cell's index updated by a stride, the coarse levels looked up only on entering a
  // group.
  bool next(double& a, double& b) override {
    const TreeDda::Dense::Level& L0 = d_.level[0];
    bool run = false;
    int cells = 0;
    while (t_ < t1_) {
      if (!valid_) locate();
      int s = 1;
      bool on = false;
      if (inBox_) {
        s = node_;
        on = s > 1 ? nodeOn_ : L0.v[cell_] != 0;
      }
      if (!on && run) break;  // the run ends where this node begins
      if (on && !run) {
        run = true;
        a = t_ - eps_;  // (a millionth of a cell early: the faces are found in floating point)
      }
      if (s == 1) {  // the next cell: across the nearest face
        const int k = tMax_[0] < tMax_[1] ? (tMax_[0] < tMax_[2] ? 0 : 2) : (tMax_[1] < tMax_[2] ? 1 : 2);
        t_ = std::max(tMax_[k], t_);
        q_[k] += pos_[k] ? 1 : -1;
        tMax_[k] += tDelta_[k];
        if (!inBox_ || unsigned(q_[k] - L0.lo[k]) >= unsigned(L0.n[k])) {
          valid_ = false;  // at the box's faces only (the ray is clipped to the box)
        } else {
          cell_ += step_[k];
          if ((q_[k] & 3) == (pos_[k] ? 0 : 3)) coarse();  // a new group
        }
      } else {  // out of the node, and the cell there found again
        double exit = std::numeric_limits<double>::infinity();
        for (int k = 0; k < 3; ++k) {  // inv_ = +inf on an axis the ray does not move along
          const int lo = q_[k] & ~(s - 1);
          exit = std::min(exit, (double(pos_[k] ? lo + s : lo) - bo_[k]) * inv_[k]);
        }
        t_ = std::max(exit, t_ + eps_);
        valid_ = false;
      }
      if (run && (cells += s) >= maxRun_) break;
    }
    if (!run) return false;
    b = std::min(t_, t1_);
    maxRun_ = std::min(runMax_, maxRun_ * 2);
    return true;
  }

 private:
  // The cell holding r(t_) (probed just past t_), the parameters of its far faces, its
  // index and its group's status.
  void locate() {
    const TreeDda::Dense::Level& L0 = d_.level[0];
    const double te = t_ + eps_;
    inBox_ = true;
    for (int k = 0; k < 3; ++k) {
      q_[k] = floorInt(bo_[k] + te * bd_[k]);
      tMax_[k] = bd_[k] == 0 ? std::numeric_limits<double>::infinity()
                             : (double(pos_[k] ? q_[k] + 1 : q_[k]) - bo_[k]) * inv_[k];
      inBox_ &= unsigned(q_[k] - L0.lo[k]) < unsigned(L0.n[k]);
    }
    if (inBox_) {
      cell_ = L0.index(q_[0] - L0.lo[0], q_[1] - L0.lo[1], q_[2] - L0.lo[2]);
      coarse();
    }
    valid_ = true;
  }
  // node_: 16 in a uniform supergroup, 4 in a uniform group (nodeOn_: full), else 1.
  void coarse() {
    using Dense = TreeDda::Dense;
    const Dense::Level &L1 = d_.level[1], &L2 = d_.level[2];
    const unsigned char s2 =
        L2.v[L2.index((q_[0] >> 4) - L2.lo[0], (q_[1] >> 4) - L2.lo[1], (q_[2] >> 4) - L2.lo[2])];
    if (s2 != Dense::kPartial) {
      node_ = 16;
      nodeOn_ = s2 == Dense::kFull;
      return;
    }
    const unsigned char s1 =
        L1.v[L1.index((q_[0] >> 2) - L1.lo[0], (q_[1] >> 2) - L1.lo[1], (q_[2] >> 2) - L1.lo[2])];
    node_ = s1 != Dense::kPartial ? 4 : 1;
    nodeOn_ = s1 == Dense::kFull;
  }
  static int floorInt(double v) {  // |v| < 2^31 (cell coordinates)
    const int i = static_cast<int>(v);
    return i - (v < double(i));
  }

  const TreeDda& dda_;
  const TreeDda::Dense& d_;
  double bo_[3], bd_[3], inv_[3];
  bool pos_[3];                 // the ray moves towards +axis (or not at all)
  double tMax_[3], tDelta_[3];  // the next face per axis; a cell's length in t
  int q_[3];
  bool valid_ = false;  // q_, tMax_, inBox_, cell_ and node_ hold r(t_)'s cell
  bool inBox_ = false;  // q_ lies inside the cells' box
  size_t cell_ = 0;     // q_'s index in the cells
  ptrdiff_t step_[3];   // index change per step along each axis
  int node_ = 1;
  bool nodeOn_ = false;
  double eps_ = 1e-9, t_ = 0, t1_ = 0;
  int maxRun_ = 4, runStart_ = 4, runMax_ = 128;
};

}  // namespace

void TreeDda::finish(const openvdb::CoordBBox& voxelBox) {
  double blocks = 1;
  for (int a = 0; a < 3; ++a)
    blocks *= double((voxelBox.max()[a] >> 3) - ((voxelBox.min()[a] - 1) >> 3) + 1);
  fraction_ = std::min(1.0, double(blocks_->activeVoxelCount()) / blocks);
}

bool TreeDda::initDense(const openvdb::CoordBBox& voxelBox) {
  // The finest cells whose box fits: 4 voxels, else 8.
  for (int shift = 2; shift <= 3; ++shift) {
    Dense::Level& c = dense_.level[0];
    size_t total = 1;
    for (int a = 0; a < 3; ++a) {
      c.lo[a] = (voxelBox.min()[a] - 1) >> shift;
      c.n[a] = (voxelBox.max()[a] >> shift) - c.lo[a] + 1;
      total *= size_t(c.n[a]);
    }
    if (total > kMaxDense) continue;
    dense_.shift = shift;
    c.v.assign(total, 0);
    return true;
  }
  return false;
}

void TreeDda::markLeaf(const openvdb::Coord& origin, const uint64_t bits[8]) {
  Dense::Level& c = dense_.level[0];
  const int sh = dense_.shift, S = 1 << sh;
  // Per axis, the cells the leaf's voxels reach (v >> shift and (v - 1) >> shift: at
  // most 3) and for each the leaf-local voxel range that reaches it: cell k is read by
  // samples in it from voxels k S .. k S + S.
  int c0[3], nc[3], vlo[3][3], vhi[3][3];
  for (int a = 0; a < 3; ++a) {
    const int o = origin[a];
    c0[a] = (o - 1) >> sh;
    nc[a] = ((o + 7) >> sh) - c0[a] + 1;
    for (int k = 0; k < nc[a]; ++k) {
      const int base = (c0[a] + k) * S - o;
      vlo[a][k] = std::max(0, base);
      vhi[a][k] = std::min(7, base + S);
    }
  }
  // The leaf's visible voxels per range of x, and (y, z) masks per pair of ranges.
  uint64_t xs[3];
  for (int k = 0; k < nc[0]; ++k) {
    xs[k] = 0;
    for (int x = vlo[0][k]; x <= vhi[0][k]; ++x) xs[k] |= bits[x];
  }
  for (int j = 0; j < nc[1]; ++j)
    for (int l = 0; l < nc[2]; ++l) {
      uint64_t yz = 0;
      const uint64_t zRow = ((uint64_t(1) << (vhi[2][l] + 1)) - 1) & ~((uint64_t(1) << vlo[2][l]) - 1);
      for (int y = vlo[1][j]; y <= vhi[1][j]; ++y) yz |= zRow << (y << 3);
      for (int k = 0; k < nc[0]; ++k) {
        if (!(xs[k] & yz)) continue;
        const int x = c0[0] + k - c.lo[0], y = c0[1] + j - c.lo[1], z = c0[2] + l - c.lo[2];
        if (unsigned(x) >= unsigned(c.n[0]) || unsigned(y) >= unsigned(c.n[1]) ||
            unsigned(z) >= unsigned(c.n[2]))
          continue;
        unsigned char* m = &c.v[c.index(x, y, z)];
        if (!__atomic_load_n(m, __ATOMIC_RELAXED)) __atomic_store_n(m, 1, __ATOMIC_RELAXED);
      }
    }
}

void TreeDda::markTile(const openvdb::CoordBBox& bb) {
  Dense::Level& c = dense_.level[0];
  const int sh = dense_.shift;
  int lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::max(((bb.min()[a] - 1) >> sh) - c.lo[a], 0);
    hi[a] = std::min((bb.max()[a] >> sh) - c.lo[a], c.n[a] - 1);
    if (lo[a] > hi[a]) return;
  }
  for (int x = lo[0]; x <= hi[0]; ++x)
    for (int y = lo[1]; y <= hi[1]; ++y)
      std::fill_n(&c.v[c.index(x, y, lo[2])], size_t(hi[2] - lo[2] + 1), 1);
}

void TreeDda::finishDense() {
  // Groups (4^3 cells) and supergroups (4^3 groups): empty, partial or full.
  const Dense::Level& c = dense_.level[0];
  size_t marked = 0;
  for (int L = 1; L <= 2; ++L) {
    const Dense::Level& f = dense_.level[L - 1];
    Dense::Level& g = dense_.level[L];
    size_t total = 1;
    for (int a = 0; a < 3; ++a) {
      g.lo[a] = f.lo[a] >> 2;
      g.n[a] = ((f.lo[a] + f.n[a] - 1) >> 2) - g.lo[a] + 1;
      total *= size_t(g.n[a]);
    }
    // Per parent: children that are marked (cells) or full (groups), and non-empty.
    std::vector<unsigned char> full(total, 0), some(total, 0);
    for (int x = 0; x < f.n[0]; ++x)
      for (int y = 0; y < f.n[1]; ++y) {
        const unsigned char* row = &f.v[f.index(x, y, 0)];
        const size_t gxy = g.index(((f.lo[0] + x) >> 2) - g.lo[0], ((f.lo[1] + y) >> 2) - g.lo[1], 0);
        for (int z = 0; z < f.n[2]; ++z) {
          const unsigned char v = row[z];
          if (!v) continue;
          const size_t gi = gxy + size_t(((f.lo[2] + z) >> 2) - g.lo[2]);
          some[gi] = 1;
          if (L == 1 || v == Dense::kFull) ++full[gi];
          if (L == 1) ++marked;
        }
      }
    g.v.resize(total);
    for (size_t i = 0; i < total; ++i)
      g.v[i] = !some[i] ? Dense::kEmpty : full[i] == 64 ? Dense::kFull : Dense::kPartial;
  }
  double cells = 1;
  for (int a = 0; a < 3; ++a) cells *= double(c.n[a]);
  fraction_ = std::min(1.0, double(marked) / cells);
}

std::unique_ptr<SpanWalker> TreeDda::makeWalker() const {
  if (!dense_.empty()) return std::make_unique<DenseWalker>(*this);
  return std::make_unique<TreeWalker>(*this);
}

}  // namespace render
