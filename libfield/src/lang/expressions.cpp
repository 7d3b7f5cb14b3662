// Elaborating expressions: numbers, names (fn parameters, declarations, the builtin
// constants), operators, ?:, tuples and members, to scalar, vec3 or object Values;
// constant folding for arguments that must be constant, and the unknown-name errors.
// Calls go to builtins.cpp.
#include "elaborate.h"

#include <cfloat>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace field::lang {

void needNumeric(const Value& v, const Expr& at, const std::string& what) {
  if (v.type != Type::Scalar && v.type != Type::Vec3)
    throw SceneError(at.loc, what + " needs a scalar or vec3 operand, found " + typeName(v.type));
}

void needScalar(const Value& v, const Expr& at, const std::string& what) {
  if (v.type != Type::Scalar)
    throw SceneError(at.loc, what + " needs a scalar operand, found " + typeName(v.type));
}

// ---------------------------------------------------------------- constants

bool Elaborator::constOf(NodeId n, double& out) const {
  if (dag_->isConst(n)) {
    out = dag_->constValue(n);
    return true;
  }
  if (dag_->variesWithPoint(n)) return false;
  out = dag_->evalReference(n, 0, 0, 0);
  return true;
}

double Elaborator::constScalar(const Expr& e, const Scope* sc, const std::string& what) {
  Value v = eval(e, sc);
  if (v.type != Type::Scalar)
    throw SceneError(e.loc, what + " must be a scalar, found " + typeName(v.type));
  double out;
  if (!constOf(v.s, out))
    throw SceneError(e.loc, what + " must be a constant expression (it depends on the point p)");
  // The DAG saturates an infinite constant to +-DBL_MAX (and a NaN to 0): both ends of
  // the range mean an overflow, and a camera or light there is no camera or light.
  if (!(std::fabs(out) < DBL_MAX))
    throw SceneError(e.loc, what + " must be finite; it overflows to infinity");
  return out;
}

Vec3 Elaborator::constVec(const Expr& e, const Scope* sc, const std::string& what) {
  Value v = eval(e, sc);
  if (v.type != Type::Vec3)
    throw SceneError(e.loc, what + " must be a vec3, found " + typeName(v.type));
  double c[3];
  for (int i = 0; i < 3; ++i)
    if (!constOf(v.v[i], c[i]))
      throw SceneError(e.loc, what + " must be a constant expression (it depends on the point p)");
  for (int i = 0; i < 3; ++i)
    if (!(std::fabs(c[i]) < DBL_MAX))
      throw SceneError(e.loc, what + " must be finite; its component " + std::string(1, "xyz"[i]) +
                                  " overflows to infinity");
  return {c[0], c[1], c[2]};
}

double Elaborator::constPositive(const Expr& e, const Scope* sc, const std::string& what) {
  double v = constScalar(e, sc, what);
  if (!(v > 0)) throw SceneError(e.loc, what + " must be positive");
  return v;
}

// ---------------------------------------------------------------- expressions

void Elaborator::unknownName(const Expr& e, const std::set<std::string>* locals) {
  std::vector<std::string> cands = builtinNames(Builtin::Kind::Constant);
  for (const auto& kv : declIndex_)
    if (decls_[kv.second].kind != Decl::Kind::Fn) cands.push_back(kv.first);
  if (locals) cands.insert(cands.end(), locals->begin(), locals->end());
  throw SceneError(e.loc, "unknown name '" + e.name + "'" + suggestion(e.name, cands));
}

void Elaborator::unknownFunction(const Expr& e) {
  std::vector<std::string> cands = builtinNames(Builtin::Kind::Function);
  for (const auto& kv : declIndex_)
    if (decls_[kv.second].kind == Decl::Kind::Fn) cands.push_back(kv.first);
  throw SceneError(e.loc, "unknown function '" + e.name + "'" + suggestion(e.name, cands));
}

Value Elaborator::lookup(const Expr& e, const Scope* sc) {
  if (sc) {
    auto it = sc->vars.find(e.name);
    if (it != sc->vars.end()) return it->second;
  }
  auto it = declIndex_.find(e.name);
  if (it != declIndex_.end()) {
    if (decls_[it->second].kind == Decl::Kind::Fn)
      throw SceneError(e.loc, "'" + e.name + "' is a fn; call it as " + e.name + "(...)");
    return force(it->second, e.loc);
  }
  if (const Builtin* b = findBuiltin(e.name)) {
    if (b->kind == Builtin::Kind::Constant) {
      Call c{*this, *b, e, sc, {}};
      return b->handler(c);
    }
    throw SceneError(e.loc, "'" + e.name + "' is a builtin function; call it as " + e.name + "(...)");
  }
  std::set<std::string> locals;
  if (sc)
    for (const auto& kv : sc->vars) locals.insert(kv.first);
  unknownName(e, &locals);
}

Value Elaborator::eval(const Expr& e, const Scope* sc) {
  NestingGuard guard(depth_, kMaxElaboration, e.loc, "elaboration");
  switch (e.kind) {
    case Expr::Kind::Number: return Value::scalar(dag_->constant(e.number));
    case Expr::Kind::Name: return lookup(e, sc);
    case Expr::Kind::Call: return call(e, sc);
    case Expr::Kind::Unary: {
      Value a = eval(*e.args[0], sc);
      std::string what = "unary '" + e.op + "'";
      if (e.op == "!") {
        needScalar(a, *e.args[0], what);
        return Value::scalar(dag_->make(Op::Not, a.s));
      }
      needNumeric(a, *e.args[0], what);
      if (e.op == "+") return a;
      if (a.type == Type::Vec3)
        return Value::vec(dag_->neg(a.v[0]), dag_->neg(a.v[1]), dag_->neg(a.v[2]));
      return Value::scalar(dag_->neg(a.s));
    }
    case Expr::Kind::Binary: return binary(e, sc);
    case Expr::Kind::Ternary: {
      Value c = eval(*e.args[0], sc);
      needScalar(c, *e.args[0], "the condition of '?:'");
      Value a = eval(*e.args[1], sc);
      Value b = eval(*e.args[2], sc);
      double cv;
      if (constOf(c.s, cv)) return cv != 0 ? a : b;  // any type when decided statically
      if (a.type != b.type)
        throw SceneError(e.args[2]->loc, std::string("the branches of '?:' differ in type: ") +
                                             typeName(a.type) + " and " + typeName(b.type));
      if (a.type == Type::Scalar) return Value::scalar(dag_->select(c.s, a.s, b.s));
      if (a.type == Type::Vec3)
        return Value::vec(dag_->select(c.s, a.v[0], b.v[0]), dag_->select(c.s, a.v[1], b.v[1]),
                          dag_->select(c.s, a.v[2], b.v[2]));
      throw SceneError(e.args[1]->loc, std::string("a ") + typeName(a.type) +
                                           " can only be chosen by a constant condition");
    }
    case Expr::Kind::Tuple: {
      if (e.args.size() != 3)
        throw SceneError(e.loc, "a tuple (a, b, c) is a vec3 and needs 3 components, found " +
                                    std::to_string(e.args.size()));
      NodeId c[3];
      for (int i = 0; i < 3; ++i) {
        Value v = eval(*e.args[i], sc);
        if (v.type != Type::Scalar)
          throw SceneError(e.args[i]->loc, std::string("a vec3 component must be a scalar, found ") +
                                               typeName(v.type));
        c[i] = v.s;
      }
      return Value::vec(c[0], c[1], c[2]);
    }
    case Expr::Kind::String:
      throw SceneError(e.loc, "a string is only allowed as a file name or a named option "
                              "(volume(\"file\", interp = \"tricubic\"))");
    case Expr::Kind::List:
      throw SceneError(e.loc, "a list [...] is only allowed as the levels argument of isoband "
                              "or as a table of lut");
    case Expr::Kind::Member: {
      Value a = eval(*e.args[0], sc);
      if (a.type != Type::Vec3)
        throw SceneError(e.args[0]->loc, "'." + e.name + "' needs a vec3, found " + typeName(a.type));
      return Value::scalar(a.v[e.name == "x" ? 0 : e.name == "y" ? 1 : 2]);
    }
  }
  throw SceneError(e.loc, "internal error: unknown expression kind");
}

// The parser builds a + b + c + ... as a left-deep chain, as long as the sum is: walk its
// left spine with a loop, so a sum of 100 000 terms costs no stack. Operands are
// evaluated left to right, as by plain recursion, so the DAG is the same.
Value Elaborator::binary(const Expr& e, const Scope* sc) {
  std::vector<const Expr*> spine;
  const Expr* leftmost = &e;
  while (leftmost->kind == Expr::Kind::Binary) {
    spine.push_back(leftmost);
    leftmost = leftmost->args[0].get();
  }
  Value acc = eval(*leftmost, sc);
  for (auto it = spine.rbegin(); it != spine.rend(); ++it) {
    Value b = eval(*(*it)->args[1], sc);
    acc = applyBinary(**it, acc, b);
  }
  return acc;
}

Value Elaborator::applyBinary(const Expr& e, const Value& a, const Value& b) {
  const Expr& le = *e.args[0];
  const Expr& re = *e.args[1];
  const std::string& op = e.op;
  std::string what = "operator '" + op + "'";
  if (op == "+" || op == "-") {
    needNumeric(a, le, what);
    needNumeric(b, re, what);
    if (a.type != b.type)
      throw SceneError(e.loc, what + " cannot combine " + typeName(a.type) + " and " +
                                  typeName(b.type));
    Op o = op == "+" ? Op::Add : Op::Sub;
    if (a.type == Type::Scalar) return Value::scalar(dag_->make(o, a.s, b.s));
    return Value::vec(dag_->make(o, a.v[0], b.v[0]), dag_->make(o, a.v[1], b.v[1]),
                      dag_->make(o, a.v[2], b.v[2]));
  }
  if (op == "*") {
    needNumeric(a, le, what);
    needNumeric(b, re, what);
    if (a.type == Type::Scalar && b.type == Type::Scalar) return Value::scalar(dag_->mul(a.s, b.s));
    if (a.type == Type::Vec3 && b.type == Type::Vec3)
      throw SceneError(e.loc, "operator '*' cannot multiply two vec3s (use dot() or cross())");
    const Value& v = a.type == Type::Vec3 ? a : b;
    NodeId s = a.type == Type::Vec3 ? b.s : a.s;
    return Value::vec(dag_->mul(v.v[0], s), dag_->mul(v.v[1], s), dag_->mul(v.v[2], s));
  }
  if (op == "/") {
    needNumeric(a, le, what);
    needScalar(b, re, what + " (divisor)");
    if (a.type == Type::Scalar) return Value::scalar(dag_->div(a.s, b.s));
    return Value::vec(dag_->div(a.v[0], b.s), dag_->div(a.v[1], b.s), dag_->div(a.v[2], b.s));
  }
  needScalar(a, le, what);
  needScalar(b, re, what);
  if (op == "^") return Value::scalar(dag_->pow(a.s, b.s));
  static const std::map<std::string, Op> ops = {
      {"%", Op::Mod}, {"<", Op::Lt}, {"<=", Op::Le}, {">", Op::Gt}, {">=", Op::Ge},
      {"==", Op::Eq}, {"!=", Op::Ne}, {"&&", Op::And}, {"||", Op::Or}};
  return Value::scalar(dag_->make(ops.at(op), a.s, b.s));
}

}  // namespace field::lang
