// The voxeliser: a scene's fields -> sparse OpenVDB grids, top-down and interval-pruned.
//
// Algorithm
//  1. Geometry: voxel size h (from --res over the longest side of the bounds, or given);
//     voxel (i, j, k) is centred at world (i h, j h, k h); the index box is every voxel
//     whose cell meets the bounds. Far from the world origin (the bounds' centre farther
//     than 16 times their longest side) the fields are compiled in a local frame whose
//     origin is the voxel centre o h nearest the bounds' centre (x -> x' + o h in the
//     DAG) and every point and interval evaluation below uses local coordinates
//     (i - o) h; near the origin o = 0 and nothing changes.
//  2. Density topology, top-down: an octree over index space aligned to the VDB tree
//     (boxes of 4096, 2048, ..., 16, 8 voxels; the VDB node sizes 4096/128/8 are among
//     them). Each box of voxel centres is interval-evaluated with the opacity program
//     shortened for its parent box:
//       - opacity provably <= 0          -> nothing (never sampled);
//       - interval narrower than the tile tolerance and the box inside the index box
//                                         -> active constant tile(s) (VDB tiles at levels
//                                            1/2/3, several of them for 16..64 and
//                                            256..2048 boxes);
//       - else recurse; 8^3 boxes become leaf work items carrying the program shortened
//         for them (min/max/select branches decided over the box are dropped: a new
//         program only when it is at least 25% shorter, otherwise the parent's).
//     The boxes of 128 voxels are the parallel tasks (TBB). The number of leaves gives the
//     memory estimate; the recursion stops as soon as it exceeds the limit.
//  3. Density values: the leaves are filled in parallel with the batch evaluator (one per
//     thread and tape), 512 points per call; a voxel is active where O > 0.
//  4. Attributes: the density topology (tiles included) dilated by one voxel
//     (26-neighbourhood, tiles preserved) is the attribute support. Its tiles are
//     interval-checked for constancy (else split down to leaves); its leaves are grouped
//     by 64^3 block, the programs are shortened per block and per leaf, constant leaves
//     need no samples, and other leaves are evaluated at their active voxels only.
//  5. The grids are written atomically: temporary file in the output directory, rename
//     (vdb_write.h, shared with `vdbtools convert`).
#include "voxel/voxelizer.h"

#include "voxel/density_mapping.h"
#include "voxel/vdb_write.h"

#include "field/batch_eval.h"
#include "field/interval_eval.h"
#include "field/program.h"
#include "field/tape.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Morphology.h>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <iomanip>
#include <mutex>
#include <set>
#include <sstream>
#include <unordered_map>
#include <unistd.h>

#ifndef FIELDVOL_VERSION
#define FIELDVOL_VERSION "unknown"
#endif

namespace voxel {

namespace {

using openvdb::Coord;
using FloatTree = openvdb::FloatTree;
using FloatLeaf = FloatTree::LeafNodeType;
using Vec3Tree = openvdb::Vec3STree;
using MaskTree = openvdb::MaskTree;
using LeafMask = openvdb::util::NodeMask<3>;

constexpr int kLeafDim = 8;
constexpr int kTaskSize = 128;    // parallel tasks of the density recursion
constexpr int kBlockSize = 64;    // attribute leaves are grouped (and programs shortened) per block
constexpr double kLeafBytesFloat = sizeof(FloatLeaf) + 512 * sizeof(float);
constexpr double kApronFactor = 1.5;  // attribute leaves per density leaf (estimate)

std::string fmtDouble(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

std::string fmtBytes(double b) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  int u = 0;
  while (b >= 1024 && u < 4) {
    b /= 1024;
    ++u;
  }
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(u == 0 ? 0 : 1);
  s << b << " " << units[u];
  return s.str();
}

// A program and its tape (compiled lazily, once, by whichever thread needs it first).
struct CompiledProg {
  field::Program prog;
  std::once_flag once;
  std::unique_ptr<field::Tape> tape;
  explicit CompiledProg(field::Program p) : prog(std::move(p)) {}
  const field::Tape& getTape() {
    std::call_once(once, [this] { tape = std::make_unique<field::Tape>(field::Tape::compile(prog)); });
    return *tape;
  }
};
using ProgPtr = std::shared_ptr<CompiledProg>;

ProgPtr makeProg(field::Program p) { return std::make_shared<CompiledProg>(std::move(p)); }

// After an interval evaluation over a box: the program to use inside it.
ProgPtr maybeShorten(const field::IntervalEvaluator& ie, const ProgPtr& current, bool leafLevel) {
  if (ie.decided() == 0) return current;
  field::Program s = ie.shortened();
  if (leafLevel && s.size() * 4 > current->prog.size() * 3) return current;
  if (s.size() >= current->prog.size()) return current;
  return makeProg(std::move(s));
}

// Per-thread batch evaluators, a few tapes at a time. Slots own their program, so a
// freed program's address can never be mistaken for a live one.
struct EvalCache {
  struct Slot {
    ProgPtr prog;
    std::unique_ptr<field::BatchEvaluator> be;
  };
  Slot slots[8];
  unsigned next = 0;
  field::BatchEvaluator& get(const ProgPtr& p) {
    for (auto& s : slots)
      if (s.prog == p) return *s.be;
    Slot& s = slots[next++ % 8];
    s.be.reset();
    s.prog = p;
    s.be = std::make_unique<field::BatchEvaluator>(p->getTape());
    return *s.be;
  }
};

struct Geometry {
  double h = 1;
  int imin[3] = {0, 0, 0}, imax[3] = {0, 0, 0};
  // The local frame the fields are compiled and evaluated in: its origin is voxel
  // `o` (world o * h); (0, 0, 0) keeps the world frame (voxelizeScene: "The local frame").
  int o[3] = {0, 0, 0};
  bool isLocal() const { return o[0] != 0 || o[1] != 0 || o[2] != 0; }
  double origin(int d) const { return double(o[d]) * h; }
  // The local coordinate of voxel centre index c along axis d (exact in double; with
  // o = 0 it is c * h, the world coordinate).
  double local(int c, int d) const { return (double(c) - double(o[d])) * h; }
  // The box of voxel centres of [lo, lo + size) clipped to the index box; false if empty.
  bool clip(const Coord& lo, int size, int a[3], int b[3]) const {
    for (int d = 0; d < 3; ++d) {
      a[d] = std::max(lo[d], imin[d]);
      b[d] = std::min(lo[d] + size - 1, imax[d]);
      if (a[d] > b[d]) return false;
    }
    return true;
  }
  bool inside(const Coord& lo, int size) const {
    for (int d = 0; d < 3; ++d)
      if (lo[d] < imin[d] || lo[d] + size - 1 > imax[d]) return false;
    return true;
  }
  // The box of voxel centres a..b in the local frame.
  field::Box box(const int a[3], const int b[3]) const {
    return field::Box{{local(a[0], 0), local(a[1], 1), local(a[2], 2)},
                      {local(b[0], 0), local(b[1], 1), local(b[2], 2)}};
  }
  field::Box box(const Coord& lo, int size) const {
    int a[3] = {lo[0], lo[1], lo[2]};
    int b[3] = {lo[0] + size - 1, lo[1] + size - 1, lo[2] + size - 1};
    return box(a, b);
  }
};

// Throttled, serialised progress reporting.
class Progress {
 public:
  Progress(const Options& o, const char* stage, uint64_t total)
      : fn_(o.progress), stage_(stage), total_(total ? total : 1) {
    if (fn_) fn_(stage_, 0.0);
  }
  ~Progress() {
    if (fn_) fn_(stage_, 1.0);
  }
  void add(uint64_t n) {
    if (!fn_) return;
    uint64_t d = done_.fetch_add(n) + n;
    uint64_t step = total_ / 200 + 1;
    if (d / step != (d - n) / step) {
      std::unique_lock<std::mutex> lock(m_, std::try_to_lock);
      if (lock.owns_lock()) fn_(stage_, std::min(1.0, double(d) / double(total_)));
    }
  }

 private:
  const std::function<void(const char*, double)>& fn_;
  const char* stage_;
  uint64_t total_;
  std::atomic<uint64_t> done_{0};
  std::mutex m_;
};

// Non-finite values: counts per field and the first position (world coordinates; the
// samples are in the local frame of `geo`).
class NanTracker {
 public:
  explicit NanTracker(const Geometry& geo) {
    for (int d = 0; d < 3; ++d) origin_[d] = geo.origin(d);
  }
  void record(const std::string& field, size_t count, field::BatchEvaluator& be,
              const float* xs, const float* ys, const float* zs, size_t n) {
    std::lock_guard<std::mutex> lock(m_);
    NonFiniteReport& r = reports_[field];
    bool first = r.count == 0;
    r.field = field;
    r.count += count;
    if (!first) return;
    size_t at = 0;
    for (size_t i = 0; i < n; ++i) {
      float v;
      if (be.eval(xs + i, ys + i, zs + i, &v, 1) > 0) {
        at = i;
        break;
      }
    }
    r.x = origin_[0] + xs[at], r.y = origin_[1] + ys[at], r.z = origin_[2] + zs[at];
  }
  std::vector<NonFiniteReport> reports() const {
    std::vector<NonFiniteReport> out;
    for (auto& kv : reports_) out.push_back(kv.second);
    return out;
  }

 private:
  double origin_[3] = {0, 0, 0};
  std::mutex m_;
  std::map<std::string, NonFiniteReport> reports_;
};

// ---------------------------------------------------------------------------------------
// Density topology (step 2)

struct DensityLeafItem {
  Coord origin;
  ProgPtr prog;
  bool mayBeZero;  // the leaf's interval includes 0: prune its 4^3 sub-boxes first
};
struct TileItem {
  int level;  // 1: 8^3, 2: 128^3, 3: 4096^3
  Coord origin;
};
template <class V> struct ValuedTile {
  TileItem tile;
  V value;
};

struct DensityCollect {
  std::vector<DensityLeafItem> leaves;
  std::vector<ValuedTile<float>> tiles;
  std::vector<std::pair<Coord, ProgPtr>> tasks;  // boxes of kTaskSize
  uint64_t intervals = 0;
};

// Emits the VDB tiles that exactly cover the aligned box [lo, lo + size).
template <class F> void forEachTile(const Coord& lo, int size, F&& f) {
  int tileSize = size >= 4096 ? 4096 : size >= 128 ? 128 : 8;
  int level = tileSize == 4096 ? 3 : tileSize == 128 ? 2 : 1;
  for (int x = 0; x < size; x += tileSize)
    for (int y = 0; y < size; y += tileSize)
      for (int z = 0; z < size; z += tileSize) f(TileItem{level, lo.offsetBy(x, y, z)});
}

struct DensityBuilder {
  const Geometry& geo;
  double delta;
  double tol;
  uint64_t maxLeaves;
  std::atomic<uint64_t> leafCount{0};
  std::atomic<bool> aborted{false};

  void recurse(const Coord& lo, int size, const ProgPtr& prog, DensityCollect& out,
               bool collectTasks) {
    if (aborted.load(std::memory_order_relaxed)) return;
    int a[3], b[3];
    if (!geo.clip(lo, size, a, b)) return;
    if (collectTasks && size == kTaskSize) {
      out.tasks.emplace_back(lo, prog);
      return;
    }
    field::IntervalEvaluator ie(prog->prog);
    field::Interval r = ie.eval(geo.box(a, b));
    ++out.intervals;
    if (r.hi <= 0) return;  // provably transparent
    if (r.hi - r.lo <= tol && geo.inside(lo, size)) {
      float v = float(opacityToDensity(0.5 * (r.lo + r.hi), delta));
      if (v > 0) {
        forEachTile(lo, size, [&](const TileItem& t) { out.tiles.push_back({t, v}); });
        return;
      }
    }
    ProgPtr next = maybeShorten(ie, prog, size == kLeafDim);
    if (size == kLeafDim) {
      out.leaves.push_back({lo, next, r.lo <= 0});
      if (leafCount.fetch_add(1, std::memory_order_relaxed) + 1 > maxLeaves) aborted = true;
      return;
    }
    int half = size / 2;
    for (int i = 0; i < 8; ++i)
      recurse(lo.offsetBy((i & 4) ? half : 0, (i & 2) ? half : 0, (i & 1) ? half : 0), half,
              next, out, collectTasks);
  }

  // The whole topology: serial above kTaskSize, parallel below.
  DensityCollect run(const ProgPtr& root) {
    DensityCollect top;
    const int S = 4096;
    auto floorDiv = [](int v, int d) { return (v >= 0 ? v / d : -((-v + d - 1) / d)) * d; };
    for (int x = floorDiv(geo.imin[0], S); x <= geo.imax[0]; x += S)
      for (int y = floorDiv(geo.imin[1], S); y <= geo.imax[1]; y += S)
        for (int z = floorDiv(geo.imin[2], S); z <= geo.imax[2]; z += S)
          recurse(Coord(x, y, z), S, root, top, true);
    std::vector<DensityCollect> parts(top.tasks.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, top.tasks.size(), 1),
                      [&](const tbb::blocked_range<size_t>& rg) {
                        for (size_t i = rg.begin(); i != rg.end(); ++i)
                          recurse(top.tasks[i].first, kTaskSize, top.tasks[i].second, parts[i],
                                  false);
                      });
    for (auto& p : parts) {
      top.leaves.insert(top.leaves.end(), std::make_move_iterator(p.leaves.begin()),
                        std::make_move_iterator(p.leaves.end()));
      top.tiles.insert(top.tiles.end(), p.tiles.begin(), p.tiles.end());
      top.intervals += p.intervals;
    }
    top.tasks.clear();
    return top;
  }
};

// ---------------------------------------------------------------------------------------
// Attributes (step 4)

struct AttrSpec {
  std::string name;                 // grid name
  std::vector<std::string> fields;  // component field names (for messages)
  std::vector<field::NodeId> nodes; // kNoNode: constant component
  std::vector<ProgPtr> progs;       // compiled from `nodes` in the local frame; null: constant
  std::vector<float> constants;     // value of constant components
};

template <class V> V packValue(const float* c);
template <> float packValue<float>(const float* c) { return c[0]; }
template <> openvdb::Vec3s packValue<openvdb::Vec3s>(const float* c) {
  return openvdb::Vec3s(c[0], c[1], c[2]);
}

struct AttrLeafItem {
  Coord origin;
  LeafMask mask;
};

template <class TreeT>
struct AttrResult {
  typename TreeT::Ptr tree;
  uint64_t evaluations = 0;  // point evaluations (summed over components / K)
  uint64_t intervals = 0;
};

template <class TreeT>
AttrResult<TreeT> buildAttribute(const AttrSpec& spec, const MaskTree& mask, const Geometry& geo,
                                 double tol, NanTracker& nans, const Options& opt) {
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

  std::vector<LeafT*> leaves(items.size(), nullptr);
  tbb::enumerable_thread_specific<EvalCache> caches;
  std::atomic<uint64_t> evals{0}, intervals{0};
  Progress progress(opt, spec.name.c_str(), items.size());

  tbb::parallel_for(tbb::blocked_range<size_t>(0, groupStart.size() - 1, 1),
                    [&](const tbb::blocked_range<size_t>& rg) {
    EvalCache& cache = caches.local();
    float xs[512], ys[512], zs[512], out[3][512];
    uint16_t idx[512];
    uint64_t myEvals = 0, myIntervals = 0;
    for (size_t g = rg.begin(); g != rg.end(); ++g) {
      Coord block = blockOf(items[groupStart[g]].origin);
      std::vector<ProgPtr> blockProgs(K);
      for (size_t k = 0; k < K; ++k) {
        if (!spec.progs[k]) continue;
        field::IntervalEvaluator ie(spec.progs[k]->prog);
        ie.eval(geo.box(block, kBlockSize));
        ++myIntervals;
        blockProgs[k] = maybeShorten(ie, spec.progs[k], false);
      }
      for (size_t i = groupStart[g]; i < groupStart[g + 1]; ++i) {
        const AttrLeafItem& item = items[i];
        size_t n = 0;
        for (auto on = item.mask.beginOn(); on; ++on) {
          Coord c = LeafT::offsetToLocalCoord(on.pos()) + item.origin;
          idx[n] = uint16_t(on.pos());
          xs[n] = float(geo.local(c[0], 0)), ys[n] = float(geo.local(c[1], 1)),
          zs[n] = float(geo.local(c[2], 2));
          ++n;
        }
        if (n == 0) continue;
        for (size_t k = 0; k < K; ++k) {
          float cval = spec.constants[k];
          ProgPtr p = blockProgs[k];
          if (p) {
            field::IntervalEvaluator ie(p->prog);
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
        for (size_t j = 0; j < n; ++j) {
          float c[3] = {out[0][j], K > 1 ? out[1][j] : 0.f, K > 2 ? out[2][j] : 0.f};
          leaf->setValueOn(idx[j], packValue<V>(c));
        }
        leaves[i] = leaf;
      }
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

uint64_t defaultMemoryLimit() {
  long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return uint64_t(4) << 30;
  return uint64_t(pages) * uint64_t(page) / 2;
}

// ---------------------------------------------------------------------------------------
// Bounds by interval analysis

struct BoundsPass {
  field::IntervalEvaluator& ie;
  int maxDepth;
  uint64_t budget;
  uint64_t cells = 0;
  bool found = false;
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  BoundsPass(field::IntervalEvaluator& e, int depth, uint64_t b) : ie(e), maxDepth(depth), budget(b) {}

  void run(const double a[3], const double b[3], int depth) {
    field::Interval r = ie.eval(field::Box{{a[0], a[1], a[2]}, {b[0], b[1], b[2]}});
    ++cells;
    if (r.hi <= 0) return;
    if (depth == maxDepth || cells > budget) {
      for (int d = 0; d < 3; ++d) {
        lo[d] = found ? std::min(lo[d], a[d]) : a[d];
        hi[d] = found ? std::max(hi[d], b[d]) : b[d];
      }
      found = true;
      return;
    }
    double m[3] = {0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])};
    for (int i = 0; i < 8; ++i) {
      double ca[3], cb[3];
      for (int d = 0; d < 3; ++d) {
        bool upper = (i >> d) & 1;
        ca[d] = upper ? m[d] : a[d];
        cb[d] = upper ? b[d] : m[d];
      }
      run(ca, cb, depth + 1);
    }
  }
};

std::string boundsString(const double lo[3], const double hi[3]) {
  std::ostringstream s;
  s << "(" << lo[0] << ", " << lo[1] << ", " << lo[2] << ") - (" << hi[0] << ", " << hi[1]
    << ", " << hi[2] << ")";
  return s.str();
}

struct Plan {
  std::string name;
  enum Kind { Density, Float, Color } kind;
  AttrSpec spec;
};

}  // namespace

// ---------------------------------------------------------------------------------------

// Grids of the opacity each class of rays sees, written when the scene has effect flags
// (docs/scene-language.md, "Effect flags"); `density` then holds what any class sees.
const char* const kViewGrids[field::kNumRayClasses] = {"density_primary", "density_secondary",
                                                       "density_shadow"};

namespace {
int viewGridIndex(const std::string& name) {
  for (int c = 0; c < field::kNumRayClasses; ++c)
    if (name == kViewGrids[c]) return c;
  return -1;
}
}  // namespace

std::vector<std::string> availableFields(const field::Scene& scene) {
  std::vector<std::string> out{"density"};
  if (scene.root.hasViews()) {  // the views that differ from what any class sees
    const field::NodeId any = scene.root.anyView(*scene.dag);
    for (int c = 0; c < field::kNumRayClasses; ++c)
      if (scene.root.view(field::RayClass(c)) != any) out.push_back(kViewGrids[c]);
  }
  const auto& attrs = scene.root.attributes;
  if (attrs.count("red") || attrs.count("green") || attrs.count("blue")) out.push_back("color");
  for (auto& kv : attrs)
    if (kv.first != "red" && kv.first != "green" && kv.first != "blue") out.push_back(kv.first);
  return out;
}

bool deriveBounds(const field::Scene& scene, double lo[3], double hi[3]) {
  if (!scene.dag || scene.root.opacity == field::kNoNode)
    throw VoxelizeError("the scene has no object to voxelise");
  field::Program prog = field::Program::compile(*scene.dag, scene.root.anyView(*scene.dag));
  field::IntervalEvaluator ie(prog);
  const double L = 1e4;
  double a[3] = {-L, -L, -L}, b[3] = {L, L, L};
  for (int pass = 0; pass < 4; ++pass) {
    BoundsPass bp{ie, pass == 0 ? 10 : 7, 300000};
    bp.run(a, b, 0);
    if (!bp.found) {
      if (pass == 0) return false;
      break;  // cannot happen (the previous box had non-zero cells); keep it
    }
    if (pass == 0) {
      double cell = 2 * L / 1024;
      for (int d = 0; d < 3; ++d)
        if (bp.lo[d] <= -L + 0.5 * cell || bp.hi[d] >= L - 0.5 * cell)
          throw VoxelizeError(
              "the scene's opacity is not provably zero outside a finite box (it may be "
              "non-zero beyond |coordinate| = 1e4); give --bounds x0,y0,z0,x1,y1,z1 or "
              "`render { bounds = (...) }` in the scene");
    }
    double shrink = 0;
    for (int d = 0; d < 3; ++d) {
      shrink = std::max(shrink, (b[d] - a[d]) - (bp.hi[d] - bp.lo[d]));
      a[d] = bp.lo[d];
      b[d] = bp.hi[d];
    }
    double size = std::max({b[0] - a[0], b[1] - a[1], b[2] - a[2]});
    if (pass > 0 && shrink < 0.01 * size) break;
  }
  for (int d = 0; d < 3; ++d) lo[d] = a[d], hi[d] = b[d];
  return true;
}

Stats voxelizeScene(const field::Scene& scene, const Options& opt, const std::string& outPath) {
  auto t0 = std::chrono::steady_clock::now();
  openvdb::initialize();
  Stats st;
  if (!scene.dag || scene.root.opacity == field::kNoNode)
    throw VoxelizeError("the scene has no object to voxelise");
  const double delta = scene.render.samplingDistance;
  if (!(delta > 0) || !std::isfinite(delta))
    throw VoxelizeError("the scene's sampling_distance must be positive, got " + fmtDouble(delta));
  if (opt.voxelSize == 0 && opt.resolution <= 0)
    throw VoxelizeError("resolution must be a positive number of voxels, got " +
                        std::to_string(opt.resolution));
  if (opt.voxelSize < 0 || !std::isfinite(opt.voxelSize))
    throw VoxelizeError("voxel size must be positive, got " + fmtDouble(opt.voxelSize));
  if (!(opt.tileTolerance >= 0))
    throw VoxelizeError("tile tolerance must be >= 0");

  // Fields to write.
  const auto& attrs = scene.root.attributes;
  std::vector<std::string> avail = availableFields(scene);
  std::vector<std::string> wanted = opt.fields.empty() ? avail : opt.fields;
  std::vector<Plan> plans;
  bool writeDensity = false;
  std::set<std::string> seen;
  for (std::string f : wanted) {
    if (f == "opacity") f = "density";
    if (!seen.insert(f).second) continue;
    bool ok = std::find(avail.begin(), avail.end(), f) != avail.end() ||
              ((f == "red" || f == "green" || f == "blue") && attrs.count(f));
    if (!ok) {
      std::string list;
      for (auto& a : avail) list += (list.empty() ? "" : ", ") + a;
      std::string why = f == "color" ? " (the scene sets none of red, green, blue)"
                                     : " (the scene does not set it)";
      throw VoxelizeError("unknown field '" + f + "' in --fields" + why + "; available: " + list);
    }
    Plan p;
    p.name = f;
    if (f == "density") {
      writeDensity = true;
      p.kind = Plan::Density;
    } else if (f == "color") {
      p.kind = Plan::Color;
      for (const char* c : {"red", "green", "blue"}) {
        p.spec.fields.push_back(c);
        auto it = attrs.find(c);
        p.spec.nodes.push_back(it == attrs.end() ? field::kNoNode : it->second);
        p.spec.constants.push_back(float(field::attributeDefault(c)));
      }
    } else if (int v = viewGridIndex(f); v >= 0) {
      // sigma of one class's view, as an expression: -ln(1 - clamp(O, 0, cap)) / Delta
      // (opacityToDensity), sampled on the density support like an attribute.
      field::Dag& d = *scene.dag;
      field::NodeId O = d.clamp(scene.root.view(field::RayClass(v)), d.constant(0),
                                d.constant(kMaxOpacity));
      p.kind = Plan::Float;
      p.spec.fields.push_back(f);
      p.spec.nodes.push_back(
          d.div(d.neg(d.make(field::Op::Log, d.sub(d.constant(1), O))), d.constant(delta)));
      p.spec.constants.push_back(0.f);
    } else {
      p.kind = Plan::Float;
      p.spec.fields.push_back(f);
      p.spec.nodes.push_back(attrs.at(f));
      p.spec.constants.push_back(float(field::attributeDefault(f)));
    }
    p.spec.name = f;
    plans.push_back(std::move(p));
  }
  (void)writeDensity;

  // Bounds.
  double lo[3], hi[3];
  bool empty = false;
  if (opt.hasBounds) {
    for (int d = 0; d < 3; ++d) lo[d] = opt.boundsMin[d], hi[d] = opt.boundsMax[d];
  } else if (scene.render.hasBounds) {
    lo[0] = scene.render.boundsMin.x, lo[1] = scene.render.boundsMin.y, lo[2] = scene.render.boundsMin.z;
    hi[0] = scene.render.boundsMax.x, hi[1] = scene.render.boundsMax.y, hi[2] = scene.render.boundsMax.z;
  } else if (!deriveBounds(scene, lo, hi)) {
    empty = true;  // opacity provably 0 everywhere: an empty (valid) file
    for (int d = 0; d < 3; ++d) lo[d] = -1, hi[d] = 1;
  }
  for (int d = 0; d < 3; ++d) {
    if (!std::isfinite(lo[d]) || !std::isfinite(hi[d]) || !(lo[d] < hi[d]) ||
        std::fabs(lo[d]) > 1e9 || std::fabs(hi[d]) > 1e9)
      throw VoxelizeError("bad bounds " + boundsString(lo, hi) +
                          ": need finite x0 < x1, y0 < y1, z0 < z1 within +-1e9");
  }
  double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});

  if (!opt.skipWrite) {
    try {
      checkVdbWritable(outPath);
    } catch (const std::runtime_error& e) {
      throw VoxelizeError(e.what());
    }
  }

  uint64_t limit = opt.maxMemoryBytes ? opt.maxMemoryBytes : defaultMemoryLimit();
  double attrLeafBytes = 0;
  for (auto& p : plans)
    if (p.kind != Plan::Density)
      attrLeafBytes += kApronFactor * (p.kind == Plan::Color ? sizeof(Vec3Tree::LeafNodeType) + 512 * 12.0
                                                             : kLeafBytesFloat);
  double perLeaf = kLeafBytesFloat + attrLeafBytes + sizeof(DensityLeafItem) + 64;

  std::unique_ptr<tbb::global_control> gc;
  if (opt.threads > 0)
    gc = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                               size_t(opt.threads));

  // The local frame: when the bounds' centre lies farther from the world origin than 16
  // times their longest side (the rule of render::localFrameOrigin), the fields are
  // compiled with x -> x' + ox (etc.) and evaluated at x' = x - ox, where (ox, oy, oz) is
  // the voxel centre nearest the bounds' centre: float coordinates around 1e5 are 0.008
  // apart, local ones keep the object's detail. Constant offsets fold in double in the
  // DAG ((x' + ox) - c = x' + (ox - c)). Otherwise the world frame is kept, and with it
  // exactly the programs and sample coordinates of an object near the origin.
  bool farAway = false;
  {
    double far = 0;
    for (int d = 0; d < 3; ++d) far = std::max(far, std::fabs(0.5 * (lo[d] + hi[d])));
    farAway = far > 16 * extent;
  }
  auto geometryFor = [&](double h) {
    Geometry g;
    g.h = h;
    for (int d = 0; d < 3; ++d) {
      double a = std::floor(lo[d] / h + 0.5), b = std::ceil(hi[d] / h - 0.5);
      if (std::fabs(a) > (1 << 30) || std::fabs(b) > (1 << 30))
        throw VoxelizeError("voxel size " + fmtDouble(h) + " is too small for the bounds " +
                            boundsString(lo, hi) + " (index coordinates beyond 2^30)");
      g.imin[d] = int(a);
      g.imax[d] = std::max(int(a), int(b));
      if (farAway)
        g.o[d] = std::clamp(int(std::lround(0.5 * (lo[d] + hi[d]) / h)), g.imin[d], g.imax[d]);
    }
    return g;
  };
  // A field compiled in g's local frame; `memo` is shared by the fields of one frame.
  auto compileIn = [&](const Geometry& g, std::unordered_map<field::NodeId, field::NodeId>& memo,
                       field::NodeId node) {
    field::Dag& dag = *scene.dag;
    if (g.isLocal())
      node = dag.substitute(node, dag.add(dag.x(), dag.constant(g.origin(0))),
                            dag.add(dag.y(), dag.constant(g.origin(1))),
                            dag.add(dag.z(), dag.constant(g.origin(2))), memo);
    return makeProg(field::Program::compile(dag, node));
  };
  double h = opt.voxelSize > 0 ? opt.voxelSize : extent / opt.resolution;
  if (!(h > 0) || !std::isfinite(h)) throw VoxelizeError("bad voxel size " + fmtDouble(h));
  Geometry geo = geometryFor(h);
  std::unordered_map<field::NodeId, field::NodeId> localMemo;
  // The density support: where any class of rays sees matter (the opacity itself for a
  // scene without effect flags).
  const field::NodeId supportOpacity = scene.root.anyView(*scene.dag);
  ProgPtr opacity = compileIn(geo, localMemo, supportOpacity);
  for (auto& p : plans)
    for (field::NodeId n : p.spec.nodes)
      p.spec.progs.push_back(n == field::kNoNode ? nullptr : compileIn(geo, localMemo, n));

  // Step 2: density topology, with the memory check.
  DensityCollect dc;
  {
    auto runTopology = [&](const Geometry& g, uint64_t maxLeaves, bool& aborted, uint64_t& leaves) {
      DensityBuilder db{g, delta, opt.tileTolerance, maxLeaves};
      ProgPtr prog = opacity;
      if (g.o[0] != geo.o[0] || g.o[1] != geo.o[1] || g.o[2] != geo.o[2]) {
        std::unordered_map<field::NodeId, field::NodeId> memo;  // another lattice, another frame
        prog = compileIn(g, memo, supportOpacity);
      }
      DensityCollect c = db.run(prog);
      aborted = db.aborted.load();
      leaves = db.leafCount.load();
      return c;
    };
    uint64_t maxLeaves = uint64_t(double(limit) / perLeaf);
    bool aborted = false;
    uint64_t leaves = 0;
    if (opt.progress) opt.progress("topology", 0.0);
    if (!empty) dc = runTopology(geo, maxLeaves, aborted, leaves);
    if (opt.progress) opt.progress("topology", 1.0);
    st.estimatedBytes = uint64_t(double(leaves) * perLeaf);
    if (aborted) {
      // Find a resolution that fits (verified), scaling as the volume would.
      double est = double(leaves) * perLeaf;
      double res = extent / h;
      std::string suggestion;
      // `est` is only a lower bound while the recursion aborts: shrink by at least 30%.
      for (int iter = 0; iter < 24 && suggestion.empty(); ++iter) {
        res = std::floor(res * std::min(0.7, 0.9 * std::cbrt(double(limit) / est)));
        if (res < 1) break;
        Geometry g2 = geometryFor(extent / res);
        bool ab2 = false;
        uint64_t l2 = 0;
        dc = runTopology(g2, maxLeaves, ab2, l2);
        est = std::max(double(l2) * perLeaf, 1.0);
        if (!ab2)
          suggestion = "--res " + std::to_string(int(res)) + " (voxel size " +
                       fmtDouble(extent / res) + ", about " + fmtBytes(est) + ")";
      }
      throw VoxelizeError("voxelising at voxel size " + fmtDouble(h) + " needs more than " +
                          fmtBytes(double(leaves) * perLeaf) + ", over the memory limit of " +
                          fmtBytes(double(limit)) + " (--max-memory)" +
                          (suggestion.empty() ? std::string() : "; a resolution that fits: " + suggestion));
    }
  }
  st.intervalEvaluations += dc.intervals;

  // Step 3: density values.
  NanTracker nans(geo);
  auto density = std::make_shared<FloatTree>(0.f);
  uint64_t densityEvals = 0;
  {
    std::vector<FloatLeaf*> leaves(dc.leaves.size(), nullptr);
    tbb::enumerable_thread_specific<EvalCache> caches;
    std::atomic<uint64_t> evals{0}, leafIntervals{0};
    Progress progress(opt, "density", dc.leaves.size());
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
          field::IntervalEvaluator ie(dc.leaves[i].prog->prog);
          for (int q = 0; q < 8; ++q) {
            int a[3], b[3];
            Coord qlo = org.offsetBy((q & 4) ? 4 : 0, (q & 2) ? 4 : 0, (q & 1) ? 4 : 0);
            if (!geo.clip(qlo, 4, a, b)) {
              sub[q] = false;
              continue;
            }
            sub[q] = ie.eval(geo.box(a, b)).hi > 0;
            ++myIntervals;
          }
        }
        for (int x = 0; x < 8; ++x)
          for (int y = 0; y < 8; ++y)
            for (int z = 0; z < 8; ++z) {
              if (!sub[((x >> 2) << 2) | ((y >> 2) << 1) | (z >> 2)]) continue;
              int cx = org[0] + x, cy = org[1] + y, cz = org[2] + z;
              if (!full && (cx < geo.imin[0] || cx > geo.imax[0] || cy < geo.imin[1] ||
                            cy > geo.imax[1] || cz < geo.imin[2] || cz > geo.imax[2]))
                continue;
              idx[n] = uint16_t((x << 6) | (y << 3) | z);
              xs[n] = float(geo.local(cx, 0)), ys[n] = float(geo.local(cy, 1)),
              zs[n] = float(geo.local(cz, 2));
              ++n;
            }
        field::BatchEvaluator& be = cache.get(dc.leaves[i].prog);
        size_t bad = be.eval(xs, ys, zs, o, n);
        myEvals += n;
        if (bad) nans.record("opacity", bad, be, xs, ys, zs, n);
        FloatLeaf* leaf = nullptr;
        for (size_t j = 0; j < n; ++j) {
          if (!(o[j] > 0)) continue;
          if (!leaf) leaf = new FloatLeaf(org, 0.f, false);
          leaf->setValueOn(idx[j], float(opacityToDensity(o[j], delta)));
        }
        leaves[i] = leaf;
        if ((i & 63) == 0) progress.add(64);
      }
      evals += myEvals;
      leafIntervals += myIntervals;
    });
    st.intervalEvaluations += leafIntervals.load();
    for (auto& t : dc.tiles) density->addTile(t.tile.level, t.tile.origin, t.value, true);
    for (FloatLeaf* l : leaves)
      if (l) density->addLeaf(l);
    densityEvals = evals.load();
    dc.leaves.clear();
    dc.leaves.shrink_to_fit();
  }

  // Step 4: attributes on the dilated support.
  auto xform = openvdb::math::Transform::createLinearTransform(geo.h);
  openvdb::GridPtrVec grids;
  std::vector<GridStats> gstats;
  std::unique_ptr<MaskTree> support;
  for (auto& p : plans) {
    GridStats gs;
    gs.name = p.name;
    openvdb::GridBase::Ptr grid;
    if (p.kind == Plan::Density) {
      auto g = openvdb::FloatGrid::create(density);
      g->setGridClass(openvdb::GRID_FOG_VOLUME);
      gs.type = "float";
      gs.evaluations = densityEvals;
      grid = g;
    } else {
      if (!support) {
        support = std::make_unique<MaskTree>(false);
        support->topologyUnion(*density);
        openvdb::tools::dilateActiveValues(*support, 1, openvdb::tools::NN_FACE_EDGE_VERTEX,
                                           openvdb::tools::PRESERVE_TILES);
      }
      if (p.kind == Plan::Color) {
        auto r = buildAttribute<Vec3Tree>(p.spec, *support, geo, opt.tileTolerance, nans, opt);
        auto g = openvdb::Vec3SGrid::create(r.tree);
        g->setVectorType(openvdb::VEC_INVARIANT);
        gs.type = "vec3s";
        gs.evaluations = r.evaluations;
        st.intervalEvaluations += r.intervals;
        grid = g;
      } else {
        auto r = buildAttribute<FloatTree>(p.spec, *support, geo, opt.tileTolerance, nans, opt);
        auto g = openvdb::FloatGrid::create(r.tree);
        gs.type = "float";
        gs.evaluations = r.evaluations;
        st.intervalEvaluations += r.intervals;
        grid = g;
      }
    }
    grid->setName(p.name);
    grid->setTransform(xform);
    grid->setSaveFloatAsHalf(opt.half);
    gs.activeVoxels = grid->activeVoxelCount();
    gs.memoryBytes = grid->memUsage();
    grid->apply<openvdb::GridTypes>([&](auto& g) {
      gs.activeTiles = g.tree().activeTileCount();
      gs.leaves = g.tree().leafCount();
    });
    grids.push_back(grid);
    gstats.push_back(gs);
  }
  support.reset();

  // Non-finite values.
  st.nonFinite = nans.reports();
  for (auto& r : st.nonFinite)
    r.replacement = "NaN written as 0, +inf as 3.40282e+38 (FLT_MAX), -inf as -3.40282e+38";
  if (!st.nonFinite.empty() && !opt.allowNonFinite) {
    std::ostringstream m;
    m << "non-finite values (NaN or infinity) produced by the scene's expressions:";
    for (auto& r : st.nonFinite)
      m << "\n  field '" << r.field << "': " << r.count << " value(s), e.g. at (" << r.x << ", "
        << r.y << ", " << r.z << "); they would be written as: " << r.replacement;
    m << "\n  (fix the expression, or pass --allow-nonfinite to write the replacements)";
    throw VoxelizeError(m.str());
  }

  // Metadata.
  int resolution = int(std::lround(extent / geo.h));
  openvdb::MetaMap meta;
  std::string creator = std::string("fieldvol voxelize ") + FIELDVOL_VERSION;
  std::string params;
  for (auto& kv : scene.params) params += (params.empty() ? "" : " ") + kv.first + "=" + fmtDouble(kv.second);
  meta.insertMeta("creator", openvdb::StringMetadata(creator));
  meta.insertMeta("fieldvol_scene", openvdb::StringMetadata(scene.path));
  meta.insertMeta("fieldvol_params", openvdb::StringMetadata(params));
  for (auto& kv : scene.params)
    meta.insertMeta("fieldvol_param_" + kv.first, openvdb::DoubleMetadata(kv.second));
  meta.insertMeta("fieldvol_sampling_distance", openvdb::DoubleMetadata(delta));
  meta.insertMeta("fieldvol_opacity_mapping", openvdb::StringMetadata(opacityMappingDescription()));
  meta.insertMeta("fieldvol_max_opacity", openvdb::DoubleMetadata(kMaxOpacity));
  meta.insertMeta("fieldvol_max_density", openvdb::DoubleMetadata(maxDensity(delta)));
  meta.insertMeta("fieldvol_resolution", openvdb::Int32Metadata(resolution));
  meta.insertMeta("fieldvol_voxel_size", openvdb::DoubleMetadata(geo.h));
  meta.insertMeta("fieldvol_bounds_min", openvdb::Vec3DMetadata(openvdb::Vec3d(lo[0], lo[1], lo[2])));
  meta.insertMeta("fieldvol_bounds_max", openvdb::Vec3DMetadata(openvdb::Vec3d(hi[0], hi[1], hi[2])));
  meta.insertMeta("fieldvol_voxel_centres",
                  openvdb::StringMetadata("voxel (i,j,k) is centred at world (i,j,k)*voxel_size"));
  for (auto& g : grids) {
    g->setCreator(creator);
    for (auto it = meta.beginMeta(); it != meta.endMeta(); ++it)
      if (it->first != "creator") g->insertMeta(it->first, *it->second);
  }

  // Step 5.
  if (!opt.skipWrite) {
    try {
      writeVdbAtomically(grids, meta, outPath);
    } catch (const std::runtime_error& e) {
      throw VoxelizeError(e.what());
    }
  }

  st.grids = gstats;
  for (auto& g : gstats) {
    st.activeVoxels += g.activeVoxels;
    st.activeTiles += g.activeTiles;
    st.memoryBytes += g.memoryBytes;
    st.fieldEvaluations += g.evaluations;
  }
  if (std::none_of(gstats.begin(), gstats.end(), [](const GridStats& g) { return g.name == "density"; }))
    st.fieldEvaluations += densityEvals;
  uint64_t densityActive = density->activeVoxelCount();
  st.evaluationsPerActiveVoxel = st.activeVoxels ? double(st.fieldEvaluations) / double(st.activeVoxels) : 0;
  st.densityEvaluationsPerActiveVoxel = densityActive ? double(densityEvals) / double(densityActive) : 0;
  st.voxelSize = geo.h;
  st.resolution = resolution;
  for (int d = 0; d < 3; ++d) {
    st.boundsMin[d] = lo[d], st.boundsMax[d] = hi[d];
    st.indexMin[d] = geo.imin[d], st.indexMax[d] = geo.imax[d];
    st.localOrigin[d] = geo.origin(d);
  }
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return st;
}

std::string formatSummary(const Stats& st) {
  std::ostringstream s;
  s << "grids written: " << st.grids.size() << "\n";
  for (auto& g : st.grids)
    s << "  " << g.name << " (" << g.type << "): " << g.activeVoxels << " active voxels, "
      << g.activeTiles << " tiles, " << g.leaves << " leaves, " << fmtBytes(double(g.memoryBytes))
      << ", " << g.evaluations << " evaluations\n";
  if (st.localOrigin[0] != 0 || st.localOrigin[1] != 0 || st.localOrigin[2] != 0)
    s << "local frame: fields evaluated relative to (" << std::setprecision(12)
      << st.localOrigin[0] << ", " << st.localOrigin[1] << ", " << st.localOrigin[2]
      << std::setprecision(6) << ") (far from the world origin)\n";
  s << "resolution: " << st.resolution << " (voxel size " << fmtDouble(st.voxelSize) << ", bounds "
    << boundsString(st.boundsMin, st.boundsMax) << ")\n";
  s << "active voxels: " << st.activeVoxels << ", active tiles: " << st.activeTiles << "\n";
  s << "memory: " << fmtBytes(double(st.memoryBytes)) << " (estimated beforehand: "
    << fmtBytes(double(st.estimatedBytes)) << ")\n";
  s.setf(std::ios::fixed);
  s.precision(3);
  s << "time: " << st.seconds << " s\n";
  s << "field evaluations: " << st.fieldEvaluations << " (" << st.evaluationsPerActiveVoxel
    << " per active voxel; density " << st.densityEvaluationsPerActiveVoxel << "), "
    << st.intervalEvaluations << " interval evaluations\n";
  for (auto& r : st.nonFinite)
    s << "warning: field '" << r.field << "' produced " << r.count
      << " non-finite values, e.g. at (" << r.x << ", " << r.y << ", " << r.z << "); "
      << r.replacement << "\n";
  return s.str();
}

}  // namespace voxel
