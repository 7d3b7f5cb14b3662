// The density's values (density_values.h): step 3 of the voxeliser.
#include "density_values.h"

#include "fileio/grid_contract.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cfloat>
#include <cmath>

namespace voxel {

DensityValues fillDensity(DensityCollect& dc, const Geometry& geo, double delta,
                          NanTracker& nans, const Options& opt, const char* rawField) {
  const bool raw = rawField != nullptr;
  DensityValues out;
  out.tree = std::make_shared<FloatTree>(0.f);
  std::vector<FloatLeaf*> leaves(dc.leaves.size(), nullptr);
  tbb::enumerable_thread_specific<EvalCache> caches;
  std::atomic<uint64_t> evals{0}, leafIntervals{0};
  Progress progress(opt, raw ? rawField : fileio::kDensityGrid, dc.leaves.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, dc.leaves.size(), 8),
                    [&](const tbb::blocked_range<size_t>& rg) {
    EvalCache& cache = caches.local();
    float xs[512], ys[512], zs[512], o[512];
    uint16_t idx[512];
    uint64_t myEvals = 0, myIntervals = 0;
    for (size_t i = rg.begin(); i != rg.end(); ++i) {
      const Coord& org = dc.leaves[i].origin;
      size_t n = 0;
      bool full = geo.inside(org, kLeafDim);
      // Sub-boxes of 4^3 voxels where the opacity is provably 0 are not sampled.
      bool sub[8] = {true, true, true, true, true, true, true, true};
      if (dc.leaves[i].mayBeZero) {
        field::IntervalEvaluator& ie = cache.interval(dc.leaves[i].prog->prog);
        for (int q = 0; q < 8; ++q) {
          int a[3], b[3];
          Coord qlo = org.offsetBy((q & 4) ? 4 : 0, (q & 2) ? 4 : 0, (q & 1) ? 4 : 0);
          if (!geo.clip(qlo, 4, a, b)) {
            sub[q] = false;
            continue;
          }
          const field::Interval r = ie.eval(geo.box(a, b));
          sub[q] = raw ? !(r.lo >= 0 && r.hi <= 0) : r.hi > 0;
          ++myIntervals;
        }
      }
      float lc[3][8];  // the voxel centres' local coordinates along each axis
      for (int d = 0; d < 3; ++d)
        for (int k = 0; k < 8; ++k) lc[d][k] = float(geo.local(org[d] + k, d));
      for (int x = 0; x < 8; ++x)
        for (int y = 0; y < 8; ++y)
          for (int z = 0; z < 8; ++z) {
            if (!sub[((x >> 2) << 2) | ((y >> 2) << 1) | (z >> 2)]) continue;
            int cx = org[0] + x, cy = org[1] + y, cz = org[2] + z;
            if (!full && (cx < geo.imin[0] || cx > geo.imax[0] || cy < geo.imin[1] ||
                          cy > geo.imax[1] || cz < geo.imin[2] || cz > geo.imax[2]))
              continue;
            idx[n] = uint16_t((x << 6) | (y << 3) | z);
            xs[n] = lc[0][x], ys[n] = lc[1][y], zs[n] = lc[2][z];
            ++n;
          }
      field::BatchEvaluator& be = cache.get(dc.leaves[i].prog);
      size_t bad = be.eval(xs, ys, zs, o, n);
      myEvals += n;
      if (bad) nans.record(raw ? rawField : "opacity", bad, be, xs, ys, zs, n);
      FloatLeaf* leaf = nullptr;
      for (size_t j = 0; j < n; ++j) {
        float v;
        if (raw) {
          if (o[j] == 0 || std::isnan(o[j])) continue;  // NaN: reported, written as 0
          v = std::clamp(o[j], -FLT_MAX, FLT_MAX);
        } else {
          if (!(o[j] > 0)) continue;
          v = float(fileio::opacityToDensity(o[j], delta));
        }
        if (!leaf) leaf = new FloatLeaf(org, 0.f, false);
        leaf->setValueOn(idx[j], v);
      }
      leaves[i] = leaf;
      if ((i & 63) == 0) progress.add(64);
    }
    evals += myEvals;
    leafIntervals += myIntervals;
  });
  out.intervals = leafIntervals.load();
  for (auto& t : dc.tiles) out.tree->addTile(t.tile.level, t.tile.origin, t.value, true);
  for (FloatLeaf* l : leaves)
    if (l) out.tree->addLeaf(l);
  out.evaluations = evals.load();
  dc.leaves.clear();
  dc.leaves.shrink_to_fit();
  return out;
}

}  // namespace voxel
