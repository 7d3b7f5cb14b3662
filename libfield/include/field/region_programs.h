// Programs shortened per region: an octree over a box, each node holding its parent's
// program shortened by the interval evaluator over the node's box (decided branches
// dropped, values constant there folded: Program::shorten). A caller that evaluates
// intervals (or tapes) over many small boxes — the renderer's interval bisection along
// rays, its empty-space grid — asks for the deepest node holding its box and evaluates
// that node's program: the same enclosure as the whole program's there (decisions and
// constants over a box hold over every box inside it), at the cost of the operations
// that reach the region only. A sum of compact kernels costs the kernels near the box;
// a union of objects the objects there. The leaves (and the root) also have their
// tapes, for batch evaluation of points. A point's leaf is looked up in a table over the
// deepest level's cells, and a box's node found from its centre's leaf upwards, not by
// descending from the root.
//
// The octree is loose: each node's program holds over its core (its parent's core
// halved) widened by kLoose of the core on every side, so a small box across a core's
// face still finds a deep node (the child holding its centre) instead of the parent of
// both sides; a box at most kLoose of a core wide always fits in that level's child.
//
// Built once, top-down and breadth-first (each node evaluates its parent's shortened
// program, so a program of millions of instructions is evaluated whole only at the
// root), a level's nodes and the tapes in parallel (TBB; the same octree for any thread
// count); read-only afterwards, so any number of threads may share it. A node whose
// enclosure is provably at most 0 (an opacity: nothing there) is not split (its program
// is the constant it folds to, or its parent's). Nodes share their parent's program
// when shortening saves less than a tenth of it.
//
// The octree stops a level early when the programs stored pass kBudgetFactor times the
// whole program's size (plus kBudgetExtra instructions), or when the next level,
// estimated at kGrowth times this level's programs, would take the total past
// kBudgetMax instructions (2 GiB), or past the caller's smaller share of a budget,
// whatever the program's size. (A sum of 100 000 small blobs, 725 000 instructions,
// reaches depth 6 in 58 M instructions: bench/blobs_scene.py. The estimate is not a
// bound: a level can grow up to 8 times where each child drops just a tenth of its
// parent.)
//
// A field that is only asked for where another is not zero (an object's colour, where
// its opacity is) takes that field's octree as its `support`: it splits exactly the
// nodes the support split. An octree asked for points only (Queries::Points: a
// colour's) keeps the tapes of its leaves and root and releases every other program as
// soon as its children are built, so it costs its tapes (a third of the programs' bytes
// on a sum of blobs), not its programs; find() then gives the root.
#pragma once
#include "field/interval_eval.h"
#include "field/program.h"
#include "field/tape.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace field {

class RegionPrograms {
 public:
  struct Region {
    Program program;             // (empty in a leaf of an octree for points)
    std::unique_ptr<Tape> tape;  // for the regions at() returns: leaves and the root
    explicit Region(Program p) : program(std::move(p)) {}
  };

  // The octree over `box` down to `depth` levels (depth 4: 16^3 cells at the bottom; at
  // most kMaxDepth, whose table of 128^3 cells takes 8 MB); with `support` (built over
  // the same box and depth), no deeper than it.
  static constexpr int kMaxDepth = 7;
  enum class Queries { PointsAndBoxes, Points };
  // `maxInstructions`: the cap on the programs stored (kBudgetMax at most; a caller
  // building several octrees shares one budget between them: instructionsStored()).
  RegionPrograms(const Program& program, const Box& box, int depth = 4,
                 const RegionPrograms* support = nullptr,
                 Queries queries = Queries::PointsAndBoxes, size_t maxInstructions = kBudgetMax);

  // The region to evaluate inside `b`: the deepest node holding it (the root, with the
  // whole program, when `b` is not inside the octree's box or the octree is for points).
  const Region& find(const Box& b) const;
  // The same for one point: a leaf (the table's), or the root for a point outside the
  // box; its tape is set.
  const Region& at(float x, float y, float z) const;

  const Region& whole() const { return *nodes_[0].region; }
  // Statistics: nodes built, and the mean size of the bottom level's programs.
  size_t nodeCount() const { return nodes_.size(); }
  size_t instructionsStored() const { return stored_; }  // every node's program, built
  double meanLeafSize() const { return meanLeafSize_; }

  static constexpr double kLoose = 0.125;
  static constexpr size_t kBudgetFactor = 64, kBudgetExtra = size_t(1) << 20;
  static constexpr size_t kBudgetMax = size_t(1) << 26, kGrowth = 3;

 private:
  struct Node {
    std::shared_ptr<Region> region;
    int32_t firstChild = -1;  // 8 children from here, or -1
  };
  static Box looseChild(const Box& parentLoose, int i);

  std::vector<Node> nodes_;
  Box core_;  // the box given: the root's core
  Box box_;   // the root's loose box
  double rootLo_[3] = {0, 0, 0}, rootSize_[3] = {0, 0, 0};  // its core, as find() derives it
  // at(): the leaf node of each cell of the deepest level's grid (2^tableLevel_ a side)
  // over the core, so a point costs a lookup, not a descent (find() per point was a
  // sixth of a direct render of fig1a).
  std::vector<int32_t> table_;
  int tableLevel_ = 0;
  double cellInv_[3] = {0, 0, 0};
  // find(): from the table's leaf up to the first node whose loose box holds the box.
  struct NodeUp {
    int32_t parent = -1;
    int32_t level = 0;
    int32_t cell[3] = {0, 0, 0};  // the node's core: cell of the level's 2^level grid
  };
  std::vector<NodeUp> nodeUp_;
  int32_t leafOf(double x, double y, double z) const;  // table_'s node for the point's cell
  int depth_;
  bool boxes_ = true;  // find() is asked: every node keeps its program
  double meanLeafSize_ = 0;
  size_t stored_ = 0;
  size_t leaves_ = 0;
};

}  // namespace field
