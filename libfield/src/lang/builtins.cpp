// Calls: user fns (inlined) and builtins, dispatched through the ONE builtin table.
// The table concatenates every family's entries (builtins_math.cpp,
// builtins_procedural.cpp, builtins_spatial.cpp, builtins_discrete.cpp,
// scene_blocks.cpp); the "unknown function" and "is a builtin" checks, the named-option
// checks and the arity errors all read it. Also the Call accessors that evaluate and
// check a builtin's arguments.
#include "elaborate.h"

#include <algorithm>
#include <iterator>
#include <stdexcept>

namespace field::lang {

// ---------------------------------------------------------------- the table
// Indexed by name, so in alphabetical order: the "did you mean" suggestions take the
// first of equally close names, so that order is part of the messages.

const std::map<std::string, const Builtin*>& builtinIndex() {
  static const std::vector<Builtin> table = [] {
    std::vector<Builtin> all;
    for (auto family : {mathBuiltins, proceduralBuiltins, spatialBuiltins, discreteBuiltins,
                        sceneBuiltins}) {
      std::vector<Builtin> entries = family();
      all.insert(all.end(), std::make_move_iterator(entries.begin()),
                 std::make_move_iterator(entries.end()));
    }
    return all;
  }();
  static const std::map<std::string, const Builtin*> index = [] {
    std::map<std::string, const Builtin*> m;
    for (const Builtin& b : table)
      if (!m.emplace(b.name, &b).second)
        throw std::logic_error("builtin '" + b.name + "' is registered twice");
    return m;
  }();
  return index;
}

const Builtin* findBuiltin(const std::string& name) {
  auto it = builtinIndex().find(name);
  return it == builtinIndex().end() ? nullptr : it->second;
}

bool isBuiltin(const std::string& name, Builtin::Kind kind) {
  const Builtin* b = findBuiltin(name);
  return b && b->kind == kind;
}

std::vector<std::string> builtinNames(Builtin::Kind kind) {
  std::vector<std::string> names;
  for (const auto& [name, b] : builtinIndex())
    if (b->kind == kind) names.push_back(name);
  return names;
}

Builtin entry(std::string name, Arity arity, std::function<Value(Call&)> handler,
              std::string expects) {
  Builtin b;
  b.name = std::move(name);
  b.arity = arity;
  b.expects = std::move(expects);
  b.handler = std::move(handler);
  return b;
}

Builtin entryWithOptions(std::string name, std::vector<std::string> options, Arity arity,
                         std::string expects, std::function<Value(Call&)> handler) {
  Builtin b = entry(std::move(name), arity, std::move(handler), std::move(expects));
  b.options = std::move(options);
  b.countsPositional = true;
  return b;
}

// ---------------------------------------------------------------- calls

Value Elaborator::call(const Expr& e, const Scope* sc) {
  const Builtin* b = findBuiltin(e.name);
  const bool isFunction = b && b->kind == Builtin::Kind::Function;
  for (size_t i = 0; i < e.argNames.size(); ++i)
    if (!e.argNames[i].empty() && !(isFunction && !b->options.empty() && !declIndex_.count(e.name)))
      throw SceneError(e.args[i]->loc, "'" + e.name + "' takes no named arguments ('" +
                                           e.argNames[i] + " = ...')");
  if (sc && sc->vars.count(e.name))
    throw SceneError(e.loc, "'" + e.name + "' is a fn parameter, not a function");
  auto it = declIndex_.find(e.name);
  if (it != declIndex_.end()) {
    const Decl& d = decls_[it->second];
    if (d.kind != Decl::Kind::Fn)
      throw SceneError(e.loc, "'" + e.name + "' is a " + kindWord(d.kind) + ", not a function");
    return inlineFn(*d.stmt, e, sc);
  }
  if (isFunction) return builtin(*b, e, sc);
  unknownFunction(e);
}

Value Elaborator::inlineFn(const Stmt& fn, const Expr& e, const Scope* sc) {
  if (e.args.size() != fn.fnParams.size())
    throw SceneError(e.loc, "fn '" + fn.name + "' expects " +
                                plural(fn.fnParams.size(), "argument") + ", got " +
                                std::to_string(e.args.size()));
  for (size_t i = 0; i < fnStack_.size(); ++i) {
    if (fnStack_[i] == fn.name) {
      std::string chain;
      for (size_t j = i; j < fnStack_.size(); ++j) chain += fnStack_[j] + " -> ";
      throw SceneError(e.loc, "recursive fn '" + fn.name + "' (" + chain + fn.name +
                                  "): fns are inlined and cannot recurse");
    }
  }
  Scope inner;
  for (size_t i = 0; i < e.args.size(); ++i) {
    Value v = eval(*e.args[i], sc);
    inner.vars[fn.fnParams[i]] = v;
  }
  fnStack_.push_back(fn.name);
  Value r = eval(*fn.expr, &inner);
  fnStack_.pop_back();
  return r;
}

// The options are checked first, then the number of positional arguments, then the
// entry's handler evaluates and checks the arguments themselves.
Value Elaborator::builtin(const Builtin& b, const Expr& e, const Scope* sc) {
  Call c{*this, b, e, sc, splitArgs(e, b.options)};
  if (!b.arity.allows(c.argc())) c.arityError();
  return b.handler(c);
}

// ---------------------------------------------------------------- named arguments

CallArgs Elaborator::splitArgs(const Expr& e, const std::vector<std::string>& allowed) {
  CallArgs r;
  for (size_t i = 0; i < e.args.size(); ++i) {
    const std::string key = i < e.argNames.size() ? e.argNames[i] : std::string();
    if (key.empty()) {
      r.pos.push_back(e.args[i].get());
      continue;
    }
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string list;
      for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw SceneError(e.args[i]->loc, "'" + e.name + "' has no option '" + key + "'" +
                                           suggestion(key, allowed) + " (options: " + list + ")");
    }
    if (r.named.count(key))
      throw SceneError(e.args[i]->loc, "option '" + key + "' given twice");
    r.named[key] = e.args[i].get();
  }
  return r;
}

std::string stringArg(const Expr& x, const std::string& what) {
  if (x.kind != Expr::Kind::String)
    throw SceneError(x.loc, what + " must be a string in double quotes");
  return x.name;
}

// ---------------------------------------------------------------- a builtin's arguments

Dag& Call::dag() const { return el.dag(); }

NodeId Call::K(double v) const { return el.dag().constant(v); }

const Expr* Call::option(const std::string& key) const {
  auto it = a.named.find(key);
  return it == a.named.end() ? nullptr : it->second;
}

std::string Call::argName(size_t i) const {
  return "argument " + std::to_string(i + 1) + " of '" + fn.name + "'";
}

Value Call::arg(size_t i) const { return el.eval(at(i), sc); }

NodeId Call::scalar(size_t i) const {
  Value v = arg(i);
  if (v.type != Type::Scalar)
    throw SceneError(at(i).loc, argName(i) + " must be a scalar, found " + typeName(v.type));
  return v.s;
}

Value Call::vec(size_t i) const {
  Value v = arg(i);
  if (v.type != Type::Vec3)
    throw SceneError(at(i).loc, argName(i) + " must be a vec3, found " + typeName(v.type));
  return v;
}

Value Call::point(size_t i) const {
  Value v = arg(i);
  if (v.type != Type::Vec3)
    throw SceneError(at(i).loc, argName(i) + " must be a vec3 point, found " + typeName(v.type));
  return v;
}

SpatialObject Call::object(size_t i) const {
  Value v = arg(i);
  if (v.type != Type::Object)
    throw SceneError(at(i).loc, argName(i) + " must be an object, found " + typeName(v.type));
  return v.obj;
}

double Call::constArg(size_t i) const { return el.constScalar(at(i), sc, argName(i)); }

double Call::positiveArg(size_t i) const { return el.constPositive(at(i), sc, argName(i)); }

double Call::openUnit(size_t i) const {
  double v = constArg(i);
  if (!(v > 0 && v < 1))
    throw SceneError(at(i).loc, argName(i) + " must be between 0 and 1 (exclusive)");
  return v;
}

// "'clamp' expects 3 arguments, got 2"; builtins with options count positional
// arguments: "'volume' expects one file name and named options, ..., got 2 positional
// arguments".
void Call::arityError() const {
  std::string expected = fn.expects;
  if (expected.empty())
    expected = fn.arity.max == Arity::kMany ? "at least " + plural(fn.arity.min, "argument")
                                            : plural(fn.arity.min, "argument");
  std::string got = fn.countsPositional ? plural(argc(), "positional argument")
                                        : std::to_string(argc());
  throw SceneError(e.loc, "'" + fn.name + "' expects " + expected + ", got " + got);
}

}  // namespace field::lang
