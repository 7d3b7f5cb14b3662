// Attribute grids (attributes.h): step 4 of the voxeliser.
#include "attributes.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <functional>
#include <optional>

namespace voxel {

namespace {

template <class V> V packValue(const float* c);
template <> float packValue<float>(const float* c) { return c[0]; }
template <> openvdb::Vec3s packValue<openvdb::Vec3s>(const float* c) {
  return openvdb::Vec3s(c[0], c[1], c[2]);
}

struct AttrLeafItem {
  Coord origin;
  LeafMask mask;
};

// The voxels of the leaf at `o` that hold matter (density > 0) among `support`'s.
LeafMask matterIn(const openvdb::tree::ValueAccessor<const FloatTree>& d, const Coord& o,
                  const LeafMask& support) {
  if (const FloatLeaf* leaf = d.probeConstLeaf(o)) {
    LeafMask m;
    const float* v = leaf->buffer().data();
    for (auto on = support.beginOn(); on; ++on)
      if (v[on.pos()] > 0.f) m.setOn(on.pos());
    return m;
  }
  return d.getValue(o) > 0.f ? support : LeafMask();  // a tile of matter, or none
}

template <class TreeT>
AttrResult<TreeT> buildAttribute(const AttrSpec& spec, const MaskTree& mask, const Geometry& geo,
                                 double tol, NanTracker& nans, const Options& opt,
                                 const FloatTree* matterOnly) {
  using V = typename TreeT::ValueType;
  using LeafT = typename TreeT::LeafNodeType;
  const size_t K = spec.progs.size();
  float background[3] = {0, 0, 0};
  for (size_t k = 0; k < K; ++k)
    background[k] = spec.progs[k] ? 0.f : spec.constants[k];
  AttrResult<TreeT> res;
  res.tree = std::make_shared<TreeT>(packValue<V>(background));
  // With no evaluated component, the background is not necessarily the value: still write
  // active voxels, but every value is constant.

  std::vector<AttrLeafItem> items;
  std::vector<ValuedTile<V>> tiles;
  LeafMask full(true);

  // Tiles of the support: constant over the tile, else split (octree) down to full leaves.
  std::function<void(const Coord&, int)> splitTile = [&](const Coord& lo, int size) {
    float c[3] = {0, 0, 0};
    bool allConst = true;
    for (size_t k = 0; k < K; ++k) {
      if (!spec.progs[k]) {
        c[k] = spec.constants[k];
        continue;
      }
      field::IntervalEvaluator ie(spec.progs[k]->prog);
      field::Interval r = ie.eval(geo.box(lo, size));
      ++res.intervals;
      if (r.hi - r.lo <= tol) c[k] = float(0.5 * (r.lo + r.hi));
      else allConst = false;
    }
    if (allConst) {
      V v = packValue<V>(c);
      forEachTile(lo, size, [&](const TileItem& t) { tiles.push_back({t, v}); });
      return;
    }
    if (size == kLeafDim) {
      items.push_back({lo, full});
      return;
    }
    int half = size / 2;
    for (int i = 0; i < 8; ++i)
      splitTile(lo.offsetBy((i & 4) ? half : 0, (i & 2) ? half : 0, (i & 1) ? half : 0), half);
  };
  {
    auto it = mask.cbeginValueOn();
    it.setMaxDepth(MaskTree::ValueOnCIter::LEAF_DEPTH - 1);
    for (; it; ++it) {
      openvdb::CoordBBox bb = it.getBoundingBox();
      splitTile(bb.min(), bb.dim()[0]);
    }
  }
  for (auto it = mask.cbeginLeaf(); it; ++it) items.push_back({it->origin(), it->getValueMask()});

  // Group the leaves by block.
  auto blockOf = [](const Coord& c) {
    return Coord(c[0] & ~(kBlockSize - 1), c[1] & ~(kBlockSize - 1), c[2] & ~(kBlockSize - 1));
  };
  std::sort(items.begin(), items.end(), [&](const AttrLeafItem& a, const AttrLeafItem& b) {
    Coord ba = blockOf(a.origin), bb = blockOf(b.origin);
    if (ba != bb) return ba < bb;
    return a.origin < b.origin;
  });
  std::vector<size_t> groupStart;
  for (size_t i = 0; i < items.size(); ++i)
    if (i == 0 || blockOf(items[i].origin) != blockOf(items[i - 1].origin)) groupStart.push_back(i);
  groupStart.push_back(items.size());
  const size_t numBlocks = groupStart.size() - 1;

  std::vector<LeafT*> leaves(items.size(), nullptr);
  tbb::enumerable_thread_specific<EvalCache> caches;
  std::atomic<uint64_t> evals{0}, intervals{0};
  Progress progress(opt, spec.name.c_str(), items.size());
  using Progs = std::vector<ProgPtr>;

  // The octree of boxes above the leaves: the box (lo, size) holds origins[i] for i in
  // `idx`; it shortens its parent's programs `progs` for itself, then its children that
  // hold any of them do the same, down to boxes of `stop` voxels, where `at(i, progs)`
  // gets the programs of the box holding origins[i]. So a sum of many compact kernels is
  // evaluated whole only at the top, and each box only with the kernels that reach it.
  std::function<void(const std::vector<Coord>&, const Coord&, int, int, const Progs&,
                     std::vector<size_t>&, uint64_t&,
                     const std::function<void(size_t, const Progs&)>&)>
      descend = [&](const std::vector<Coord>& origins, const Coord& lo, int size, int stop,
                    const Progs& progs, std::vector<size_t>& idx, uint64_t& nIntervals,
                    const std::function<void(size_t, const Progs&)>& at) {
        Progs mine(K);
        for (size_t k = 0; k < K; ++k) {
          if (!progs[k]) continue;
          field::IntervalEvaluator ie(progs[k]->prog);
          ie.eval(geo.box(lo, size));
          ++nIntervals;
          mine[k] = maybeShorten(ie, progs[k], false);
        }
        if (size <= stop) {
          for (size_t i : idx) at(i, mine);
          return;
        }
        const int half = size / 2;
        std::vector<size_t> part[8];
        for (size_t i : idx) {
          const Coord& o = origins[i];
          part[(o[0] >= lo[0] + half ? 4 : 0) | (o[1] >= lo[1] + half ? 2 : 0) |
               (o[2] >= lo[2] + half ? 1 : 0)].push_back(i);
        }
        for (int c = 0; c < 8; ++c)
          if (!part[c].empty())
            descend(origins, lo.offsetBy((c & 4) ? half : 0, (c & 2) ? half : 0, (c & 1) ? half : 0),
                    half, stop, mine, part[c], nIntervals, at);
      };
  // Above the blocks (serially): each block gets the programs of the 2x larger box
  // holding it (a brick of 128^3, part_plan.h), shortened down the octree from the
  // 4096^3 box (a root node's) holding it; below them (in parallel, per block) the
  // blocks, 32^3 and 16^3 boxes, then each leaf with its own interval check. The boxes
  // are aligned to the VDB tree, so a block's programs do not depend on which other
  // blocks there are: a part of a voxelisation (voxel/voxelize_parts.h) gets the whole
  // run's.
  std::vector<Progs> blockProgs(numBlocks);
  {
    constexpr int kRoot = 4096;
    auto rootOf = [](const Coord& c) {
      return Coord(c[0] & ~(kRoot - 1), c[1] & ~(kRoot - 1), c[2] & ~(kRoot - 1));
    };
    std::vector<Coord> origins(numBlocks);
    for (size_t b = 0; b < numBlocks; ++b) origins[b] = blockOf(items[groupStart[b]].origin);
    // Blocks are sorted by origin; gather them by root box.
    std::vector<size_t> order(numBlocks);
    for (size_t b = 0; b < numBlocks; ++b) order[b] = b;
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return rootOf(origins[a]) < rootOf(origins[b]);
    });
    uint64_t n = 0;
    for (size_t i = 0; i < numBlocks;) {
      const Coord root = rootOf(origins[order[i]]);
      std::vector<size_t> members;
      for (; i < numBlocks && rootOf(origins[order[i]]) == root; ++i) members.push_back(order[i]);
      descend(origins, root, kRoot, 2 * kBlockSize, spec.progs, members, n,
              [&](size_t b, const Progs& p) { blockProgs[b] = p; });
    }
    intervals += n;
  }

  tbb::parallel_for(tbb::blocked_range<size_t>(0, numBlocks, 1),
                    [&](const tbb::blocked_range<size_t>& rg) {
    EvalCache& cache = caches.local();
    float xs[512], ys[512], zs[512], out[3][512];
    uint16_t idx[512];
    uint64_t myEvals = 0, myIntervals = 0;
    // One leaf with the programs of the 16^3 box holding it.
    std::optional<openvdb::tree::ValueAccessor<const FloatTree>> dacc;
    if (matterOnly) dacc.emplace(*matterOnly);
    auto leafWork = [&](size_t i, const Progs& progs) {
      const AttrLeafItem& item = items[i];
      // The voxels evaluated: the support's, or (the apron extrapolated later) its matter.
      const LeafMask where = matterOnly ? matterIn(*dacc, item.origin, item.mask) : item.mask;
      size_t n = 0;
      for (auto on = where.beginOn(); on; ++on) {
        Coord c = LeafT::offsetToLocalCoord(on.pos()) + item.origin;
        idx[n] = uint16_t(on.pos());
        xs[n] = float(geo.local(c[0], 0)), ys[n] = float(geo.local(c[1], 1)),
        zs[n] = float(geo.local(c[2], 2));
        ++n;
      }
      if (n == 0 && !matterOnly) return;
      for (size_t k = 0; k < K && n > 0; ++k) {
        float cval = spec.constants[k];
        ProgPtr p = progs[k];
        if (p) {
          field::IntervalEvaluator& ie = cache.interval(p->prog);
          field::Interval r = ie.eval(geo.box(item.origin, kLeafDim));
          ++myIntervals;
          if (r.hi - r.lo <= tol) {
            cval = float(0.5 * (r.lo + r.hi));
            p = nullptr;
          } else {
            p = maybeShorten(ie, p, true);
          }
        }
        if (!p) {
          std::fill(out[k], out[k] + n, cval);
          continue;
        }
        field::BatchEvaluator& be = cache.get(p);
        size_t bad = be.eval(xs, ys, zs, out[k], n);
        myEvals += n;
        if (bad) nans.record(spec.fields[k], bad, be, xs, ys, zs, n);
      }
      LeafT* leaf = new LeafT(item.origin, packValue<V>(background), false);
      leaf->setValueMask(item.mask);  // the support: its apron holds the background so far
      for (size_t j = 0; j < n; ++j) {
        float c[3] = {out[0][j], K > 1 ? out[1][j] : 0.f, K > 2 ? out[2][j] : 0.f};
        leaf->setValueOnly(idx[j], packValue<V>(c));
      }
      leaves[i] = leaf;
    };
    std::vector<Coord> origins;
    for (size_t g = rg.begin(); g != rg.end(); ++g) {
      origins.clear();
      for (size_t i = groupStart[g]; i < groupStart[g + 1]; ++i) origins.push_back(items[i].origin);
      std::vector<size_t> members(groupStart[g + 1] - groupStart[g]);
      for (size_t m = 0; m < members.size(); ++m) members[m] = m;
      descend(origins, blockOf(items[groupStart[g]].origin), kBlockSize, 2 * kLeafDim,
              blockProgs[g], members, myIntervals,
              [&](size_t m, const Progs& p) { leafWork(groupStart[g] + m, p); });
      progress.add(groupStart[g + 1] - groupStart[g]);
    }
    evals += myEvals;
    intervals += myIntervals;
  });
  for (auto& t : tiles) res.tree->addTile(t.tile.level, t.tile.origin, t.value, true);
  for (LeafT* l : leaves)
    if (l) res.tree->addLeaf(l);
  res.evaluations = K ? evals.load() / K : 0;
  res.intervals += intervals.load();
  return res;
}

}  // namespace

AttrResult<FloatTree> buildFloatAttribute(const AttrSpec& spec, const MaskTree& mask,
                                          const Geometry& geo, double tol, NanTracker& nans,
                                          const Options& opt, const FloatTree* matterOnly) {
  return buildAttribute<FloatTree>(spec, mask, geo, tol, nans, opt, matterOnly);
}
AttrResult<Vec3Tree> buildColorAttribute(const AttrSpec& spec, const MaskTree& mask,
                                         const Geometry& geo, double tol, NanTracker& nans,
                                         const Options& opt, const FloatTree* matterOnly) {
  return buildAttribute<Vec3Tree>(spec, mask, geo, tol, nans, opt, matterOnly);
}

}  // namespace voxel
