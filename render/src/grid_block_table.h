// GridSource's dense block table (private to the grid_*.cpp files of librender; OpenVDB
// types).
#pragma once
#include <openvdb/openvdb.h>

#include <cstddef>
#include <memory>
#include <vector>

namespace render {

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

}  // namespace render
