#include "field/region_programs.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>

namespace field {

RegionPrograms::RegionPrograms(const Program& program, const Box& box, int depth,
                               const RegionPrograms* support, Queries queries,
                               size_t maxInstructions)
    : core_(box), depth_(std::clamp(depth, 0, kMaxDepth)), boxes_(queries == Queries::PointsAndBoxes) {
  for (int a = 0; a < 3; ++a) {  // the root's loose box: `box` is its core
    const double e = kLoose * (box.hi[a] - box.lo[a]);
    box_.lo[a] = box.lo[a] - e;
    box_.hi[a] = box.hi[a] + e;
  }
  for (int a = 0; a < 3; ++a) {  // the root's core, as find() computed it per call
    rootSize_[a] = (box_.hi[a] - box_.lo[a]) / (1 + 2 * kLoose);
    rootLo_[a] = box_.lo[a] + kLoose * rootSize_[a];
  }
  nodes_.push_back({std::make_shared<Region>(program), -1});
  // Per thread: an interval evaluator, bound to each node's parent program in turn.
  tbb::enumerable_thread_specific<IntervalEvaluator> evaluators(program);
  // Breadth-first, a level at a time, while the programs stored stay in the budget.
  const size_t budget = kBudgetFactor * program.size() + kBudgetExtra;
  const size_t cap = std::min(maxInstructions, kBudgetMax);
  size_t stored = program.size(), levelStored = 0;  // (all levels; this level's)
  struct Item {
    int32_t node, supportNode;
    Box box;
  };
  std::vector<Item> level{{0, 0, box_}}, next;
  std::vector<int32_t> parents;  // the nodes split into this level (for Queries::Points)
  // A level's evaluations and shortenings, in parallel (they read the parents' programs
  // only), then, in order, what they decide: the same octree for any thread count.
  struct Outcome {
    Interval r;
    std::shared_ptr<Region> shortened;  // null: the node keeps its parent's program
  };
  std::vector<Outcome> outcomes;
  for (int l = 0; !level.empty(); ++l) {
    next.clear();
    outcomes.assign(level.size(), Outcome{});
    tbb::parallel_for(tbb::blocked_range<size_t>(0, level.size(), 16),
                      [&](const tbb::blocked_range<size_t>& rg) {
      IntervalEvaluator& ie = evaluators.local();
      for (size_t k = rg.begin(); k != rg.end(); ++k) {
        const Program& parent = nodes_[level[k].node].region->program;
        ie.bind(parent);
        outcomes[k].r = ie.eval(level[k].box);
        if (ie.decided() > 0) {
          Program s = ie.shortened();
          if (s.size() * 10 < parent.size() * 9)
            outcomes[k].shortened = std::make_shared<Region>(std::move(s));
        }
      }
    });
    // Points only: the programs of the nodes this level came from are no longer needed
    // (a child that shares its parent's region keeps it alive).
    if (!boxes_)
      for (int32_t p : parents)
        if (p != 0) nodes_[size_t(p)].region.reset();
    parents.clear();
    levelStored = 0;
    for (size_t k = 0; k < level.size(); ++k) {
      const Item& it = level[k];
      Node& n = nodes_[it.node];
      const Interval r = outcomes[k].r;
      if (outcomes[k].shortened) {
        stored += outcomes[k].shortened->program.size();
        levelStored += outcomes[k].shortened->program.size();
        n.region = std::move(outcomes[k].shortened);
      }
      // Without a support the field is an opacity: where it is provably 0 nothing is asked.
      const bool split = support ? support->nodes_[it.supportNode].firstChild >= 0 : r.hi > 0;
      if (l == depth_ || n.region->program.isConstant() || !split) continue;
      const int32_t first = int32_t(nodes_.size());
      nodes_[it.node].firstChild = first;
      parents.push_back(it.node);
      const std::shared_ptr<Region> shared = nodes_[it.node].region;
      for (int i = 0; i < 8; ++i) {
        nodes_.push_back({shared, -1});
        next.push_back({first + int32_t(i),
                        support ? support->nodes_[it.supportNode].firstChild + i : 0,
                        looseChild(it.box, i)});
      }
    }
    if (stored > budget || stored + kGrowth * levelStored > cap) {
      // this level's programs are the last: no deeper level
      for (Node& n : nodes_)
        if (n.firstChild >= 0 && n.firstChild >= int32_t(nodes_.size()) - int32_t(next.size()))
          n.firstChild = -1;
      nodes_.resize(nodes_.size() - next.size());
      break;
    }
    level.swap(next);
  }
  stored_ = stored;
  // Tapes for the regions of the leaves and the root (at() reaches a leaf, or the root for
  // a point outside the box).
  std::vector<Region*> toCompile;  // each region once (nodes share their parent's)
  for (Node& n : nodes_) {
    if ((n.firstChild >= 0 && &n != &nodes_[0]) || !n.region || n.region->tape) continue;
    n.region->tape = std::make_unique<Tape>();  // (placeholder: compiled below)
    toCompile.push_back(n.region.get());
    if (n.firstChild >= 0) continue;
    meanLeafSize_ += double(n.region->program.size());
    ++leaves_;
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, toCompile.size(), 16),
                    [&](const tbb::blocked_range<size_t>& rg) {
    for (size_t k = rg.begin(); k != rg.end(); ++k)
      *toCompile[k]->tape = Tape::compile(toCompile[k]->program);
  });
  if (!boxes_) {  // the leaves' programs too (the root's stays: find() gives it)
    for (Node& n : nodes_)
      if (n.firstChild < 0 && n.region && n.region != nodes_[0].region) n.region->program = Program();
  }
  if (leaves_) meanLeafSize_ /= double(leaves_);
  // Per node: its parent, level and cell at that level (find() walks up from a leaf).
  // Nodes are stored breadth-first, so a parent comes before its children.
  nodeUp_.assign(nodes_.size(), NodeUp{});
  int deepest = 0;
  for (size_t k = 0; k < nodes_.size(); ++k) {
    deepest = std::max(deepest, int(nodeUp_[k].level));
    const int32_t first = nodes_[k].firstChild;
    if (first < 0) continue;
    for (int i = 0; i < 8; ++i) {
      NodeUp& u = nodeUp_[size_t(first + i)];
      const NodeUp& p = nodeUp_[k];
      u.parent = int32_t(k);
      u.level = p.level + 1;
      for (int a = 0; a < 3; ++a) u.cell[a] = 2 * p.cell[a] + ((i >> a) & 1);
    }
  }
  // at()'s table: the leaf holding each cell of the deepest level's grid over the core.
  if (deepest > 0) {
    tableLevel_ = deepest;
    const int n = 1 << deepest;
    table_.resize(size_t(n) * n * n);
    for (int ix = 0; ix < n; ++ix)
      for (int iy = 0; iy < n; ++iy)
        for (int iz = 0; iz < n; ++iz) {
          int32_t node = 0;
          for (int l = 0; nodes_[node].firstChild >= 0; ++l) {
            const int shift = deepest - 1 - l;
            const int child = ((ix >> shift) & 1) | (((iy >> shift) & 1) << 1) | (((iz >> shift) & 1) << 2);
            node = nodes_[node].firstChild + child;
          }
          table_[(size_t(ix) * n + iy) * n + iz] = node;
        }
    for (int a = 0; a < 3; ++a) cellInv_[a] = double(n) / rootSize_[a];
  }
}

// The core of child i of the loose box `b` (its parent's core halved), widened by kLoose
// of its size on every side.
Box RegionPrograms::looseChild(const Box& b, int i) {
  Box c;
  for (int a = 0; a < 3; ++a) {
    const double core = (b.hi[a] - b.lo[a]) / (1 + 2 * kLoose);  // the parent's core
    const double lo = b.lo[a] + kLoose * core, half = 0.5 * core;
    const double clo = lo + (((i >> a) & 1) ? half : 0);
    c.lo[a] = clo - kLoose * half;
    c.hi[a] = clo + half + kLoose * half;
  }
  return c;
}

const RegionPrograms::Region& RegionPrograms::find(const Box& b) const {
  if (!boxes_) return *nodes_[0].region;
  for (int a = 0; a < 3; ++a)
    if (!(b.lo[a] >= box_.lo[a] && b.hi[a] <= box_.hi[a])) return *nodes_[0].region;
  if (table_.empty()) return *nodes_[0].region;
  // The deepest node holding b lies on the path of the child holding b's centre (loose
  // boxes nest: one that misses b has no descendant that holds it). So: the leaf of the
  // centre's cell, then up while its loose box does not hold b.
  int32_t node = leafOf(0.5 * (b.lo[0] + b.hi[0]), 0.5 * (b.lo[1] + b.hi[1]),
                        0.5 * (b.lo[2] + b.hi[2]));
  while (node > 0) {
    const NodeUp& u = nodeUp_[size_t(node)];
    bool holds = true;
    for (int a = 0; a < 3 && holds; ++a) {
      const double size = rootSize_[a] / double(1 << u.level);
      const double lo = rootLo_[a] + size * u.cell[a], m = kLoose * size;
      holds = b.lo[a] >= lo - m && b.hi[a] <= lo + size + m;
    }
    if (holds) break;
    node = u.parent;
  }
  return *nodes_[size_t(node)].region;
}

int32_t RegionPrograms::leafOf(double x, double y, double z) const {
  const int n = 1 << tableLevel_;
  const double p[3] = {x, y, z};
  int c[3];
  for (int a = 0; a < 3; ++a) {
    const double f = (p[a] - rootLo_[a]) * cellInv_[a];
    const int i = f < 0 ? 0 : int(f);  // (negative: the margin below the core)
    c[a] = i >= n ? n - 1 : i;
  }
  return table_[(size_t(c[0]) * n + c[1]) * n + c[2]];
}

const RegionPrograms::Region& RegionPrograms::at(float x, float y, float z) const {
  // Inside the root's core a point is inside the core of the child it picks, at every
  // level, so it reaches a leaf; elsewhere (a margin, or outside) it gets the root.
  const double p[3] = {x, y, z};
  for (int a = 0; a < 3; ++a)
    if (!(p[a] >= core_.lo[a] && p[a] <= core_.hi[a])) return *nodes_[0].region;
  if (table_.empty()) return *nodes_[0].region;  // no level below the root
  // The cell of the deepest level's grid, then its leaf (a point on a cell's face may
  // land in either neighbour: both regions' programs hold there, in their loose boxes).
  return *nodes_[size_t(leafOf(p[0], p[1], p[2]))].region;
}

}  // namespace field
