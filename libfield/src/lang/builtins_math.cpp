// The math library's entries in the builtin table: the constants p, x, y, z and pi,
// scalar functions (sqrt ... wyvill, min/max, clamp, smoothstep, select, sign,
// lerp/mix, step, isoband) and vector functions (vec3, length, dot, distance, cross,
// normalize), each expanded into DAG nodes.
#include "elaborate.h"

#include <cmath>

namespace field::lang {

namespace {

Builtin constant(const char* name, std::function<Value(Call&)> handler) {
  Builtin b;
  b.name = name;
  b.kind = Builtin::Kind::Constant;
  b.arity = Arity::none();
  b.handler = std::move(handler);
  return b;
}

Value S(NodeId id) { return Value::scalar(id); }

NodeId dot(Dag& d, const Value& a, const Value& b) {
  return d.add(d.add(d.mul(a.v[0], b.v[0]), d.mul(a.v[1], b.v[1])), d.mul(a.v[2], b.v[2]));
}

NodeId len(Dag& d, const Value& a) { return d.make(Op::Sqrt, dot(d, a, a)); }

}  // namespace

NodeId clamp01(Dag& d, NodeId t) { return d.clamp(t, d.constant(0), d.constant(1)); }

std::vector<Builtin> mathBuiltins() {
  std::vector<Builtin> t;
  t.push_back(constant("p", [](Call& c) {
    Dag& d = c.dag();
    return Value::vec(d.x(), d.y(), d.z());
  }));
  t.push_back(constant("x", [](Call& c) { return S(c.dag().x()); }));
  t.push_back(constant("y", [](Call& c) { return S(c.dag().y()); }));
  t.push_back(constant("z", [](Call& c) { return S(c.dag().z()); }));
  t.push_back(constant("pi", [](Call& c) { return S(c.K(M_PI)); }));

  // ------------------------------------------------ scalar functions
  static const std::pair<const char*, Op> unary[] = {
      {"sqrt", Op::Sqrt}, {"exp", Op::Exp},     {"log", Op::Log},     {"sin", Op::Sin},
      {"cos", Op::Cos},   {"tan", Op::Tan},     {"asin", Op::Asin},   {"acos", Op::Acos},
      {"atan", Op::Atan}, {"abs", Op::Abs},     {"floor", Op::Floor}, {"ceil", Op::Ceil},
      {"wyvill", Op::Wyvill}};
  for (const auto& [name, op] : unary) {
    Op o = op;
    t.push_back(entry(name, Arity::exactly(1),
                         [o](Call& c) { return S(c.dag().make(o, c.scalar(0))); }));
  }
  t.push_back(entry("atan2", Arity::exactly(2), [](Call& c) {
    NodeId a = c.scalar(0);
    return S(c.dag().make(Op::Atan2, a, c.scalar(1)));
  }));
  t.push_back(entry("pow", Arity::exactly(2), [](Call& c) {
    NodeId a = c.scalar(0);
    return S(c.dag().pow(a, c.scalar(1)));
  }));
  t.push_back(entry("mod", Arity::exactly(2), [](Call& c) {
    NodeId a = c.scalar(0);
    return S(c.dag().make(Op::Mod, a, c.scalar(1)));
  }));
  for (const char* name : {"min", "max"}) {
    const bool isMin = name[1] == 'i';
    t.push_back(entry(name, Arity::atLeast(2), [isMin](Call& c) {
      Dag& d = c.dag();
      NodeId r = c.scalar(0);
      for (size_t i = 1; i < c.argc(); ++i) r = isMin ? d.min(r, c.scalar(i)) : d.max(r, c.scalar(i));
      return S(r);
    }));
  }
  t.push_back(entry("clamp", Arity::exactly(3), [](Call& c) {
    NodeId v = c.scalar(0), lo = c.scalar(1);
    return S(c.dag().clamp(v, lo, c.scalar(2)));
  }));
  t.push_back(entry("smoothstep", Arity::exactly(3), [](Call& c) {
    NodeId e0 = c.scalar(0), e1 = c.scalar(1);
    return S(c.dag().make(Op::Smoothstep, e0, e1, c.scalar(2)));
  }));
  t.push_back(entry("select", Arity::exactly(3), [](Call& c) {
    NodeId cond = c.scalar(0), a = c.scalar(1);
    return S(c.dag().select(cond, a, c.scalar(2)));
  }));
  t.push_back(entry("sign", Arity::exactly(1), [](Call& c) {
    Dag& d = c.dag();
    NodeId v = c.scalar(0), zero = d.constant(0);
    return S(d.sub(d.make(Op::Gt, v, zero), d.make(Op::Lt, v, zero)));
  }));
  for (const char* name : {"lerp", "mix"})
    t.push_back(entry(name, Arity::exactly(3), [](Call& c) {
      Dag& d = c.dag();
      NodeId a = c.scalar(0), b = c.scalar(1), s = c.scalar(2);
      return S(d.add(a, d.mul(d.sub(b, a), s)));
    }));
  t.push_back(entry("step", Arity::exactly(2), [](Call& c) {
    NodeId edge = c.scalar(0);
    return S(c.dag().make(Op::Ge, c.scalar(1), edge));
  }));
  t.push_back(entry("isoband", Arity::exactly(3), [](Call& c) {
    NodeId f = c.scalar(0);
    const Expr& le = c.at(1);
    if (le.kind != Expr::Kind::List)
      throw SceneError(le.loc, "argument 2 of 'isoband' must be a list of levels [l1, l2, ...]");
    if (le.args.empty()) throw SceneError(le.loc, "isoband needs at least one level");
    std::vector<double> levels;
    for (const ExprPtr& l : le.args) levels.push_back(c.el.constScalar(*l, c.sc, "an isoband level"));
    double width = c.constArg(2);
    if (!(width >= 0)) throw SceneError(c.at(2).loc, "the isoband width must not be negative");
    return S(c.dag().isoband(f, levels, width / 2));
  }));

  // ------------------------------------------------ vector functions
  t.push_back(entry("vec3", Arity::exactly(3), [](Call& c) {
    NodeId a = c.scalar(0), b = c.scalar(1);
    return Value::vec(a, b, c.scalar(2));
  }));
  t.push_back(entry("length", Arity::exactly(1),
                       [](Call& c) { return S(len(c.dag(), c.vec(0))); }));
  t.push_back(entry("dot", Arity::exactly(2), [](Call& c) {
    Value a = c.vec(0);
    return S(dot(c.dag(), a, c.vec(1)));
  }));
  t.push_back(entry("distance", Arity::exactly(2), [](Call& c) {
    Dag& d = c.dag();
    Value a = c.vec(0), b = c.vec(1);
    return S(len(d, Value::vec(d.sub(a.v[0], b.v[0]), d.sub(a.v[1], b.v[1]), d.sub(a.v[2], b.v[2]))));
  }));
  t.push_back(entry("cross", Arity::exactly(2), [](Call& c) {
    Dag& d = c.dag();
    Value a = c.vec(0), b = c.vec(1);
    return Value::vec(d.sub(d.mul(a.v[1], b.v[2]), d.mul(a.v[2], b.v[1])),
                      d.sub(d.mul(a.v[2], b.v[0]), d.mul(a.v[0], b.v[2])),
                      d.sub(d.mul(a.v[0], b.v[1]), d.mul(a.v[1], b.v[0])));
  }));
  t.push_back(entry("normalize", Arity::exactly(1), [](Call& c) {
    Dag& d = c.dag();
    Value a = c.vec(0);
    NodeId l = len(d, a);
    return Value::vec(d.div(a.v[0], l), d.div(a.v[1], l), d.div(a.v[2], l));
  }));
  return t;
}

}  // namespace field::lang
