#include "field/program.h"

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

Program Program::shorten(const std::vector<Choice>& choices) const {
  // Forward pass: alias decided branch ops to the chosen operand.
  const size_t n = instrs_.size();
  std::vector<uint32_t> alias(n);
  for (size_t i = 0; i < n; ++i) {
    alias[i] = static_cast<uint32_t>(i);
    const Instr& in = instrs_[i];
    Choice ch = i < choices.size() ? choices[i] : Choice::Both;
    if (ch == Choice::Both) continue;
    if (in.op == Op::Min || in.op == Op::Max)
      alias[i] = alias[ch == Choice::First ? in.a : in.b];
    else if (in.op == Op::Select)
      alias[i] = alias[ch == Choice::First ? in.b : in.c];
  }
  // Backward liveness from the (aliased) output.
  std::vector<uint8_t> live(n, 0);
  uint32_t out = alias[output_];
  live[out] = 1;
  for (size_t j = n; j-- > 0;) {
    if (!live[j] || alias[j] != j) continue;
    const Instr& in = instrs_[j];
    int k = arity(in.op);
    if (k >= 1) live[alias[in.a]] = 1;
    if (k >= 2) live[alias[in.b]] = 1;
    if (k >= 3) live[alias[in.c]] = 1;
  }
  // Emit live, non-aliased instructions with remapped operands.
  Program p;
  p.levelSets_ = levelSets_;
  p.datasets_ = datasets_;
  std::vector<uint32_t> remap(n, 0);
  for (size_t i = 0; i < n; ++i) {
    if (!live[i] || alias[i] != i) continue;
    Instr in = instrs_[i];
    int k = arity(in.op);
    if (k >= 1) in.a = remap[alias[in.a]];
    if (k >= 2) in.b = remap[alias[in.b]];
    if (k >= 3) in.c = remap[alias[in.c]];
    remap[i] = static_cast<uint32_t>(p.instrs_.size());
    p.instrs_.push_back(in);
  }
  p.output_ = remap[out];
  return p;
}

}  // namespace field
