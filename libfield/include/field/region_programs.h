// Programs shortened per region: an octree over a box, each node holding its parent's
// program shortened by the interval evaluator over the node's box (decided branches
// dropped, values constant there folded: Program::shorten). A caller that evaluates
// intervals (or tapes) over many small boxes — the renderer's interval bisection along
// rays, its empty-space grid — asks for the deepest node holding its box and evaluates
// that node's program: the same enclosure as the whole program's there (decisions and
// constants over a box hold over every box inside it), at the cost of the operations
// that reach the region only. A sum of compact kernels costs the kernels near the box;
// a union of objects the objects there. Each distinct program has its tape, for batch
// evaluation of points inside the region.
//
// Built once, serially and top-down (each node evaluates its parent's shortened
// program, so a program of millions of instructions is evaluated whole only at the
// root); read-only afterwards, so any number of threads may share it. A node whose
// enclosure is provably at most 0 is not split (its program is the constant it folds
// to, or its parent's). Nodes share their parent's program when shortening saves less
// than a tenth of it.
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
    Program program;
    Tape tape;
    explicit Region(Program p) : program(std::move(p)), tape(Tape::compile(program)) {}
  };

  // The octree over `box` down to `depth` levels (depth 4: 16^3 cells at the bottom).
  RegionPrograms(const Program& program, const Box& box, int depth = 4);

  // The region to evaluate inside `b`: the deepest node holding it (the root, with the
  // whole program, when `b` is not inside the octree's box).
  const Region& find(const Box& b) const;
  // The same for one point.
  const Region& at(float x, float y, float z) const;

  const Region& whole() const { return *nodes_[0].region; }
  // Statistics: nodes built, and the mean size of the bottom level's programs.
  size_t nodeCount() const { return nodes_.size(); }
  double meanLeafSize() const { return meanLeafSize_; }

 private:
  struct Node {
    std::shared_ptr<const Region> region;
    int32_t firstChild = -1;  // 8 children from here, or -1
  };
  void build(int32_t node, const Box& b, int level, IntervalEvaluator& ie);

  std::vector<Node> nodes_;
  Box box_;
  int depth_;
  double meanLeafSize_ = 0;
  size_t leaves_ = 0;
};

}  // namespace field
