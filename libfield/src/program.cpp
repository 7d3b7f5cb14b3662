#include "field/program.h"

#include <cmath>
#include <unordered_map>

namespace field {

Program Program::compile(const Dag& dag, NodeId root) {
  Program p;
  std::vector<NodeId> order = dag.topoOrder({root});
  std::unordered_map<NodeId, uint32_t> slot;
  std::unordered_map<uint32_t, uint32_t> levelMap, datasetMap;
  slot.reserve(order.size() * 2);
  for (NodeId id : order) {
    const Node& n = dag.node(id);
    Instr in;
    in.op = n.op;
    int k = arity(n.op);
    if (k >= 1) in.a = slot.at(n.a);
    if (k >= 2) in.b = slot.at(n.b);
    if (k >= 3) in.c = slot.at(n.c);
    in.imm = n.imm;
    if (n.op == Op::Var) in.aux = n.aux;
    if (n.op == Op::Isoband) {
      auto it = levelMap.find(n.aux);
      if (it == levelMap.end()) {
        it = levelMap.emplace(n.aux, static_cast<uint32_t>(p.levelSets_.size())).first;
        p.levelSets_.push_back(dag.levelSet(n.aux));
      }
      in.aux = it->second;
    } else if (n.op == Op::Sample) {
      auto it = datasetMap.find(n.aux);
      if (it == datasetMap.end()) {
        it = datasetMap.emplace(n.aux, static_cast<uint32_t>(p.datasets_.size())).first;
        p.datasets_.push_back(dag.dataset(n.aux));
      }
      in.aux = it->second;
    }
    slot[id] = static_cast<uint32_t>(p.instrs_.size());
    p.instrs_.push_back(in);
  }
  p.output_ = slot.at(root);
  return p;
}

std::optional<Program> Program::recomputeDistantInputTerms(size_t window) const {
  const size_t n = instrs_.size();
  // cost[i]: operations computing i from x, y, z and constants (0 for those and for
  // extra inputs); kNo: i depends on something else (a dataset, a level set, ...).
  constexpr uint8_t kNo = 255;
  std::vector<uint8_t> cost(n, kNo);
  bool any = false;
  for (size_t i = 0; i < n; ++i) {
    const Instr& in = instrs_[i];
    if (in.op == Op::X || in.op == Op::Y || in.op == Op::Z || in.op == Op::Const ||
        in.op == Op::Var) {
      cost[i] = 0;
      continue;
    }
    if (in.op == Op::Sample || in.op == Op::Isoband) continue;
    const int k = arity(in.op);
    int c = 1;
    const uint32_t ops[3] = {in.a, in.b, in.c};
    for (int q = 0; q < k && c <= kRecomputeCost; ++q)
      c = cost[ops[q]] == kNo ? kRecomputeCost + 1 : c + cost[ops[q]];
    if (c <= kRecomputeCost) {
      cost[i] = uint8_t(c);
      any = true;
    }
  }
  if (!any || n <= window) return std::nullopt;
  Program p;
  size_t copies = 0;
  p.levelSets_ = levelSets_;
  p.datasets_ = datasets_;
  p.instrs_.reserve(n + n / 8);
  std::vector<uint32_t> where(n, 0);  // i's latest computation in p
  // Append value j with each operand taken from its latest computation, or computed
  // again first where that lies more than `window` back (x, y, z and extra inputs live in
  // fixed registers: never computed again); j's index in p.
  auto emit = [&](uint32_t j, auto&& self) -> uint32_t {
    Instr in = instrs_[j];
    uint32_t* const operands[3] = {&in.a, &in.b, &in.c};
    for (int q = 0, k = arity(in.op); q < k; ++q) {
      const uint32_t o = *operands[q];
      const Op op = instrs_[o].op;
      const bool fixed = op == Op::X || op == Op::Y || op == Op::Z || op == Op::Var;
      if (fixed || cost[o] == kNo || p.instrs_.size() - where[o] <= window) {
        *operands[q] = where[o];
      } else {
        ++copies;
        *operands[q] = self(o, self);
      }
    }
    where[j] = uint32_t(p.instrs_.size());
    p.instrs_.push_back(in);
    return where[j];
  };
  for (size_t i = 0; i < n; ++i) emit(uint32_t(i), emit);
  p.output_ = where[output_];
  if (copies == 0) return std::nullopt;
  return p;
}

namespace {

bool finitePoint(const Interval& v) { return v.lo == v.hi && std::isfinite(v.lo); }

}  // namespace

Program Program::shorten(const std::vector<Choice>& choices,
                         const std::vector<Interval>* values) const {
  // Forward pass: alias decided branch ops to the chosen operand, fold constants, and
  // alias the identities folding leaves behind.
  const size_t n = instrs_.size();
  std::vector<uint32_t> alias(n);
  std::vector<uint8_t> folded(n, 0);
  auto isConst = [&](uint32_t j) { return folded[j] || instrs_[j].op == Op::Const; };
  auto constValue = [&](uint32_t j) { return folded[j] ? (*values)[j].lo : instrs_[j].imm; };
  auto isK = [&](uint32_t j, double k) { return isConst(j) && constValue(j) == k; };
  for (size_t i = 0; i < n; ++i) {
    alias[i] = static_cast<uint32_t>(i);
    const Instr& in = instrs_[i];
    Choice ch = i < choices.size() ? choices[i] : Choice::Both;
    if (ch != Choice::Both) {
      if (in.op == Op::Min || in.op == Op::Max)
        alias[i] = alias[ch == Choice::First ? in.a : in.b];
      else if (in.op == Op::Select)
        alias[i] = alias[ch == Choice::First ? in.b : in.c];
      continue;
    }
    if (!values) continue;
    const int k = arity(in.op);
    if (k == 0) continue;
    const uint32_t a = alias[in.a], b = k >= 2 ? alias[in.b] : 0, c = k >= 3 ? alias[in.c] : 0;
    const bool allConst = isConst(a) && (k < 2 || isConst(b)) && (k < 3 || isConst(c));
    if (finitePoint((*values)[i]) && (allConst || saturates(i, *values))) {
      folded[i] = 1;
      continue;
    }
    switch (in.op) {
      case Op::Add:
        if (isK(b, 0)) alias[i] = a;
        else if (isK(a, 0)) alias[i] = b;
        break;
      case Op::Sub:
        if (isK(b, 0)) alias[i] = a;
        break;
      case Op::Mul:
        if (isK(b, 1)) alias[i] = a;
        else if (isK(a, 1)) alias[i] = b;
        break;
      case Op::Div:
        if (isK(b, 1)) alias[i] = a;
        break;
      default: break;
    }
  }
  // Backward liveness from the (aliased) output.
  std::vector<uint8_t> live(n, 0);
  uint32_t out = alias[output_];
  live[out] = 1;
  for (size_t j = n; j-- > 0;) {
    if (!live[j] || alias[j] != j || folded[j]) continue;
    const Instr& in = instrs_[j];
    int k = arity(in.op);
    if (k >= 1) live[alias[in.a]] = 1;
    if (k >= 2) live[alias[in.b]] = 1;
    if (k >= 3) live[alias[in.c]] = 1;
  }
  // Emit live, non-aliased instructions with remapped operands; folded ones as constants.
  Program p;
  p.levelSets_ = levelSets_;
  p.datasets_ = datasets_;
  std::vector<uint32_t> remap(n, 0);
  size_t count = 0;
  for (size_t i = 0; i < n; ++i) count += live[i] && alias[i] == i;
  p.instrs_.reserve(count);
  for (size_t i = 0; i < n; ++i) {
    if (!live[i] || alias[i] != i) continue;
    Instr in = instrs_[i];
    if (folded[i]) {
      in = Instr{};
      in.op = Op::Const;
      in.imm = (*values)[i].lo;
    } else {
      int k = arity(in.op);
      if (k >= 1) in.a = remap[alias[in.a]];
      if (k >= 2) in.b = remap[alias[in.b]];
      if (k >= 3) in.c = remap[alias[in.c]];
    }
    remap[i] = static_cast<uint32_t>(p.instrs_.size());
    p.instrs_.push_back(in);
  }
  p.output_ = remap[out];
  return p;
}

}  // namespace field
