#include "tree_dda.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace render {

namespace {

// The ray in block coordinates (index / 8; the map is affine, checked by the owner):
// block(t) = bo + t bd, inv = 1 / bd per axis (+inf where the ray does not move), and
// eps a millionth of a block along the fastest axis (steps past a node's face).
void blockRay(const openvdb::math::Transform& xf, const Ray& ray, double bo[3], double bd[3],
              double inv[3], double& eps) {
  const openvdb::Vec3d o(ray.origin.x, ray.origin.y, ray.origin.z);
  const openvdb::Vec3d d(ray.dir.x, ray.dir.y, ray.dir.z);
  const openvdb::Vec3d io = xf.worldToIndex(o), id = xf.worldToIndex(o + d) - io;
  double maxd = 0;
  for (int a = 0; a < 3; ++a) {
    bo[a] = io[a] / 8.0;
    bd[a] = id[a] / 8.0;
    inv[a] = bd[a] != 0 ? 1.0 / bd[a] : std::numeric_limits<double>::infinity();
    maxd = std::max(maxd, std::fabs(bd[a]));
  }
  eps = maxd > 0 ? 1e-6 / maxd : 1e-9;
}

class TreeWalker : public SpanWalker {
 public:
  explicit TreeWalker(const TreeDda& dda) : dda_(dda), acc_(dda.blocks()) {}

  void begin(const Ray& ray, double t0, double t1) override {
    blockRay(dda_.transform(), ray, bo_, bd_, inv_, eps_);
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

// The same walk over the dense form: a block's mark and its group's are one load each,
// and each call reports a whole run of marked blocks (up to a run length that doubles
// from 2 to 64 blocks along a ray, so a ray that terminates early walks little ahead of
// its samples), so the integrator asks for a span per run instead of per block.
class DenseWalker : public SpanWalker {
 public:
  explicit DenseWalker(const TreeDda& dda) : dda_(dda), d_(dda.dense()) {}

  void begin(const Ray& ray, double t0, double t1) override {
    // Exactly as TreeWalker (the same span boundaries, so the same samples).
    blockRay(dda_.transform(), ray, bo_, bd_, inv_, eps_);
    for (int a = 0; a < 3; ++a) pos_[a] = !(bd_[a] < 0);
    t_ = t0;
    t1_ = std::isfinite(t1) ? t1 : t0;
    maxRun_ = 2;
    // Clip to the dense box (nothing is marked outside it).
    for (int a = 0; a < 3 && t_ < t1_; ++a) {
      const double lo = d_.lo[a], hi = double(d_.lo[a]) + d_.n[a];
      if (bd_[a] == 0) {
        if (!(bo_[a] >= lo && bo_[a] <= hi)) t1_ = t_;
        continue;
      }
      double ta = (lo - bo_[a]) * inv_[a], tb = (hi - bo_[a]) * inv_[a];
      if (ta > tb) std::swap(ta, tb);
      // Entering: start a millionth of a block before the face (the node lookups
      // probe just past t, and the empty nodes before the box would have ended there).
      if (ta - eps_ > t_) t_ = ta - eps_;
      if (tb + eps_ < t1_) t1_ = tb + eps_;
    }
  }

  bool next(double& a, double& b) override {
    bool run = false;
    int blocks = 0;
    while (t_ < t1_) {
      const double te = t_ + eps_;
      int q[3];
      for (int k = 0; k < 3; ++k) q[k] = floorInt(bo_[k] + te * bd_[k]);
      int s = 1;
      bool on = false;
      const unsigned x = unsigned(q[0] - d_.lo[0]), y = unsigned(q[1] - d_.lo[1]),
                     z = unsigned(q[2] - d_.lo[2]);
      if (x < unsigned(d_.n[0]) && y < unsigned(d_.n[1]) && z < unsigned(d_.n[2])) {
        const size_t g = (size_t(unsigned((q[0] >> 2) - d_.glo[0])) * unsigned(d_.gn[1]) +
                          unsigned((q[1] >> 2) - d_.glo[1])) * unsigned(d_.gn[2]) +
                         unsigned((q[2] >> 2) - d_.glo[2]);
        const unsigned char gs = d_.group[g];
        if (gs == TreeDda::Dense::kPartial) {
          on = d_.block[(size_t(x) * unsigned(d_.n[1]) + y) * unsigned(d_.n[2]) + z] != 0;
        } else {  // an empty or a fully marked group: one step over it
          s = 4;
          on = gs == TreeDda::Dense::kFull;
        }
      }
      if (!on && run) break;  // the run ends where this node begins
      double exit = std::numeric_limits<double>::infinity();
      for (int k = 0; k < 3; ++k) {  // inv_ = +inf on an axis the ray does not move along
        const int lo = q[k] & ~(s - 1);
        exit = std::min(exit, (double(pos_[k] ? lo + s : lo) - bo_[k]) * inv_[k]);
      }
      if (on && !run) {
        run = true;
        a = t_;
      }
      t_ = std::max(exit, t_ + eps_);
      if (run && (blocks += s) >= maxRun_) break;
    }
    if (!run) return false;
    b = std::min(t_, t1_);
    maxRun_ = std::min(64, maxRun_ * 2);
    return true;
  }

 private:
  const TreeDda& dda_;
  const TreeDda::Dense& d_;
  static int floorInt(double v) {  // |v| < 2^31 (block coordinates)
    const int i = static_cast<int>(v);
    return i - (v < double(i));
  }
  double bo_[3], bd_[3], inv_[3];
  bool pos_[3];  // the ray moves towards +axis (or not at all)
  double eps_ = 1e-9, t_ = 0, t1_ = 0;
  int maxRun_ = 2;
};

}  // namespace

void TreeDda::finish(const openvdb::CoordBBox& voxelBox) {
  if (voxelBox.empty()) return;
  double blocks = 1;
  for (int a = 0; a < 3; ++a)
    blocks *= double((voxelBox.max()[a] >> 3) - ((voxelBox.min()[a] - 1) >> 3) + 1);
  fraction_ = std::min(1.0, double(blocks_->activeVoxelCount()) / blocks);
  // The dense form, when the marked blocks' bounding box is small enough.
  openvdb::CoordBBox bb;
  if (!blocks_->evalActiveVoxelBoundingBox(bb)) return;
  size_t total = 1, groups = 1;
  for (int a = 0; a < 3; ++a) {
    dense_.lo[a] = bb.min()[a];
    dense_.n[a] = bb.max()[a] - bb.min()[a] + 1;
    dense_.glo[a] = bb.min()[a] >> 2;
    dense_.gn[a] = (bb.max()[a] >> 2) - dense_.glo[a] + 1;
    total *= size_t(dense_.n[a]);
    groups *= size_t(dense_.gn[a]);
    if (total > kMaxDense) return;
  }
  dense_.block.assign(total, 0);
  dense_.group.assign(groups, Dense::kEmpty);
  std::vector<unsigned char> count(groups, 0);  // marked blocks per group (at most 64)
  for (auto it = blocks_->cbeginValueOn(); it; ++it) {
    openvdb::CoordBBox vb;
    it.getBoundingBox(vb);
    for (int x = vb.min().x(); x <= vb.max().x(); ++x)
      for (int y = vb.min().y(); y <= vb.max().y(); ++y)
        for (int z = vb.min().z(); z <= vb.max().z(); ++z) {
          dense_.block[(size_t(x - dense_.lo[0]) * dense_.n[1] + size_t(y - dense_.lo[1])) * dense_.n[2] +
                       size_t(z - dense_.lo[2])] = 1;
          ++count[(size_t((x >> 2) - dense_.glo[0]) * dense_.gn[1] + size_t((y >> 2) - dense_.glo[1])) *
                      dense_.gn[2] +
                  size_t((z >> 2) - dense_.glo[2])];
        }
  }
  for (size_t g = 0; g < groups; ++g)
    dense_.group[g] = count[g] == 0 ? Dense::kEmpty : count[g] == 64 ? Dense::kFull : Dense::kPartial;
}

std::unique_ptr<SpanWalker> TreeDda::makeWalker() const {
  if (!dense_.empty()) return std::make_unique<DenseWalker>(*this);
  return std::make_unique<TreeWalker>(*this);
}

}  // namespace render
