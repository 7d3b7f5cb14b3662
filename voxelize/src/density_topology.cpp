// The density topology (density_topology.h): step 2 of the voxeliser.
#include "density_topology.h"

#include "part_plan.h"

#include "fileio/grid_contract.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace voxel {

// A leaf's own shortened program (its own tape to compile, an evaluator to bind) pays
// only for short programs; longer ones keep their 16^3 box's. Measured with
// bench_voxelize, 2 threads, best of 3, against shortening every leaf (together with
// the evaluators reused per thread, programs.h): the fog sphere at 512^3 78 -> 62 ms
// (its program has fewer instructions than this), 64 blobs density only 44 -> 34 ms and
// fig1a density only 7.0 -> 5.7 ms (longer ones; shortening no leaf at all: the fog
// sphere 87 ms).
constexpr size_t kLeafShortenMax = 24;

void DensityBuilder::recurse(const Coord& lo, int size, const ProgPtr& prog,
                             DensityCollect& out, bool collectTasks, const PartPlan* halo) {
  if (aborted.load(std::memory_order_relaxed)) return;
  int a[3], b[3];
  if (!geo.clip(lo, size, a, b)) return;
  if (halo && !halo->inHalo(lo, size)) return;
  if (collectTasks && size == kTaskSize) {
    out.tasks.emplace_back(lo, prog);
    return;
  }
  field::IntervalEvaluator ie(prog->prog);
  field::Interval r = ie.eval(geo.box(a, b));
  ++out.intervals;
  if (raw ? r.lo >= 0 && r.hi <= 0 : r.hi <= 0) return;  // provably transparent (raw: 0)
  if (r.hi - r.lo <= tol && geo.inside(lo, size)) {
    const double mid = 0.5 * (r.lo + r.hi);
    float v = float(raw ? mid : fileio::opacityToDensity(mid, delta));
    if (raw ? v != 0 : v > 0) {
      forEachTile(lo, size, [&](const TileItem& t) { out.tiles.push_back({t, v}); });
      return;
    }
  }
  const bool leaf = size == kLeafDim;
  ProgPtr next = leaf && prog->prog.size() > kLeafShortenMax ? prog : maybeShorten(ie, prog, leaf);
  if (size == kLeafDim) {
    out.leaves.push_back({lo, next, raw ? r.lo <= 0 && r.hi >= 0 : r.lo <= 0});
    if (leafCount.fetch_add(1, std::memory_order_relaxed) + 1 > maxLeaves) aborted = true;
    return;
  }
  int half = size / 2;
  for (int i = 0; i < 8; ++i)
    recurse(lo.offsetBy((i & 4) ? half : 0, (i & 2) ? half : 0, (i & 1) ? half : 0), half,
            next, out, collectTasks, halo);
}

DensityCollect DensityBuilder::top(const ProgPtr& root) {
  DensityCollect top;
  const int S = 4096;
  auto floorDiv = [](int v, int d) { return (v >= 0 ? v / d : -((-v + d - 1) / d)) * d; };
  for (int x = floorDiv(geo.imin[0], S); x <= geo.imax[0]; x += S)
    for (int y = floorDiv(geo.imin[1], S); y <= geo.imax[1]; y += S)
      for (int z = floorDiv(geo.imin[2], S); z <= geo.imax[2]; z += S)
        recurse(Coord(x, y, z), S, root, top, true);
  return top;
}

void DensityBuilder::runTasks(DensityCollect& top, const PartPlan* part) {
  if (part) {
    // The part's tiles above the tasks, and those of its neighbours (the dilation reads
    // them); a 4096^3 tile is kept whole.
    std::vector<ValuedTile<float>> kept;
    for (const auto& t : top.tiles)
      if (t.tile.level > 2 || part->nearOwn(brickOf(t.tile.origin))) kept.push_back(t);
    top.tiles.swap(kept);
  }
  std::vector<DensityCollect> parts(top.tasks.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, top.tasks.size(), 1),
                    [&](const tbb::blocked_range<size_t>& rg) {
                      for (size_t i = rg.begin(); i != rg.end(); ++i) {
                        const Coord& lo = top.tasks[i].first;
                        const PartPlan* halo = nullptr;
                        if (part && !part->ownsBrick(lo)) {
                          if (!part->nearOwn(lo)) continue;
                          halo = part;
                        }
                        recurse(lo, kTaskSize, top.tasks[i].second, parts[i], false, halo);
                      }
                    });
  for (auto& p : parts) {
    top.leaves.insert(top.leaves.end(), std::make_move_iterator(p.leaves.begin()),
                      std::make_move_iterator(p.leaves.end()));
    top.tiles.insert(top.tiles.end(), p.tiles.begin(), p.tiles.end());
    top.intervals += p.intervals;
  }
  top.tasks.clear();
}

DensityCollect DensityBuilder::run(const ProgPtr& root) {
  DensityCollect c = top(root);
  runTasks(c);
  return c;
}

}  // namespace voxel
