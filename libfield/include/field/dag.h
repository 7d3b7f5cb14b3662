// A deduplicated expression DAG over the point (x, y, z).
//
// Nodes are hash-consed: building the same (op, operands, immediate) twice returns the
// same NodeId, so common subexpressions are shared for free. Builders fold constants and
// apply algebraic identities that are exact under the documented numeric semantics
// (x + 0, x * 1, x * 0, min(x, x), select with a constant condition, ...).
#pragma once
#include "field/dataset.h"
#include "field/ops.h"

#include <cstdint>
#include <functional>
#include <unordered_map>
#include <vector>

namespace field {

using NodeId = uint32_t;
constexpr NodeId kNoNode = 0xffffffffu;

struct Node {
  Op op = Op::Const;
  NodeId a = kNoNode, b = kNoNode, c = kNoNode;
  double imm = 0.0;   // Const: value; PowI: exponent; Isoband: half-width
  uint32_t aux = 0;   // Isoband: Dag::levelSets(); Sample: Dag::dataset(); Var: input index
};

class Dag {
 public:
  Dag();

  const Node& node(NodeId id) const { return nodes_[id]; }
  size_t size() const { return nodes_.size(); }

  // leaves
  NodeId constant(double v);
  NodeId x() const { return x_; }
  NodeId y() const { return y_; }
  NodeId z() const { return z_; }
  // Extra input k of the tape (Op::Var): for tuple transfer functions, whose inputs are
  // the object's values and the illumination at the point.
  NodeId var(uint32_t k);

  bool isConst(NodeId id) const { return nodes_[id].op == Op::Const; }
  bool isConst(NodeId id, double v) const { return isConst(id) && nodes_[id].imm == v; }
  double constValue(NodeId id) const { return nodes_[id].imm; }
  // The node reaches p (X, Y, Z) or a tape input (Var): known at creation, so asking
  // costs nothing (a constant sub-DAG that did not fold, e.g. a dataset sample at a
  // fixed point, does not vary).
  bool variesWithPoint(NodeId id) const { return varies_[id] != 0; }

  // generic builder (folds and simplifies); imm/aux only for PowI and Isoband
  NodeId make(Op op, NodeId a, NodeId b = kNoNode, NodeId c = kNoNode, double imm = 0.0,
              uint32_t aux = 0);

  // convenience builders
  NodeId add(NodeId a, NodeId b) { return make(Op::Add, a, b); }
  NodeId sub(NodeId a, NodeId b) { return make(Op::Sub, a, b); }
  NodeId mul(NodeId a, NodeId b) { return make(Op::Mul, a, b); }
  NodeId div(NodeId a, NodeId b) { return make(Op::Div, a, b); }
  NodeId neg(NodeId a) { return make(Op::Neg, a); }
  NodeId min(NodeId a, NodeId b) { return make(Op::Min, a, b); }
  NodeId max(NodeId a, NodeId b) { return make(Op::Max, a, b); }
  NodeId select(NodeId c, NodeId a, NodeId b) { return make(Op::Select, c, a, b); }
  NodeId pow(NodeId a, NodeId b);  // integer constant exponents become PowI/Square
  NodeId clamp(NodeId v, NodeId lo, NodeId hi) { return min(max(v, lo), hi); }
  NodeId isoband(NodeId f, const std::vector<double>& levels, double halfWidth);

  const std::vector<double>& levelSet(uint32_t aux) const { return levelSets_[aux]; }

  // A discrete field: `ds` reconstructed at the point (px, py, pz) (Op::Sample).
  NodeId sample(const DatasetPtr& ds, NodeId px, NodeId py, NodeId pz);
  const DatasetPtr& dataset(uint32_t aux) const { return datasets_[aux]; }

  // Rebuild `root` with x, y, z replaced by the given nodes (used for transforms and
  // spatial transfer functions). `memo` may be shared across calls with the same map.
  NodeId substitute(NodeId root, NodeId nx, NodeId ny, NodeId nz,
                    std::unordered_map<NodeId, NodeId>& memo);

  // Nodes reachable from `roots`, in topological order (operands before users): a
  // depth-first post-order taking the operand that needs more registers first, so a
  // tape compiled in this order keeps few values alive.
  std::vector<NodeId> topoOrder(const std::vector<NodeId>& roots) const;

  // Evaluate one node at one point in double precision by walking the DAG: the scalar
  // reference the tape evaluators are tested against.
  double evalReference(NodeId root, double px, double py, double pz,
                       const std::vector<double>* vars = nullptr) const;

 private:
  struct Key {
    Op op; NodeId a, b, c; uint64_t immBits; uint32_t aux;
    bool operator==(const Key& o) const {
      return op == o.op && a == o.a && b == o.b && c == o.c && immBits == o.immBits &&
             aux == o.aux;
    }
  };
  struct KeyHash { size_t operator()(const Key& k) const; };

  NodeId intern(const Node& n);
  NodeId fold(Op op, NodeId a, NodeId b, NodeId c, double imm, uint32_t aux);

  std::vector<Node> nodes_;
  std::vector<uint8_t> varies_;  // variesWithPoint, per node
  std::unordered_map<Key, NodeId, KeyHash> index_;
  std::vector<std::vector<double>> levelSets_;
  std::vector<DatasetPtr> datasets_;
  NodeId x_, y_, z_;
};

// Scalar semantics of every op in double precision (shared by the reference evaluator,
// constant folding and the interval evaluator's point cases).
double applyOp(Op op, double a, double b, double c, double imm,
               const std::vector<double>* levels);

}  // namespace field
