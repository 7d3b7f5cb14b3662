#include "field/tape.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace field {

namespace {

const char* kExtraNames[] = {"addc", "mulc", "subcx", "divxc", "divcx", "minc", "maxc",
                             "ltc",  "lec",  "gtc",   "gec",   "muladdc", "sqdiffc", "sqadd",
                             "sqdiffadd", "absc", "fill"};

// Lowered instruction before register allocation: operands are SSA indices.
struct Low {
  TOp op;
  uint32_t a = 0, b = 0, c = 0;
  int nargs = 0;
  float k = 0, k2 = 0;
  uint32_t aux = 0;
  bool dead = false;
};

}  // namespace

const char* topName(TOp op) {
  auto v = static_cast<uint8_t>(op);
  if (v < static_cast<uint8_t>(Op::Count)) return opName(static_cast<Op>(v));
  return kExtraNames[v - static_cast<uint8_t>(Op::Count)];
}

Tape Tape::compile(const Program& program) {
  // A tape that would hold more than kMaxHeldRegisters (or more than a tape has) is
  // compiled again from the program with its distant shared values of x, y, z and
  // constants recomputed (Program::recomputeDistantInputTerms): the usual tape is left
  // as it was, instruction for instruction.
  try {
    Tape t = compileAsIs(program);
    if (t.numRegisters() <= kMaxHeldRegisters) return t;
  } catch (const TooManyRegisters&) {
  }
  const std::optional<Program> recomputed = program.recomputeDistantInputTerms(kRecomputeWindow);
  return compileAsIs(recomputed ? *recomputed : program);
}

Tape Tape::compileAsIs(const Program& program) {
  Tape t;
  for (const auto& ls : program.levelSets())
    t.levelSets_.emplace_back(ls.begin(), ls.end());
  t.datasets_ = program.datasets();
  const auto& ins = program.instrs();
  const size_t n = ins.size();
  if (ins[program.output()].op == Op::Const) {
    t.isConst_ = true;
    t.constValue_ = static_cast<float>(ins[program.output()].imm);
  }

  // Use counts on the SSA program.
  std::vector<uint32_t> uses(n, 0);
  for (const Instr& in : ins) {
    int k = arity(in.op);
    if (k >= 1) ++uses[in.a];
    if (k >= 2) ++uses[in.b];
    if (k >= 3) ++uses[in.c];
  }
  ++uses[program.output()];

  auto isC = [&](uint32_t i) { return ins[i].op == Op::Const; };
  auto cv = [&](uint32_t i) { return static_cast<float>(ins[i].imm); };

  // 1. Lower: immediate variants, then fusions.
  std::vector<Low> low(n);
  for (size_t i = 0; i < n; ++i) {
    const Instr& in = ins[i];
    Low& l = low[i];
    l.op = static_cast<TOp>(in.op);
    l.nargs = arity(in.op);
    l.a = in.a;
    l.b = in.b;
    l.c = in.c;
    l.k = static_cast<float>(in.imm);
    l.aux = in.aux;
    if (in.op == Op::Const) {
      l.op = TOp::Fill;
      l.nargs = 0;
      continue;
    }
    if (l.nargs != 2) continue;
    bool ca = isC(in.a), cb = isC(in.b);
    if (ca == cb) continue;  // both non-constant (both constant was folded)
    uint32_t x = ca ? in.b : in.a;
    float k = ca ? cv(in.a) : cv(in.b);
    TOp op = l.op;
    bool done = true;
    switch (in.op) {
      case Op::Add: op = TOp::AddC; break;
      case Op::Mul: op = TOp::MulC; break;
      case Op::Sub:
        if (ca) op = TOp::SubCX;
        else { op = TOp::AddC; k = -k; }
        break;
      case Op::Div:
        if (ca) op = TOp::DivCX;
        else op = TOp::DivXC;  // k != 0: the DAG folds x/0 only for constant x
        if (!ca && k == 0.f) done = false;
        break;
      case Op::Min: op = TOp::MinC; break;
      case Op::Max: op = TOp::MaxC; break;
      case Op::Lt: op = ca ? TOp::GtC : TOp::LtC; break;
      case Op::Le: op = ca ? TOp::GeC : TOp::LeC; break;
      case Op::Gt: op = ca ? TOp::LtC : TOp::GtC; break;
      case Op::Ge: op = ca ? TOp::LeC : TOp::GeC; break;
      default: done = false;
    }
    if (!done) continue;
    l.op = op;
    l.nargs = 1;
    l.a = x;
    l.k = k;
    if (ca) --uses[in.a]; else --uses[in.b];
  }
  // Fusions on single-use producers (each inner value is consumed exactly once).
  auto single = [&](uint32_t j, TOp op) {
    return !low[j].dead && low[j].op == op && uses[j] == 1;
  };
  const TOp kSquare = static_cast<TOp>(Op::Square), kAdd = static_cast<TOp>(Op::Add),
            kAbs = static_cast<TOp>(Op::Abs);
  for (size_t i = 0; i < n; ++i) {
    Low& l = low[i];
    if (l.dead) continue;
    if (l.op == TOp::AddC && single(l.a, TOp::MulC)) {  // a*k + k2
      Low& m = low[l.a];
      l.op = TOp::MulAddC;
      l.k2 = l.k;
      l.k = m.k;
      l.a = m.a;
      m.dead = true;
    } else if (l.op == TOp::SubCX && single(l.a, TOp::MulC)) {  // k - a*m = a*(-m) + k
      Low& m = low[l.a];
      l.op = TOp::MulAddC;
      l.k2 = l.k;
      l.k = -m.k;
      l.a = m.a;
      m.dead = true;
    } else if (l.op == kSquare && single(l.a, TOp::AddC)) {  // (a + k)^2
      Low& m = low[l.a];
      l.op = TOp::SqDiffC;
      l.k = m.k;
      l.a = m.a;
      m.dead = true;
    } else if (l.op == kAbs && single(l.a, TOp::AddC)) {  // |a + k|
      Low& m = low[l.a];
      l.op = TOp::AbsC;
      l.k = m.k;
      l.a = m.a;
      m.dead = true;
    }
  }
  // Sums of squares (lengths): a^2 + b and (a + k)^2 + b, after the fusions above.
  for (size_t i = 0; i < n; ++i) {
    Low& l = low[i];
    if (l.dead || l.op != kAdd) continue;
    for (int side = 0; side < 2; ++side) {
      uint32_t sq = side == 0 ? l.a : l.b, other = side == 0 ? l.b : l.a;
      if (sq == other) continue;
      if (single(sq, kSquare)) {
        l.op = TOp::SqAdd;
        l.a = low[sq].a;
        l.b = other;
        low[sq].dead = true;
        break;
      }
      if (single(sq, TOp::SqDiffC)) {
        l.op = TOp::SqDiffAdd;
        l.k = low[sq].k;
        l.a = low[sq].a;
        l.b = other;
        low[sq].dead = true;
        break;
      }
    }
  }
  // Constants no longer used by anyone die too.
  std::vector<uint32_t> realUses(n, 0);
  for (size_t i = 0; i < n; ++i) {
    if (low[i].dead) continue;
    if (low[i].nargs >= 1) ++realUses[low[i].a];
    if (low[i].nargs >= 2) ++realUses[low[i].b];
    if (low[i].nargs >= 3) ++realUses[low[i].c];
  }
  ++realUses[program.output()];
  // Dead-code elimination backwards (fusion may orphan chains).
  for (size_t j = n; j-- > 0;) {
    if (low[j].dead) continue;
    if (realUses[j] == 0) {
      low[j].dead = true;
      if (low[j].nargs >= 1) --realUses[low[j].a];
      if (low[j].nargs >= 2) --realUses[low[j].b];
      if (low[j].nargs >= 3) --realUses[low[j].c];
    }
  }

  // 2. Linear-scan register allocation with last-use freeing.
  std::vector<size_t> lastUse(n, 0);
  for (size_t i = 0; i < n; ++i) {
    if (low[i].dead) continue;
    if (low[i].nargs >= 1) lastUse[low[i].a] = i;
    if (low[i].nargs >= 2) lastUse[low[i].b] = i;
    if (low[i].nargs >= 3) lastUse[low[i].c] = i;
  }
  lastUse[program.output()] = n;  // live to the end
  std::vector<int> reg(n, -1);
  std::vector<uint16_t> freeRegs;
  for (const Instr& in : ins)
    if (in.op == Op::Var) {
      if (in.aux > 64) throw std::length_error("tape inputs: at most 64 vars");
      t.numVars_ = std::max<uint16_t>(t.numVars_, static_cast<uint16_t>(in.aux + 1));
    }
  uint16_t next = static_cast<uint16_t>(3 + t.numVars_);
  for (size_t i = 0; i < n; ++i) {
    Low& l = low[i];
    if (l.dead) continue;
    Op src = ins[i].op;
    if (src == Op::X) { reg[i] = kRegX; continue; }
    if (src == Op::Y) { reg[i] = kRegY; continue; }
    if (src == Op::Z) { reg[i] = kRegZ; continue; }
    if (src == Op::Var) { reg[i] = 3 + int(ins[i].aux); continue; }
    TapeInstr ti;
    ti.op = l.op;
    ti.k = l.k;
    ti.k2 = l.k2;
    ti.aux = l.aux;
    if (l.nargs >= 1) ti.a = static_cast<uint16_t>(reg[l.a]);
    if (l.nargs >= 2) ti.b = static_cast<uint16_t>(reg[l.b]);
    if (l.nargs >= 3) ti.c = static_cast<uint16_t>(reg[l.c]);
    uint16_t out;
    if (!freeRegs.empty()) {
      out = freeRegs.back();
      freeRegs.pop_back();
    } else {
      if (next == 0xffff) throw TooManyRegisters("tape needs too many registers");
      out = next++;
    }
    // Operands whose last use is here are freed after the output is chosen, so an
    // output never aliases an operand (the kernels use __restrict).
    uint32_t ops[3] = {l.a, l.b, l.c};
    for (int q = 0; q < l.nargs; ++q) {
      uint32_t s = ops[q];
      if (lastUse[s] == i && reg[s] >= 3 + int(t.numVars_)) {
        freeRegs.push_back(static_cast<uint16_t>(reg[s]));
        reg[s] = -2;  // released
      }
    }
    ti.out = out;
    reg[i] = out;
    t.instrs_.push_back(ti);
  }
  t.numRegs_ = next;
  t.outReg_ = static_cast<uint16_t>(reg[program.output()]);
  t.instrs_.shrink_to_fit();  // (pushed one by one: up to twice the size; octrees hold many)
  return t;
}

std::string Tape::dump() const {
  std::ostringstream s;
  for (const TapeInstr& ti : instrs_) {
    s << "r" << ti.out << " = " << topName(ti.op) << " r" << ti.a << " r" << ti.b << " r"
      << ti.c << " k=" << ti.k << " k2=" << ti.k2 << "\n";
  }
  s << "out r" << outReg_ << "\n";
  return s.str();
}

}  // namespace field
