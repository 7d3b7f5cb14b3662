#include "field/dag.h"
#include "field/noise.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace field {

namespace {
uint64_t bits(double v) {
  uint64_t u;
  std::memcpy(&u, &v, sizeof u);
  return u;
}
bool isInteger(double v) { return std::isfinite(v) && std::floor(v) == v; }
}  // namespace

double applyOp(Op op, double a, double b, double c, double imm,
               const std::vector<double>* levels) {
  switch (op) {
    case Op::Const: return imm;
    case Op::X: case Op::Y: case Op::Z: case Op::Var: return 0.0;  // leaves: not applicable
    case Op::Neg: return -a;
    case Op::Abs: return std::fabs(a);
    case Op::Square: return a * a;
    case Op::Sqrt: return a > 0 ? std::sqrt(a) : 0.0;
    case Op::Exp: return std::exp(a);
    case Op::Log: return std::log(a > double(FLT_MIN) ? a : double(FLT_MIN));
    case Op::Sin: return std::sin(a);
    case Op::Cos: return std::cos(a);
    case Op::Tan: return std::tan(a);
    case Op::Asin: return std::asin(a < -1 ? -1 : (a > 1 ? 1 : a));
    case Op::Acos: return std::acos(a < -1 ? -1 : (a > 1 ? 1 : a));
    case Op::Atan: return std::atan(a);
    case Op::Floor: return std::floor(a);
    case Op::Ceil: return std::ceil(a);
    case Op::Not: return a == 0 ? 1.0 : 0.0;
    case Op::Wyvill: return wyvillKernel(a);
    case Op::Isoband: {
      for (double l : *levels)
        if (std::fabs(a - l) <= imm) return 1.0;
      return 0.0;
    }
    case Op::PowI: return (imm < 0 && a == 0) ? 0.0 : std::pow(a, imm);
    case Op::Add: return a + b;
    case Op::Sub: return a - b;
    case Op::Mul: return a * b;
    case Op::Div: return b == 0 ? 0.0 : a / b;
    case Op::Pow:
      if (a < 0 && !isInteger(b)) return 0.0;
      if (a == 0 && b < 0) return 0.0;  // 1 / 0^|b|: the division rule
      return std::pow(a, b);
    case Op::Min: return a < b ? a : b;
    case Op::Max: return a > b ? a : b;
    case Op::Atan2: return std::atan2(a, b);
    case Op::Mod: return b == 0 ? 0.0 : a - b * std::floor(a / b);
    case Op::Lt: return a < b ? 1.0 : 0.0;
    case Op::Le: return a <= b ? 1.0 : 0.0;
    case Op::Gt: return a > b ? 1.0 : 0.0;
    case Op::Ge: return a >= b ? 1.0 : 0.0;
    case Op::Eq: return a == b ? 1.0 : 0.0;
    case Op::Ne: return a != b ? 1.0 : 0.0;
    case Op::And: return (a != 0 && b != 0) ? 1.0 : 0.0;
    case Op::Or: return (a != 0 || b != 0) ? 1.0 : 0.0;
    case Op::Select: return a != 0 ? b : c;
    case Op::Smoothstep: {
      // smoothstep(e0, e1, v): a = e0, b = e1, c = v
      double w = b - a;
      double t = w == 0 ? (c < a ? 0.0 : 1.0) : (c - a) / w;
      t = t < 0 ? 0 : (t > 1 ? 1 : t);
      return t * t * (3 - 2 * t);
    }
    case Op::MulAdd: return a * b + c;
    case Op::Noise: return perlinNoise(a, b, c);
    case Op::Sample: return 0.0;  // needs its dataset: handled by the callers (fold, evalReference)
    case Op::Count: break;
  }
  return 0.0;
}

size_t Dag::KeyHash::operator()(const Key& k) const {
  uint64_t h = 1469598103934665603ull;
  auto mix = [&h](uint64_t v) {
    h ^= v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
  };
  mix(static_cast<uint64_t>(k.op));
  mix(k.a);
  mix(k.b);
  mix(k.c);
  mix(k.immBits);
  mix(k.aux);
  return static_cast<size_t>(h);
}

Dag::Dag() {
  Node n;
  n.op = Op::X;
  x_ = intern(n);
  n.op = Op::Y;
  y_ = intern(n);
  n.op = Op::Z;
  z_ = intern(n);
}

NodeId Dag::intern(const Node& n) {
  Key k{n.op, n.a, n.b, n.c, bits(n.imm), n.aux};
  auto it = index_.find(k);
  if (it != index_.end()) return it->second;
  NodeId id = static_cast<NodeId>(nodes_.size());
  bool varies = n.op == Op::X || n.op == Op::Y || n.op == Op::Z || n.op == Op::Var;
  for (int i = 0, a = arity(n.op); i < a; ++i) varies = varies || varies_[i == 0 ? n.a : (i == 1 ? n.b : n.c)];
  nodes_.push_back(n);
  varies_.push_back(varies ? 1 : 0);
  index_.emplace(k, id);
  return id;
}

NodeId Dag::constant(double v) {
  if (std::isnan(v)) v = 0.0;               // no NaN constants (defined semantics)
  if (v == 0.0) v = 0.0;                    // canonical +0
  if (std::isinf(v)) v = v > 0 ? DBL_MAX : -DBL_MAX;
  Node n;
  n.op = Op::Const;
  n.imm = v;
  return intern(n);
}

NodeId Dag::pow(NodeId a, NodeId b) {
  if (isConst(b)) {
    double e = constValue(b);
    if (isInteger(e) && std::fabs(e) <= 64) {
      if (e == 0) return constant(1.0);
      if (e == 1) return a;
      if (e == 2) return make(Op::Square, a);
      return make(Op::PowI, a, kNoNode, kNoNode, e);
    }
  }
  return make(Op::Pow, a, b);
}

NodeId Dag::isoband(NodeId f, const std::vector<double>& levels, double halfWidth) {
  uint32_t aux = kNoNode;
  for (size_t i = 0; i < levelSets_.size(); ++i)
    if (levelSets_[i] == levels) aux = static_cast<uint32_t>(i);
  if (aux == kNoNode) {
    aux = static_cast<uint32_t>(levelSets_.size());
    levelSets_.push_back(levels);
  }
  return make(Op::Isoband, f, kNoNode, kNoNode, std::fabs(halfWidth), aux);
}

NodeId Dag::var(uint32_t k) {
  Node n;
  n.op = Op::Var;
  n.aux = k;
  return intern(n);
}

NodeId Dag::sample(const DatasetPtr& ds, NodeId px, NodeId py, NodeId pz) {
  uint32_t aux = kNoNode;
  for (size_t i = 0; i < datasets_.size(); ++i)
    if (datasets_[i] == ds) aux = static_cast<uint32_t>(i);
  if (aux == kNoNode) {
    aux = static_cast<uint32_t>(datasets_.size());
    datasets_.push_back(ds);
  }
  return make(Op::Sample, px, py, pz, 0.0, aux);
}

NodeId Dag::make(Op op, NodeId a, NodeId b, NodeId c, double imm, uint32_t aux) {
  return fold(op, a, b, c, imm, aux);
}

NodeId Dag::fold(Op op, NodeId a, NodeId b, NodeId c, double imm, uint32_t aux) {
  const int n = arity(op);
  if (op == Op::Sample && aux >= datasets_.size())
    throw std::invalid_argument("Op::Sample needs a dataset: build it with Dag::sample");
  // Constant folding: every operand constant.
  bool allConst = n > 0;
  if (n >= 1 && !isConst(a)) allConst = false;
  if (n >= 2 && !isConst(b)) allConst = false;
  if (n >= 3 && !isConst(c)) allConst = false;
  if (allConst) {
    double va = constValue(a), vb = n >= 2 ? constValue(b) : 0,
           vc = n >= 3 ? constValue(c) : 0;
    if (op == Op::Sample) return constant(datasets_[aux]->sample(va, vb, vc));
    return constant(applyOp(op, va, vb, vc, imm,
                            op == Op::Isoband ? &levelSets_[aux] : nullptr));
  }
  const OpInfo& info = opInfo(op);
  if (info.commutative && n == 2 && a > b) std::swap(a, b);  // canonical order
  // Identities exact under the documented semantics.
  switch (op) {
    case Op::Add:
      if (isConst(a, 0)) return b;
      if (isConst(b, 0)) return a;
      // Constant offsets combine in double: (x + k1) + k2 = x + (k1 + k2). This keeps
      // coordinates far from the origin exact when a renderer evaluates in a local
      // frame (x -> x' + o, then x - c folds to x' + (o - c)).
      {
        NodeId k = isConst(a) ? a : (isConst(b) ? b : kNoNode);
        NodeId other = k == a ? b : a;
        if (k != kNoNode && nodes_[other].op == Op::Add) {
          const Node& in = nodes_[other];
          NodeId ik = isConst(in.a) ? in.a : (isConst(in.b) ? in.b : kNoNode);
          if (ik != kNoNode) {
            NodeId rest = ik == in.a ? in.b : in.a;
            return add(rest, constant(constValue(ik) + constValue(k)));
          }
        }
      }
      break;
    case Op::Sub:
      if (isConst(b, 0)) return a;
      if (a == b) return constant(0);
      if (isConst(a, 0)) return make(Op::Neg, b);
      if (isConst(b)) return add(a, constant(-constValue(b)));  // x - k = x + (-k), exact
      break;
    case Op::Mul:
      if (isConst(a, 1)) return b;
      if (isConst(b, 1)) return a;
      if (isConst(a, 0) || isConst(b, 0)) return constant(0);
      if (isConst(a, -1)) return make(Op::Neg, b);
      if (isConst(b, -1)) return make(Op::Neg, a);
      if (a == b) return make(Op::Square, a);
      break;
    case Op::Div:
      if (isConst(b, 1)) return a;
      if (isConst(b) && constValue(b) != 0) {  // x / k = x * (1/k) only when exact
        double inv = 1.0 / constValue(b);
        int e;
        if (std::frexp(constValue(b), &e) == 0.5) return mul(a, constant(inv));
      }
      if (isConst(a, 0)) return constant(0);
      break;
    case Op::Neg:
      if (nodes_[a].op == Op::Neg) return nodes_[a].a;
      break;
    case Op::Abs:
      if (nodes_[a].op == Op::Abs || nodes_[a].op == Op::Square) return a;
      if (nodes_[a].op == Op::Neg) return make(Op::Abs, nodes_[a].a);
      break;
    case Op::Square:
      if (nodes_[a].op == Op::Neg || nodes_[a].op == Op::Abs)
        return make(Op::Square, nodes_[a].a);
      break;
    case Op::Min:
    case Op::Max:
      if (a == b) return a;
      break;
    case Op::Select:
      if (isConst(a)) return constValue(a) != 0 ? b : c;
      if (b == c) return b;
      break;
    case Op::PowI:
      if (imm == 1) return a;
      if (imm == 0) return constant(1);
      if (imm == 2) return make(Op::Square, a);
      break;
    default:
      break;
  }
  Node node;
  node.op = op;
  node.a = n >= 1 ? a : kNoNode;
  node.b = n >= 2 ? b : kNoNode;
  node.c = n >= 3 ? c : kNoNode;
  node.imm = (op == Op::PowI || op == Op::Isoband) ? imm : 0.0;
  node.aux = (op == Op::Isoband || op == Op::Sample) ? aux : 0;
  return intern(node);
}

NodeId Dag::substitute(NodeId root, NodeId nx, NodeId ny, NodeId nz,
                       std::unordered_map<NodeId, NodeId>& memo) {
  // Iterative post-order over the sub-DAG of root.
  std::vector<NodeId> order = topoOrder({root});
  for (NodeId id : order) {
    if (memo.count(id)) continue;
    const Node n = nodes_[id];  // copy: nodes_ may grow
    NodeId r;
    switch (n.op) {
      case Op::X: r = nx; break;
      case Op::Y: r = ny; break;
      case Op::Z: r = nz; break;
      case Op::Const: case Op::Var: r = id; break;
      default: {
        int k = arity(n.op);
        NodeId a = k >= 1 ? memo.at(n.a) : kNoNode;
        NodeId b = k >= 2 ? memo.at(n.b) : kNoNode;
        NodeId c = k >= 3 ? memo.at(n.c) : kNoNode;
        r = make(n.op, a, b, c, n.imm, n.aux);
      }
    }
    memo.emplace(id, r);
  }
  return memo.at(root);
}

// A depth-first post-order that visits, at every node, the operand needing more
// registers first (Sethi-Ullman numbers, computed as if the DAG were a tree; ties keep
// the operands' order). Plain left-first order is not enough for CVG: a union's attribute
// is select(max-so-far >= O_n, A-so-far, A_n), and visiting the condition first computes
// the whole running max of a 100 000-object union, keeping every object's opacity alive
// for the attribute chain (more registers than a tape has); visiting the needier
// attribute chain first keeps a handful alive.
std::vector<NodeId> Dag::topoOrder(const std::vector<NodeId>& roots) const {
  // Reachable nodes, then their needs bottom-up: every node is created after its
  // operands, so increasing id is a topological order.
  std::vector<uint8_t> state(nodes_.size(), 0);  // 0 new, 1 reached / open, 2 done
  std::vector<NodeId> reach, stack;
  for (NodeId r : roots) {
    if (r == kNoNode || state[r]) continue;
    state[r] = 1;
    stack.push_back(r);
    while (!stack.empty()) {
      NodeId id = stack.back();
      stack.pop_back();
      reach.push_back(id);
      const Node& n = nodes_[id];
      for (int i = 0, k = arity(n.op); i < k; ++i) {
        NodeId ch = i == 0 ? n.a : (i == 1 ? n.b : n.c);
        if (!state[ch]) {
          state[ch] = 1;
          stack.push_back(ch);
        }
      }
    }
  }
  std::sort(reach.begin(), reach.end());
  std::vector<uint32_t> need(nodes_.size(), 0);
  auto operands = [&](NodeId id, NodeId ch[3]) {
    const Node& n = nodes_[id];
    int k = arity(n.op);
    ch[0] = n.a, ch[1] = n.b, ch[2] = n.c;
    // decreasing need, stable
    for (int i = 1; i < k; ++i)
      for (int j = i; j > 0 && need[ch[j]] > need[ch[j - 1]]; --j) std::swap(ch[j], ch[j - 1]);
    return k;
  };
  for (NodeId id : reach) {
    NodeId ch[3];
    int k = operands(id, ch);
    uint32_t r = 1;
    for (int i = 0; i < k; ++i) r = std::max(r, need[ch[i]] + uint32_t(i));
    need[id] = r;
  }
  // The post-order, iteratively.
  std::vector<NodeId> order;
  order.reserve(reach.size());
  std::vector<std::pair<NodeId, int>> open;
  for (NodeId r : roots) {
    if (r == kNoNode || state[r] == 2) continue;
    open.push_back({r, 0});
    while (!open.empty()) {
      auto [id, i] = open.back();
      NodeId ch[3];
      int k = operands(id, ch);
      if (i < k) {
        ++open.back().second;
        if (state[ch[i]] != 2 && state[ch[i]] != 3) {
          state[ch[i]] = 3;  // open
          open.push_back({ch[i], 0});
        }
      } else {
        state[id] = 2;
        order.push_back(id);
        open.pop_back();
      }
    }
  }
  return order;
}

double Dag::evalReference(NodeId root, double px, double py, double pz,
                          const std::vector<double>* vars) const {
  std::vector<NodeId> order = topoOrder({root});
  std::unordered_map<NodeId, double> v;
  v.reserve(order.size() * 2);
  for (NodeId id : order) {
    const Node& n = nodes_[id];
    double r;
    switch (n.op) {
      case Op::X: r = px; break;
      case Op::Y: r = py; break;
      case Op::Z: r = pz; break;
      case Op::Var: r = vars && n.aux < vars->size() ? (*vars)[n.aux] : 0.0; break;
      case Op::Sample: r = datasets_[n.aux]->sample(v[n.a], v[n.b], v[n.c]); break;
      default: {
        int k = arity(n.op);
        r = applyOp(n.op, k >= 1 ? v[n.a] : 0, k >= 2 ? v[n.b] : 0,
                    k >= 3 ? v[n.c] : 0, n.op == Op::Const ? n.imm : n.imm,
                    n.op == Op::Isoband ? &levelSets_[n.aux] : nullptr);
      }
    }
    v[id] = r;
  }
  double out = v[root];
  if (std::isnan(out)) return 0.0;
  if (out > FLT_MAX) return FLT_MAX;
  if (out < -FLT_MAX) return -FLT_MAX;
  return out;
}

}  // namespace field
