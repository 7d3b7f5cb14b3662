#include "tree_dda.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace render {

namespace {

class TreeWalker : public SpanWalker {
 public:
  explicit TreeWalker(const TreeDda& dda) : dda_(dda), acc_(dda.blocks()) {}

  void begin(const Ray& ray, double t0, double t1) override {
    const openvdb::math::Transform& xf = dda_.transform();
    openvdb::Vec3d o(ray.origin.x, ray.origin.y, ray.origin.z);
    openvdb::Vec3d d(ray.dir.x, ray.dir.y, ray.dir.z);
    // The map is affine (checked by the owner): index(o + t d) = io + t id.
    openvdb::Vec3d io = xf.worldToIndex(o), id = xf.worldToIndex(o + d) - io;
    double maxd = 0;
    for (int a = 0; a < 3; ++a) {
      bo_[a] = io[a] / 8.0;
      bd_[a] = id[a] / 8.0;
      inv_[a] = bd_[a] != 0 ? 1.0 / bd_[a] : std::numeric_limits<double>::infinity();
      maxd = std::max(maxd, std::fabs(bd_[a]));
    }
    // A millionth of a block along the fastest axis: steps past a node's face.
    eps_ = maxd > 0 ? 1e-6 / maxd : 1e-9;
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

}  // namespace

void TreeDda::finish(const openvdb::CoordBBox& voxelBox) {
  if (voxelBox.empty()) return;
  double blocks = 1;
  for (int a = 0; a < 3; ++a)
    blocks *= double((voxelBox.max()[a] >> 3) - ((voxelBox.min()[a] - 1) >> 3) + 1);
  fraction_ = std::min(1.0, double(blocks_->activeVoxelCount()) / blocks);
}

std::unique_ptr<SpanWalker> TreeDda::makeWalker() const {
  return std::make_unique<TreeWalker>(*this);
}

}  // namespace render
