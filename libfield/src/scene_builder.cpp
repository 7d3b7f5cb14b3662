// Elaborates parsed .cvg programs into a Scene: collects every declaration (across
// includes) first, then elaborates lazily with memoisation, so declarations may appear
// in any order. See docs/scene-language.md.
#include "field/cvg.h"
#include "field/dataset_loader.h"
#include "field/image_volume.h"
#include "field/lexer.h"
#include "field/parser.h"
#include "field/scene.h"
#include "field/transform.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <unordered_map>
#include <sstream>

namespace field {

namespace {

namespace fs = std::filesystem;

enum class Type { Scalar, Vec3, Object, List };

const char* typeName(Type t) {
  switch (t) {
    case Type::Scalar: return "scalar";
    case Type::Vec3: return "vec3";
    case Type::Object: return "object";
    case Type::List: return "list";
  }
  return "?";
}

struct Value {
  Type type = Type::Scalar;
  NodeId s = kNoNode;
  NodeId v[3] = {kNoNode, kNoNode, kNoNode};
  SpatialObject obj;

  static Value scalar(NodeId n) {
    Value r;
    r.s = n;
    return r;
  }
  static Value vec(NodeId a, NodeId b, NodeId c) {
    Value r;
    r.type = Type::Vec3;
    r.v[0] = a;
    r.v[1] = b;
    r.v[2] = c;
    return r;
  }
  static Value object(const SpatialObject& o) {
    Value r;
    r.type = Type::Object;
    r.obj = o;
    return r;
  }
};

// Bindings of a user fn's parameters while its body is inlined.
struct Scope {
  std::map<std::string, Value> vars;
};

struct Decl {
  enum class Kind { Param, Fn, Field, Object };
  Kind kind = Kind::Param;
  const Stmt* stmt = nullptr;
  int state = 0;  // 0: not elaborated, 1: in progress, 2: done
  Value value;
};

const char* kindWord(Decl::Kind k) {
  switch (k) {
    case Decl::Kind::Param: return "param";
    case Decl::Kind::Fn: return "fn";
    case Decl::Kind::Field: return "field";
    case Decl::Kind::Object: return "object";
  }
  return "?";
}

const std::set<std::string>& builtinConstants() {
  static const std::set<std::string> s = {"p", "x", "y", "z", "pi"};
  return s;
}

const std::set<std::string>& builtinFunctions() {
  static const std::set<std::string> s = {
      "sqrt", "exp", "log", "sin", "cos", "tan", "asin", "acos", "atan", "atan2",
      "abs", "floor", "ceil", "min", "max", "clamp", "pow", "mod", "smoothstep",
      "select", "wyvill", "isoband", "sign", "lerp", "mix", "step", "vec3",
      "length", "dot", "cross", "normalize", "distance", "union", "intersection",
      "intersect", "difference", "blend", "fog_union", "trim", "cap", "translate",
      "scale", "rotate", "noise", "fbm", "turbulence", "bias", "gain", "stripes", "checker",
      "wood", "marble", "ramp", "lut", "volume", "image", "images", "warp", "twist", "bend", "taper", "open_up", "toggle"};
  return s;
}

std::string locString(const SourceLoc& l) {
  if (!l.file) return "<command line>";
  return l.file->path + ":" + std::to_string(l.line) + ":" + std::to_string(l.column);
}

size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string suggestion(const std::string& name, const std::vector<std::string>& candidates) {
  std::string best;
  size_t bestD = 3;
  for (const std::string& c : candidates) {
    size_t d = editDistance(name, c);
    bool close = (d == 1 && name.size() >= 2) || (d == 2 && name.size() >= 5);
    if (d < bestD && close) {
      bestD = d;
      best = c;
    }
  }
  return best.empty() ? std::string() : "; did you mean '" + best + "'?";
}

bool parseNumber(const std::string& text, double& out) {
  if (text.empty()) return false;
  const char* b = text.c_str();
  char* end = nullptr;
  errno = 0;
  double v = std::strtod(b, &end);
  if (end == b || *end != '\0' || errno == ERANGE || !std::isfinite(v)) return false;
  out = v;
  return true;
}

std::string trim(const std::string& s) {
  size_t b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  size_t e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

std::string plural(size_t n, const char* word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

class Builder {
 public:
  explicit Builder(const ParamOverrides& overrides) : overrides_(overrides) {}

  Scene build(const std::string& path, const std::string& text) {
    scene_.dag = std::make_shared<Dag>();
    dag_ = scene_.dag.get();
    scene_.path = path;
    addFile(path, text, nullptr);
    checkOverrides();
    for (const Decl& d : decls_)
      if (d.kind == Decl::Kind::Fn) checkFnNames(*d.stmt);
    for (size_t i = 0; i < decls_.size(); ++i)
      if (decls_[i].kind != Decl::Kind::Fn) force(i, decls_[i].stmt->nameLoc);
    for (size_t i = 0; i < decls_.size(); ++i) {
      const Decl& d = decls_[i];
      if (d.kind == Decl::Kind::Field) scene_.fields[d.stmt->name] = d.value.s;
      if (d.kind == Decl::Kind::Object) scene_.objects[d.stmt->name] = d.value.obj;
    }
    if (cameraStmt_) buildCamera(*cameraStmt_);
    for (const Stmt* l : lightStmts_) buildLight(*l);
    if (renderStmt_) buildRender(*renderStmt_);
    if (nprStmt_) buildNpr(*nprStmt_);
    buildRoot();
    return std::move(scene_);
  }

 private:
  const ParamOverrides& overrides_;
  std::map<std::string, double> overrideValues_;
  Scene scene_;
  Dag* dag_ = nullptr;
  std::vector<std::unique_ptr<SourceUnit>> programs_;
  std::vector<std::string> includeStack_;  // canonical paths
  std::vector<std::string> includeStackShown_;
  std::set<std::string> loaded_;
  std::map<std::string, size_t> declIndex_;
  std::vector<Decl> decls_;
  std::vector<size_t> inProgress_;
  std::vector<std::string> fnStack_;
  const Stmt* sceneStmt_ = nullptr;
  const Stmt* cameraStmt_ = nullptr;
  const Stmt* renderStmt_ = nullptr;
  const Stmt* nprStmt_ = nullptr;
  std::vector<const Stmt*> lightStmts_;
  std::map<std::string, std::vector<DatasetPtr>> datasets_;  // by file and options

  // ---------------------------------------------------------------- files, declarations

  static std::string canonicalKey(const std::string& path) {
    std::error_code ec;
    fs::path c = fs::weakly_canonical(fs::absolute(fs::path(path), ec), ec);
    if (ec) return fs::path(path).lexically_normal().string();
    return c.string();
  }

  void addFile(const std::string& path, const std::string& text, const Stmt* includedBy) {
    std::string key = canonicalKey(path);
    if (includedBy && loaded_.count(key)) return;  // included before: include-once
    loaded_.insert(key);
    scene_.files.push_back(path);
    auto file = std::make_shared<const SourceFile>(path, text);
    programs_.push_back(std::make_unique<SourceUnit>(parseSourceUnit(file)));
    const SourceUnit& prog = *programs_.back();
    includeStack_.push_back(key);
    includeStackShown_.push_back(path);
    for (const Stmt& st : prog.stmts) {
      switch (st.kind) {
        case Stmt::Kind::Include: include(st, path); break;
        case Stmt::Kind::Param: declare(st, Decl::Kind::Param); break;
        case Stmt::Kind::Fn: declare(st, Decl::Kind::Fn); break;
        case Stmt::Kind::Field: declare(st, Decl::Kind::Field); break;
        case Stmt::Kind::ObjectBlock:
        case Stmt::Kind::ObjectTerm: declare(st, Decl::Kind::Object); break;
        case Stmt::Kind::Scene: single(sceneStmt_, st, "scene = ..."); break;
        case Stmt::Kind::Camera: single(cameraStmt_, st, "camera"); break;
        case Stmt::Kind::Render: single(renderStmt_, st, "render"); break;
        case Stmt::Kind::Npr: single(nprStmt_, st, "npr"); break;
        case Stmt::Kind::Light: lightStmts_.push_back(&st); break;
      }
    }
    includeStack_.pop_back();
    includeStackShown_.pop_back();
  }

  void include(const Stmt& st, const std::string& fromPath) {
    fs::path target(st.name);
    if (target.is_relative()) target = fs::path(fromPath).parent_path() / target;
    std::string shown = target.lexically_normal().string();
    std::string key = canonicalKey(shown);
    for (size_t i = 0; i < includeStack_.size(); ++i) {
      if (includeStack_[i] == key) {
        std::string chain;
        for (size_t j = i; j < includeStackShown_.size(); ++j) chain += includeStackShown_[j] + " -> ";
        throw SceneError(st.nameLoc, "include cycle: " + chain + shown);
      }
    }
    if (loaded_.count(key)) return;
    std::ifstream in(shown, std::ios::binary);
    if (!in) {
      int err = errno;
      throw SceneError(st.nameLoc, "cannot read included file '" + shown + "': " +
                                       std::strerror(err ? err : ENOENT));
    }
    std::ostringstream ss;
    ss << in.rdbuf();
    addFile(shown, ss.str(), &st);
  }

  void single(const Stmt*& slot, const Stmt& st, const char* what) {
    if (slot)
      throw SceneError(st.loc, std::string("duplicate '") + what + "' statement (first at " +
                                   locString(slot->loc) + ")");
    slot = &st;
  }

  void declare(const Stmt& st, Decl::Kind kind) {
    if (builtinConstants().count(st.name) || builtinFunctions().count(st.name))
      throw SceneError(st.nameLoc, "'" + st.name + "' is a builtin and cannot be redefined");
    auto it = declIndex_.find(st.name);
    if (it != declIndex_.end()) {
      const Decl& first = decls_[it->second];
      throw SceneError(st.nameLoc, "duplicate declaration of '" + st.name + "' (first declared as " +
                                       kindWord(first.kind) + " at " +
                                       locString(first.stmt->nameLoc) + ")");
    }
    Decl d;
    d.kind = kind;
    d.stmt = &st;
    declIndex_[st.name] = decls_.size();
    decls_.push_back(d);
  }

  void checkOverrides() {
    std::vector<std::string> params;
    for (const Decl& d : decls_)
      if (d.kind == Decl::Kind::Param) params.push_back(d.stmt->name);
    for (const auto& kv : overrides_) {
      auto it = declIndex_.find(kv.first);
      if (it == declIndex_.end() || decls_[it->second].kind != Decl::Kind::Param) {
        std::string list;
        for (const std::string& p : params) list += (list.empty() ? "" : ", ") + p;
        throw SceneError("--set: the scene has no param '" + kv.first + "' (" +
                         (params.empty() ? std::string("it declares no params")
                                         : "params: " + list) +
                         ")");
      }
      double v;
      if (!parseNumber(trim(kv.second), v))
        throw SceneError("--set " + kv.first + "=" + kv.second + ": '" + kv.second +
                         "' is not a number");
      overrideValues_[kv.first] = v;
    }
  }

  // Unused fns are still checked for unknown names.
  void checkFnNames(const Stmt& fn) {
    std::set<std::string> locals(fn.fnParams.begin(), fn.fnParams.end());
    std::function<void(const Expr&)> walk = [&](const Expr& e) {
      if (e.kind == Expr::Kind::Name) {
        if (!locals.count(e.name) && !declIndex_.count(e.name) &&
            !builtinConstants().count(e.name))
          unknownName(e, &locals);
      } else if (e.kind == Expr::Kind::Call) {
        if (!declIndex_.count(e.name) && !builtinFunctions().count(e.name)) unknownFunction(e);
      }
      for (const ExprPtr& a : e.args) walk(*a);
    };
    walk(*fn.expr);
  }

  // ---------------------------------------------------------------- lazy elaboration

  const Value& force(size_t idx, const SourceLoc& refLoc) {
    Decl& d = decls_[idx];
    if (d.state == 2) return d.value;
    if (d.state == 1) {
      size_t start = 0;
      while (inProgress_[start] != idx) ++start;
      std::string chain;
      bool sameKind = true;
      for (size_t i = start; i < inProgress_.size(); ++i) {
        chain += decls_[inProgress_[i]].stmt->name + " -> ";
        if (decls_[inProgress_[i]].kind != d.kind) sameKind = false;
      }
      chain += d.stmt->name;
      std::string what = sameKind ? std::string(kindWord(d.kind)) + "s" : "declarations";
      throw SceneError(refLoc, "cycle between " + what + ": " + chain);
    }
    d.state = 1;
    inProgress_.push_back(idx);
    const Stmt& st = *d.stmt;
    Value v;
    switch (d.kind) {
      case Decl::Kind::Param: {
        auto ov = overrideValues_.find(st.name);
        double value;
        if (ov != overrideValues_.end()) {
          value = ov->second;
        } else {
          value = constScalar(*st.expr, nullptr, "param '" + st.name + "'");
        }
        scene_.params[st.name] = value;
        v = Value::scalar(dag_->constant(value));
        break;
      }
      case Decl::Kind::Field: {
        v = eval(*st.expr, nullptr);
        if (v.type != Type::Scalar)
          throw SceneError(st.expr->loc, "field '" + st.name + "' must be a scalar expression, found " +
                                             typeName(v.type));
        break;
      }
      case Decl::Kind::Object:
        v = st.kind == Stmt::Kind::ObjectBlock ? objectBlock(st) : objectTerm(st);
        break;
      case Decl::Kind::Fn: break;  // never forced
    }
    inProgress_.pop_back();
    Decl& dd = decls_[idx];  // decls_ does not grow during elaboration, but be safe
    dd.value = v;
    dd.state = 2;
    return dd.value;
  }

  Value objectBlock(const Stmt& st) {
    SpatialObject o;
    std::map<std::string, const BlockEntry*> seen;
    std::map<std::string, NodeId> flags;
    for (const BlockEntry& e : st.entries) {
      auto it = seen.find(e.key);
      if (it != seen.end())
        throw SceneError(e.keyLoc, "attribute '" + e.key + "' set twice in object '" + st.name +
                                       "' (first at " + locString(it->second->keyLoc) + ")");
      seen[e.key] = &e;
      Value v = eval(*e.value, nullptr);
      if (v.type != Type::Scalar)
        throw SceneError(e.value->loc, "attribute '" + e.key + "' must be a scalar field, found " +
                                           typeName(v.type));
      if (e.key == "opacity") o.opacity = v.s;
      else if (isEffectFlag(e.key)) flags[e.key] = v.s;
      else o.attributes[e.key] = v.s;
    }
    if (o.opacity == kNoNode)
      throw SceneError(st.nameLoc, "object '" + st.name + "' has no 'opacity' attribute");
    return Value::object(applyFlags(o, flags));
  }

  // ---------------------------------------------------------------- effect flags
  // vlib's vlToggle: which rays see an object. `visible` (primary rays), `in_reflections`
  // (reflected and refracted rays), `casts_shadows` (shadow rays) scale the opacity that
  // class of rays sees; `refracts` scales the refraction field; `receives_shadows` is an
  // attribute (1: lit through shadow rays, 0: unoccluded) and is scaled too. Values are
  // fields, clamped to [0, 1]; usually the constants 0 and 1.
  static bool isEffectFlag(const std::string& k) {
    return k == "visible" || k == "in_reflections" || k == "casts_shadows" || k == "refracts";
  }
  static const std::vector<std::string>& toggleOptions() {
    static const std::vector<std::string> k = {"visible", "in_reflections", "casts_shadows",
                                               "receives_shadows", "refracts"};
    return k;
  }

  SpatialObject applyFlags(SpatialObject o, const std::map<std::string, NodeId>& flags) {
    Dag& d = *dag_;
    auto unit = [&](NodeId f) { return d.clamp(f, d.constant(0), d.constant(1)); };
    auto isOne = [&](NodeId f) { return d.isConst(f) && d.constValue(f) >= 1.0; };
    static const std::pair<const char*, RayClass> kViews[] = {
        {"visible", RayClass::Primary},
        {"in_reflections", RayClass::Secondary},
        {"casts_shadows", RayClass::Shadow}};
    for (const auto& [name, cls] : kViews) {
      auto it = flags.find(name);
      if (it == flags.end() || isOne(it->second)) continue;
      o.views[int(cls)] = d.mul(o.view(cls), unit(it->second));
    }
    for (const char* name : {"refracts", "receives_shadows"}) {
      auto it = flags.find(name);
      if (it == flags.end() || isOne(it->second)) continue;
      const std::string attr = std::string(name) == "refracts" ? "refraction" : name;
      if (attr == "refraction" && !o.has(attr)) continue;  // refracts nothing anyway
      o.attributes[attr] = d.mul(o.getOrDefault(d, attr), unit(it->second));
    }
    return o;
  }

  // toggle(object, visible = 0, casts_shadows = 1, ...): the object with effect flags.
  Value toggle(const Expr& e, const Scope* sc) {
    CallArgs a = splitArgs(e, toggleOptions());
    if (a.pos.size() != 1)
      throw SceneError(e.loc, "'toggle' expects one object and flags, e.g. "
                              "toggle(tank, visible = 0), got " +
                                  plural(a.pos.size(), "positional argument"));
    Value v = eval(*a.pos[0], sc);
    if (v.type != Type::Object)
      throw SceneError(a.pos[0]->loc,
                       std::string("argument 1 of 'toggle' must be an object, found ") +
                           typeName(v.type));
    if (a.named.empty())
      throw SceneError(e.loc, "'toggle' without flags does nothing (flags: visible, "
                              "in_reflections, casts_shadows, receives_shadows, refracts)");
    std::map<std::string, NodeId> flags;
    for (const auto& [key, x] : a.named) {
      Value f = eval(*x, sc);
      if (f.type != Type::Scalar)
        throw SceneError(x->loc, "flag '" + key + "' must be a scalar, found " + typeName(f.type));
      flags[key] = f.s;
    }
    return Value::object(applyFlags(v.obj, flags));
  }

  Value objectTerm(const Stmt& st) {
    Value v = eval(*st.expr, nullptr);
    if (v.type != Type::Object)
      throw SceneError(st.expr->loc, "object '" + st.name + "' must be an object term, found " +
                                         typeName(v.type));
    return v;
  }

  void buildRoot() {
    if (sceneStmt_) {
      Value v = eval(*sceneStmt_->expr, nullptr);
      if (v.type != Type::Object)
        throw SceneError(sceneStmt_->expr->loc,
                         std::string("'scene' must be an object term, found ") + typeName(v.type));
      scene_.root = v.obj;
      return;
    }
    bool any = false;
    for (const Decl& d : decls_) {
      if (d.kind != Decl::Kind::Object) continue;
      scene_.root = any ? cvgCombine(*dag_, CvgOp::Union, scene_.root, d.value.obj) : d.value.obj;
      any = true;
    }
    if (!any) throw SceneError("scene '" + scene_.path + "' declares no objects");
  }

  // ---------------------------------------------------------------- constants

  bool constOf(NodeId n, double& out) const {
    if (dag_->isConst(n)) {
      out = dag_->constValue(n);
      return true;
    }
    for (NodeId id : dag_->topoOrder({n})) {
      Op op = dag_->node(id).op;
      if (op == Op::X || op == Op::Y || op == Op::Z || op == Op::Var) return false;
    }
    out = dag_->evalReference(n, 0, 0, 0);
    return true;
  }

  double constScalar(const Expr& e, const Scope* sc, const std::string& what) {
    Value v = eval(e, sc);
    if (v.type != Type::Scalar)
      throw SceneError(e.loc, what + " must be a scalar, found " + typeName(v.type));
    double out;
    if (!constOf(v.s, out))
      throw SceneError(e.loc, what + " must be a constant expression (it depends on the point p)");
    return out;
  }

  Vec3 constVec(const Expr& e, const Scope* sc, const std::string& what) {
    Value v = eval(e, sc);
    if (v.type != Type::Vec3)
      throw SceneError(e.loc, what + " must be a vec3, found " + typeName(v.type));
    double c[3];
    for (int i = 0; i < 3; ++i)
      if (!constOf(v.v[i], c[i]))
        throw SceneError(e.loc, what + " must be a constant expression (it depends on the point p)");
    return {c[0], c[1], c[2]};
  }

  // ---------------------------------------------------------------- expressions

  [[noreturn]] void unknownName(const Expr& e, const std::set<std::string>* locals) {
    std::vector<std::string> cands(builtinConstants().begin(), builtinConstants().end());
    for (const auto& kv : declIndex_)
      if (decls_[kv.second].kind != Decl::Kind::Fn) cands.push_back(kv.first);
    if (locals) cands.insert(cands.end(), locals->begin(), locals->end());
    throw SceneError(e.loc, "unknown name '" + e.name + "'" + suggestion(e.name, cands));
  }

  [[noreturn]] void unknownFunction(const Expr& e) {
    std::vector<std::string> cands(builtinFunctions().begin(), builtinFunctions().end());
    for (const auto& kv : declIndex_)
      if (decls_[kv.second].kind == Decl::Kind::Fn) cands.push_back(kv.first);
    throw SceneError(e.loc, "unknown function '" + e.name + "'" + suggestion(e.name, cands));
  }

  Value lookup(const Expr& e, const Scope* sc) {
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
    if (e.name == "p") return Value::vec(dag_->x(), dag_->y(), dag_->z());
    if (e.name == "x") return Value::scalar(dag_->x());
    if (e.name == "y") return Value::scalar(dag_->y());
    if (e.name == "z") return Value::scalar(dag_->z());
    if (e.name == "pi") return Value::scalar(dag_->constant(M_PI));
    if (builtinFunctions().count(e.name))
      throw SceneError(e.loc, "'" + e.name + "' is a builtin function; call it as " + e.name + "(...)");
    std::set<std::string> locals;
    if (sc)
      for (const auto& kv : sc->vars) locals.insert(kv.first);
    unknownName(e, &locals);
  }

  static void needNumeric(const Value& v, const Expr& at, const std::string& what) {
    if (v.type != Type::Scalar && v.type != Type::Vec3)
      throw SceneError(at.loc, what + " needs a scalar or vec3 operand, found " + typeName(v.type));
  }
  static void needScalar(const Value& v, const Expr& at, const std::string& what) {
    if (v.type != Type::Scalar)
      throw SceneError(at.loc, what + " needs a scalar operand, found " + typeName(v.type));
  }

  Value eval(const Expr& e, const Scope* sc) {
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

  Value binary(const Expr& e, const Scope* sc) {
    const Expr& le = *e.args[0];
    const Expr& re = *e.args[1];
    Value a = eval(le, sc);
    Value b = eval(re, sc);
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

  // ---------------------------------------------------------------- calls

  // Builtins that take `key = value` options.
  static bool takesNamedArgs(const std::string& n) {
    return n == "volume" || n == "image" || n == "images" || n == "twist" || n == "taper" ||
           n == "open_up" || n == "toggle";
  }

  Value call(const Expr& e, const Scope* sc) {
    for (size_t i = 0; i < e.argNames.size(); ++i)
      if (!e.argNames[i].empty() && !(builtinFunctions().count(e.name) && takesNamedArgs(e.name) &&
                                      !declIndex_.count(e.name)))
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
    if (builtinFunctions().count(e.name)) return builtin(e, sc);
    unknownFunction(e);
  }

  Value inlineFn(const Stmt& fn, const Expr& e, const Scope* sc) {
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

  Value builtin(const Expr& e, const Scope* sc) {
    const std::string& n = e.name;
    const size_t argc = e.args.size();
    auto arityError = [&](const std::string& expected) {
      throw SceneError(e.loc, "'" + n + "' expects " + expected + ", got " + std::to_string(argc));
    };
    auto exactly = [&](size_t k) {
      if (argc != k) arityError(plural(k, "argument"));
    };
    auto atLeast = [&](size_t k) {
      if (argc < k) arityError("at least " + plural(k, "argument"));
    };
    auto arg = [&](size_t i) { return eval(*e.args[i], sc); };
    auto scalar = [&](size_t i) {
      Value v = arg(i);
      if (v.type != Type::Scalar)
        throw SceneError(e.args[i]->loc, "argument " + std::to_string(i + 1) + " of '" + n +
                                             "' must be a scalar, found " + typeName(v.type));
      return v.s;
    };
    auto vec = [&](size_t i) {
      Value v = arg(i);
      if (v.type != Type::Vec3)
        throw SceneError(e.args[i]->loc, "argument " + std::to_string(i + 1) + " of '" + n +
                                             "' must be a vec3, found " + typeName(v.type));
      return v;
    };
    auto object = [&](size_t i) {
      Value v = arg(i);
      if (v.type != Type::Object)
        throw SceneError(e.args[i]->loc, "argument " + std::to_string(i + 1) + " of '" + n +
                                             "' must be an object, found " + typeName(v.type));
      return v.obj;
    };
    auto constArg = [&](size_t i) {
      return constScalar(*e.args[i], sc, "argument " + std::to_string(i + 1) + " of '" + n + "'");
    };
    auto S = [](NodeId id) { return Value::scalar(id); };
    Dag& d = *dag_;

    static const std::map<std::string, Op> unary = {
        {"sqrt", Op::Sqrt}, {"exp", Op::Exp},     {"log", Op::Log},     {"sin", Op::Sin},
        {"cos", Op::Cos},   {"tan", Op::Tan},     {"asin", Op::Asin},   {"acos", Op::Acos},
        {"atan", Op::Atan}, {"abs", Op::Abs},     {"floor", Op::Floor}, {"ceil", Op::Ceil},
        {"wyvill", Op::Wyvill}};
    auto u = unary.find(n);
    if (u != unary.end()) {
      exactly(1);
      return S(d.make(u->second, scalar(0)));
    }
    if (n == "atan2") { exactly(2); NodeId a = scalar(0); return S(d.make(Op::Atan2, a, scalar(1))); }
    if (n == "pow") { exactly(2); NodeId a = scalar(0); return S(d.pow(a, scalar(1))); }
    if (n == "mod") { exactly(2); NodeId a = scalar(0); return S(d.make(Op::Mod, a, scalar(1))); }
    if (n == "min" || n == "max") {
      atLeast(2);
      NodeId r = scalar(0);
      for (size_t i = 1; i < argc; ++i) r = n == "min" ? d.min(r, scalar(i)) : d.max(r, scalar(i));
      return S(r);
    }
    if (n == "clamp") {
      exactly(3);
      NodeId v = scalar(0), lo = scalar(1);
      return S(d.clamp(v, lo, scalar(2)));
    }
    if (n == "smoothstep") {
      exactly(3);
      NodeId e0 = scalar(0), e1 = scalar(1);
      return S(d.make(Op::Smoothstep, e0, e1, scalar(2)));
    }
    if (n == "select") {
      exactly(3);
      NodeId c = scalar(0), a = scalar(1);
      return S(d.select(c, a, scalar(2)));
    }
    if (n == "sign") {
      exactly(1);
      NodeId v = scalar(0), zero = d.constant(0);
      return S(d.sub(d.make(Op::Gt, v, zero), d.make(Op::Lt, v, zero)));
    }
    if (n == "lerp" || n == "mix") {
      exactly(3);
      NodeId a = scalar(0), b = scalar(1), t = scalar(2);
      return S(d.add(a, d.mul(d.sub(b, a), t)));
    }
    if (n == "step") {
      exactly(2);
      NodeId edge = scalar(0);
      return S(d.make(Op::Ge, scalar(1), edge));
    }
    if (n == "isoband") {
      exactly(3);
      NodeId f = scalar(0);
      const Expr& le = *e.args[1];
      if (le.kind != Expr::Kind::List)
        throw SceneError(le.loc, "argument 2 of 'isoband' must be a list of levels [l1, l2, ...]");
      if (le.args.empty()) throw SceneError(le.loc, "isoband needs at least one level");
      std::vector<double> levels;
      for (const ExprPtr& l : le.args) levels.push_back(constScalar(*l, sc, "an isoband level"));
      double width = constArg(2);
      if (!(width >= 0))
        throw SceneError(e.args[2]->loc, "the isoband width must not be negative");
      return S(d.isoband(f, levels, width / 2));
    }
    if (n == "vec3") {
      exactly(3);
      NodeId a = scalar(0), b = scalar(1);
      return Value::vec(a, b, scalar(2));
    }
    auto dot = [&](const Value& a, const Value& b) {
      return d.add(d.add(d.mul(a.v[0], b.v[0]), d.mul(a.v[1], b.v[1])), d.mul(a.v[2], b.v[2]));
    };
    auto len = [&](const Value& a) { return d.make(Op::Sqrt, dot(a, a)); };
    if (n == "length") { exactly(1); return S(len(vec(0))); }
    if (n == "dot") { exactly(2); Value a = vec(0); return S(dot(a, vec(1))); }
    if (n == "distance") {
      exactly(2);
      Value a = vec(0), b = vec(1);
      return S(len(Value::vec(d.sub(a.v[0], b.v[0]), d.sub(a.v[1], b.v[1]), d.sub(a.v[2], b.v[2]))));
    }
    if (n == "cross") {
      exactly(2);
      Value a = vec(0), b = vec(1);
      return Value::vec(d.sub(d.mul(a.v[1], b.v[2]), d.mul(a.v[2], b.v[1])),
                        d.sub(d.mul(a.v[2], b.v[0]), d.mul(a.v[0], b.v[2])),
                        d.sub(d.mul(a.v[0], b.v[1]), d.mul(a.v[1], b.v[0])));
    }
    if (n == "normalize") {
      exactly(1);
      Value a = vec(0);
      NodeId l = len(a);
      return Value::vec(d.div(a.v[0], l), d.div(a.v[1], l), d.div(a.v[2], l));
    }
    if (Value r; procedural(e, sc, r)) return r;
    if (Value r; discrete(e, sc, r)) return r;
    if (Value r; spatialMap(e, sc, r)) return r;
    if (n == "toggle") return toggle(e, sc);
    CvgOp cop;
    if (cvgOpFromName(n, cop)) {
      bool variadic = cop == CvgOp::Union || cop == CvgOp::Intersection ||
                      cop == CvgOp::Blend || cop == CvgOp::FogUnion;
      if (variadic) atLeast(2);
      else exactly(2);
      SpatialObject r = object(0);
      for (size_t i = 1; i < argc; ++i) r = cvgCombine(d, cop, r, object(i));
      return Value::object(r);
    }
    // transforms: a vec3 argument or three scalars
    auto vecOrScalars = [&](size_t first, const char* what) -> Vec3 {
      if (argc == first + 1) return constVec(*e.args[first], sc, std::string(what) + " of '" + n + "'");
      double a = constArg(first), b = constArg(first + 1), c = constArg(first + 2);
      return {a, b, c};
    };
    if (n == "translate") {
      if (argc != 2 && argc != 4) arityError("2 or 4 arguments (object, vec3) or (object, dx, dy, dz)");
      SpatialObject o = object(0);
      return Value::object(transformObject(d, o, Affine::translation(vecOrScalars(1, "the offset"))));
    }
    if (n == "scale") {
      if (argc != 2 && argc != 4)
        arityError("2 or 4 arguments (object, s), (object, vec3) or (object, sx, sy, sz)");
      SpatialObject o = object(0);
      Vec3 s;
      if (argc == 2) {
        Value v = arg(1);
        if (v.type == Type::Scalar) {
          double k = constArg(1);
          s = {k, k, k};
        } else {
          s = vecOrScalars(1, "the scale");
        }
      } else {
        s = vecOrScalars(1, "the scale");
      }
      if (s.x == 0 || s.y == 0 || s.z == 0)
        throw SceneError(e.args[1]->loc, "scale factors must be non-zero");
      return Value::object(transformObject(d, o, Affine::scaling(s)));
    }
    if (n == "rotate") {
      if (argc != 3) arityError("3 arguments (object, angle in degrees, axis vec3)");
      SpatialObject o = object(0);
      double angle = constArg(1);
      Vec3 axis = constVec(*e.args[2], sc, "the axis of 'rotate'");
      if (!(axis.length() > 0)) throw SceneError(e.args[2]->loc, "the rotation axis must be non-zero");
      return Value::object(transformObject(d, o, Affine::rotation(angle, axis)));
    }
    throw SceneError(e.loc, "internal error: builtin '" + n + "' not implemented");
  }

  // ---------------------------------------------------------------- named arguments

  struct CallArgs {
    std::vector<const Expr*> pos;
    std::map<std::string, const Expr*> named;
  };

  CallArgs splitArgs(const Expr& e, const std::vector<std::string>& allowed) {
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

  static std::string stringArg(const Expr& x, const std::string& what) {
    if (x.kind != Expr::Kind::String)
      throw SceneError(x.loc, what + " must be a string in double quotes");
    return x.name;
  }

  // ---------------------------------------------------------------- discrete fields
  // volume("file", ...): a dataset (NRRD, raw, or a registered format such as .vdb)
  // reconstructed at p (or at the point `at`), as a scalar, or a vec3 for vector grids.

  // image("photo.png", ...) and images("fire_%03d.png", first = 1, count = 24, ...):
  // see docs/scene-language.md, "Images and image sequences".
  bool imageCall(const Expr& e, const Scope* sc, Value& out) {
    const bool seq = e.name == "images";
    CallArgs a = seq ? splitArgs(e, {"channel", "size", "interp", "first", "count"})
                     : splitArgs(e, {"channel", "size", "interp"});
    if (a.pos.size() != 1)
      throw SceneError(e.loc, std::string("'") + e.name + "' expects one file name" +
                                  (seq ? " pattern" : "") + " and named options, got " +
                                  plural(a.pos.size(), "positional argument"));
    std::string file = stringArg(*a.pos[0], "the file name of '" + e.name + "'");
    Interpolation interp = Interpolation::Trilinear;
    if (auto it = a.named.find("interp"); it != a.named.end()) {
      std::string v = stringArg(*it->second, "'interp'");
      if (!parseInterpolation(v, interp))
        throw SceneError(it->second->loc, "unknown interpolation '" + v + "' (expected nearest, trilinear or tricubic)");
    }
    bool rgb = true;
    ImageChannel channel = ImageChannel::Red;
    if (auto it = a.named.find("channel"); it != a.named.end()) {
      std::string v = stringArg(*it->second, "'channel'");
      if (!parseImageChannel(v, channel))
        throw SceneError(it->second->loc, "unknown channel '" + v + "' (expected r, g, b, a or luminance)");
      rgb = false;
    }
    int first = 0, count = 1;
    if (seq) {
      if (auto it = a.named.find("first"); it != a.named.end()) {
        double f = constScalar(*it->second, sc, "'first'");
        if (!(f >= 0 && f < 1e9 && std::floor(f) == f)) throw SceneError(it->second->loc, "'first' must be a whole number >= 0");
        first = int(f);
      }
      auto it = a.named.find("count");
      if (it == a.named.end()) throw SceneError(e.loc, "'images' needs count = N (the number of frames)");
      double c = constScalar(*it->second, sc, "'count'");
      if (!(c >= 2 && c <= 100000 && std::floor(c) == c)) throw SceneError(it->second->loc, "'count' must be a whole number from 2 to 100000");
      count = int(c);
      size_t pc = file.find('%');
      bool ok = pc != std::string::npos && file.find('%', pc + 1) == std::string::npos;
      if (ok) {
        size_t q = pc + 1;
        while (q < file.size() && std::isdigit(static_cast<unsigned char>(file[q]))) ++q;
        ok = q < file.size() && file[q] == 'd';
      }
      if (!ok) throw SceneError(a.pos[0]->loc, "the frame pattern needs exactly one %d (or %03d ...) for the frame number");
    }
    fs::path base = a.pos[0]->loc.file ? fs::path(a.pos[0]->loc.file->path).parent_path() : fs::path();
    std::vector<std::string> paths;
    for (int f = 0; f < count; ++f) {
      std::string name = file;
      if (seq) {
        char buf[4096];
        std::snprintf(buf, sizeof buf, file.c_str(), first + f);
        name = buf;
      }
      fs::path t(name);
      if (t.is_relative()) t = base / t;
      paths.push_back(t.lexically_normal().string());
    }
    std::vector<RgbaImage> frames;
    try {
      for (const std::string& p : paths) frames.push_back(readImageFile(p));
    } catch (const std::exception& ex) {
      throw SceneError(a.pos[0]->loc, ex.what());
    }
    double w = 1, h = double(frames[0].height) / frames[0].width, depth = seq ? 1.0 : 0.02;
    if (auto it = a.named.find("size"); it != a.named.end()) {
      Vec3 sz = constVec(*it->second, sc, "'size'");
      if (!(sz.x > 0 && sz.y > 0 && sz.z > 0)) throw SceneError(it->second->loc, "the size (width, height, depth) must be positive");
      w = sz.x;
      h = sz.y;
      depth = sz.z;
    }
    std::vector<ImageChannel> chans = rgb ? std::vector<ImageChannel>{ImageChannel::Red, ImageChannel::Green, ImageChannel::Blue}
                                          : std::vector<ImageChannel>{channel};
    std::vector<NodeId> comps;
    for (ImageChannel c : chans) {
      std::ostringstream k;
      k << "image|" << canonicalKey(paths[0]) << '|' << count << '|' << int(c) << '|' << int(interp) << '|' << w
        << ',' << h << ',' << depth;
      auto cached = datasets_.find(k.str());
      if (cached == datasets_.end()) {
        DatasetPtr ds;
        try {
          ds = std::make_shared<DenseVolume>(imageVolume(frames, paths, c, w, h, depth), interp, 0.0);
        } catch (const std::exception& ex) {
          throw SceneError(a.pos[0]->loc, ex.what());
        }
        cached = datasets_.emplace(k.str(), std::vector<DatasetPtr>{ds}).first;
        scene_.datasets.push_back(ds);
      }
      comps.push_back(dag_->sample(cached->second[0], dag_->x(), dag_->y(), dag_->z()));
    }
    out = rgb ? Value::vec(comps[0], comps[1], comps[2]) : Value::scalar(comps[0]);
    return true;
  }

  bool discrete(const Expr& e, const Scope* sc, Value& out) {
    if (e.name == "image" || e.name == "images") return imageCall(e, sc, out);
    if (e.name != "volume") return false;
    CallArgs a = splitArgs(e, {"interp", "outside", "grid", "at", "dims", "type", "endian",
                               "spacing", "origin", "header"});
    if (a.pos.size() != 1)
      throw SceneError(e.loc, "'volume' expects one file name and named options, e.g. "
                              "volume(\"ct.nrrd\", interp = \"tricubic\"), got " +
                                  plural(a.pos.size(), "positional argument"));
    std::string file = stringArg(*a.pos[0], "the file name of 'volume'");
    DatasetOptions o;
    std::string key;
    if (auto it = a.named.find("interp"); it != a.named.end()) {
      std::string s = stringArg(*it->second, "'interp'");
      if (!parseInterpolation(s, o.interp))
        throw SceneError(it->second->loc, "unknown interpolation '" + s +
                                              "' (expected nearest, trilinear or tricubic)");
    }
    if (auto it = a.named.find("outside"); it != a.named.end())
      o.outside = constScalar(*it->second, sc, "'outside'");
    if (auto it = a.named.find("grid"); it != a.named.end())
      o.grid = stringArg(*it->second, "'grid'");
    for (const char* k : {"dims", "type", "endian", "spacing", "origin", "header"})
      if (a.named.count(k)) o.raw = true;
    if (o.raw) {
      auto it = a.named.find("dims");
      if (it == a.named.end())
        throw SceneError(e.loc, "a raw volume needs dims = (nx, ny, nz) (and type = \"int16\", "
                                "endian = \"little\", spacing = (sx, sy, sz) as needed)");
      Vec3 d = constVec(*it->second, sc, "'dims'");
      double dv[3] = {d.x, d.y, d.z};
      for (int k = 0; k < 3; ++k) {
        if (!(dv[k] >= 1 && dv[k] <= (1 << 20) && std::floor(dv[k]) == dv[k]))
          throw SceneError(it->second->loc, "dims must be positive integers (at most 1048576)");
        o.layout.dims[k] = int(dv[k]);
      }
      if (auto t = a.named.find("type"); t != a.named.end()) {
        o.layout.type = stringArg(*t->second, "'type'");
        if (canonicalSampleType(o.layout.type).empty())
          throw SceneError(t->second->loc, "unknown sample type '" + o.layout.type +
                                               "' (expected int8, uint8, int16, uint16, int32, "
                                               "uint32, float or double)");
      }
      if (auto t = a.named.find("endian"); t != a.named.end()) {
        std::string en = stringArg(*t->second, "'endian'");
        if (en != "little" && en != "big")
          throw SceneError(t->second->loc, "endian must be \"little\" or \"big\"");
        o.layout.bigEndian = en == "big";
      }
      if (auto t = a.named.find("spacing"); t != a.named.end()) {
        Value v = eval(*t->second, sc);
        Vec3 s = v.type == Type::Scalar
                     ? Vec3(1, 1, 1) * constScalar(*t->second, sc, "'spacing'")
                     : constVec(*t->second, sc, "'spacing'");
        if (!(s.x > 0 && s.y > 0 && s.z > 0))
          throw SceneError(t->second->loc, "spacing must be positive");
        o.layout.spacing = {s.x, s.y, s.z};
      }
      if (auto t = a.named.find("origin"); t != a.named.end()) {
        Vec3 v = constVec(*t->second, sc, "'origin'");
        o.layout.origin = {v.x, v.y, v.z};
      }
      if (auto t = a.named.find("header"); t != a.named.end()) {
        double h = constScalar(*t->second, sc, "'header'");
        if (!(h >= 0 && std::floor(h) == h && h < 1e12))
          throw SceneError(t->second->loc, "header must be a non-negative whole number of bytes");
        o.layout.headerBytes = size_t(h);
      }
    }
    fs::path target(file);
    if (target.is_relative() && a.pos[0]->loc.file)
      target = fs::path(a.pos[0]->loc.file->path).parent_path() / target;
    std::string shown = target.lexically_normal().string();
    std::ostringstream k;
    k << canonicalKey(shown) << '|' << int(o.interp) << '|' << o.outside << '|' << o.grid << '|'
      << o.raw << '|' << o.layout.dims[0] << 'x' << o.layout.dims[1] << 'x' << o.layout.dims[2]
      << '|' << o.layout.type << o.layout.bigEndian << '|' << o.layout.spacing[0] << ','
      << o.layout.spacing[1] << ',' << o.layout.spacing[2] << '|' << o.layout.origin[0] << ','
      << o.layout.origin[1] << ',' << o.layout.origin[2] << '|' << o.layout.headerBytes;
    auto cached = datasets_.find(k.str());
    if (cached == datasets_.end()) {
      std::vector<DatasetPtr> comps;
      try {
        comps = loadDataset(shown, o);
      } catch (const std::exception& ex) {
        throw SceneError(a.pos[0]->loc, ex.what());
      }
      if (comps.size() != 1 && comps.size() != 3)
        throw SceneError(a.pos[0]->loc, shown + ": a dataset must have 1 or 3 components");
      cached = datasets_.emplace(k.str(), std::move(comps)).first;
      for (const DatasetPtr& ds : cached->second) scene_.datasets.push_back(ds);
    }
    Value at = Value::vec(dag_->x(), dag_->y(), dag_->z());
    if (auto it = a.named.find("at"); it != a.named.end()) {
      at = eval(*it->second, sc);
      if (at.type != Type::Vec3)
        throw SceneError(it->second->loc, std::string("'at' must be a vec3 point, found ") + typeName(at.type));
    }
    const auto& comps = cached->second;
    if (comps.size() == 1) {
      out = Value::scalar(dag_->sample(comps[0], at.v[0], at.v[1], at.v[2]));
    } else {
      out = Value::vec(dag_->sample(comps[0], at.v[0], at.v[1], at.v[2]),
                       dag_->sample(comps[1], at.v[0], at.v[1], at.v[2]),
                       dag_->sample(comps[2], at.v[0], at.v[1], at.v[2]));
    }
    return true;
  }

  // ---------------------------------------------------------------- spatial transfer functions
  // E3 -> E3 maps applied to a field, a vec3 or a whole object: the value at p becomes
  // the value at q(p). See docs/scene-language.md, "Spatial transfer functions".

  Value applyMap(const Value& v, NodeId qx, NodeId qy, NodeId qz) {
    std::unordered_map<NodeId, NodeId> memo;
    auto f = [&](NodeId n) { return dag_->substitute(n, qx, qy, qz, memo); };
    switch (v.type) {
      case Type::Scalar: return Value::scalar(f(v.s));
      case Type::Vec3: return Value::vec(f(v.v[0]), f(v.v[1]), f(v.v[2]));
      case Type::Object: return Value::object(v.obj.mapNodes(f));
      case Type::List: break;
    }
    return v;
  }

  // Index of the axis named by an `axis = "x"|"y"|"z"` option (default `def`).
  int axisOption(const CallArgs& a, int def) {
    auto it = a.named.find("axis");
    if (it == a.named.end()) return def;
    std::string s = stringArg(*it->second, "'axis'");
    if (s == "x") return 0;
    if (s == "y") return 1;
    if (s == "z") return 2;
    throw SceneError(it->second->loc, "axis must be \"x\", \"y\" or \"z\"");
  }

  bool spatialMap(const Expr& e, const Scope* sc, Value& out) {
    static const std::set<std::string> names = {"warp", "twist", "bend", "taper", "open_up"};
    const std::string& n = e.name;
    if (!names.count(n)) return false;
    Dag& d = *dag_;
    auto K = [&](double v) { return d.constant(v); };
    NodeId P[3] = {d.x(), d.y(), d.z()};
    CallArgs a = splitArgs(e, n == "twist" || n == "taper" ? std::vector<std::string>{"axis"}
                              : n == "open_up" ? std::vector<std::string>{"lo", "hi", "amount"}
                                               : std::vector<std::string>{});
    auto positional = [&](size_t k, const char* signature) {
      if (a.pos.size() != k)
        throw SceneError(e.loc, "'" + n + "' expects " + signature + ", got " +
                                    plural(a.pos.size(), "positional argument"));
    };
    auto target = [&]() {
      Value v = eval(*a.pos[0], sc);
      if (v.type == Type::List)
        throw SceneError(a.pos[0]->loc, "'" + n + "' maps an object, a field or a vec3");
      return v;
    };
    if (n == "warp") {
      positional(2, "(object or field, q) with q a vec3 expression of p");
      Value v = target();
      Value q = eval(*a.pos[1], sc);
      if (q.type != Type::Vec3)
        throw SceneError(a.pos[1]->loc, std::string("the point map of 'warp' must be a vec3, found ") + typeName(q.type));
      out = applyMap(v, q.v[0], q.v[1], q.v[2]);
      return true;
    }
    if (n == "twist") {
      // A rotation about the axis by `rate` degrees per unit of height along it.
      positional(2, "(object or field, degrees per unit) [, axis = \"y\"]");
      Value v = target();
      double rate = constScalar(*a.pos[1], sc, "the twist rate");
      int ax = axisOption(a, 1), u = (ax + 1) % 3, w = (ax + 2) % 3;
      NodeId theta = d.mul(P[ax], K(-rate * M_PI / 180.0));
      NodeId c = d.make(Op::Cos, theta), s = d.make(Op::Sin, theta);
      NodeId q[3];
      q[ax] = P[ax];
      q[u] = d.sub(d.mul(P[u], c), d.mul(P[w], s));
      q[w] = d.add(d.mul(P[u], s), d.mul(P[w], c));
      out = applyMap(v, q[0], q[1], q[2]);
      return true;
    }
    if (n == "bend") {
      // Bends the x axis into a circle of curvature k in the x-y plane (centre (0, 1/k)):
      // the point at arc length s along x, height h, comes from (s, h).
      positional(2, "(object or field, curvature)");
      Value v = target();
      double k = constScalar(*a.pos[1], sc, "the curvature");
      if (k == 0) {
        out = v;
        return true;
      }
      double r = 1.0 / k;
      NodeId dy = d.sub(K(r), P[1]);  // r - y
      NodeId ang = k > 0 ? d.make(Op::Atan2, P[0], dy) : d.make(Op::Atan2, d.neg(P[0]), d.neg(dy));
      NodeId rad = d.make(Op::Sqrt, d.add(d.mul(P[0], P[0]), d.mul(dy, dy)));
      NodeId qx = d.mul(ang, K(std::fabs(r)));
      NodeId qy = k > 0 ? d.sub(K(r), rad) : d.add(K(r), rad);
      out = applyMap(v, qx, qy, P[2]);
      return true;
    }
    if (n == "taper") {
      // The cross-section at height h along the axis is scaled by 1 + k h.
      positional(2, "(object or field, k) [, axis = \"y\"]");
      Value v = target();
      double k = constScalar(*a.pos[1], sc, "the taper rate");
      int ax = axisOption(a, 1);
      NodeId s = d.add(K(1.0), d.mul(P[ax], K(k)));
      NodeId q[3];
      for (int i = 0; i < 3; ++i) q[i] = i == ax ? P[i] : d.div(P[i], s);
      out = applyMap(v, q[0], q[1], q[2]);
      return true;
    }
    // open_up: the paper's section 3.5 map. In the box [lo, hi] with local coordinates
    // u in [0, 1]^3 the two halves u.x <= 1/2 and u.x > 1/2 are sheared apart in x in
    // proportion to u.z: the point u shows the content at u.x + amount*u.z (left half)
    // or u.x - amount*u.z (right half), so each half moves outwards and a wedge opens
    // towards +z. Where that content would come from the other half (inside the wedge)
    // the point is sent far outside the box, so the wedge is empty instead of repeating
    // the other half (the paper's pure shear would). Identity outside the box, so the
    // box must leave room for the halves to move.
    positional(1, "(object or field) [, lo = (0, 0, 0), hi = (1, 1, 1), amount = 0.5]");
    Value v = target();
    Vec3 lo(0, 0, 0), hi(1, 1, 1);
    double amount = 0.5;
    if (auto it = a.named.find("lo"); it != a.named.end()) lo = constVec(*it->second, sc, "'lo'");
    if (auto it = a.named.find("hi"); it != a.named.end()) hi = constVec(*it->second, sc, "'hi'");
    if (auto it = a.named.find("amount"); it != a.named.end())
      amount = constScalar(*it->second, sc, "'amount'");
    if (!(hi.x > lo.x && hi.y > lo.y && hi.z > lo.z))
      throw SceneError(e.loc, "open_up needs lo < hi in every component");
    const double W = hi.x - lo.x;
    NodeId ux = d.div(d.sub(P[0], K(lo.x)), K(W));
    NodeId uz = d.div(d.sub(P[2], K(lo.z)), K(hi.z - lo.z));
    NodeId inside = d.make(Op::And,
                           d.make(Op::And, d.make(Op::And, d.make(Op::Ge, P[0], K(lo.x)), d.make(Op::Le, P[0], K(hi.x))),
                                  d.make(Op::And, d.make(Op::Ge, P[1], K(lo.y)), d.make(Op::Le, P[1], K(hi.y)))),
                           d.make(Op::And, d.make(Op::Ge, P[2], K(lo.z)), d.make(Op::Le, P[2], K(hi.z))));
    NodeId left = d.make(Op::Le, ux, K(0.5));
    NodeId shift = d.mul(uz, K(amount));
    NodeId qu = d.select(left, d.add(ux, shift), d.sub(ux, shift));
    NodeId valid = d.select(left, d.make(Op::Le, qu, K(0.5)), d.make(Op::Gt, qu, K(0.5)));
    NodeId qx = d.select(valid, d.add(K(lo.x), d.mul(qu, K(W))), K(lo.x - 1e3 * W));
    out = applyMap(v, d.select(inside, qx, P[0]), P[1], P[2]);
    return true;
  }

  // ---------------------------------------------------------------- procedural fields
  // Noise, fBm/turbulence, bias/gain, solid textures and value transfer functions, all
  // expanded into DAG nodes (Op::Noise plus existing ops); see docs/scene-language.md,
  // "Procedural fields". Returns false when `e` is none of them.

  bool procedural(const Expr& e, const Scope* sc, Value& out) {
    static const std::set<std::string> names = {"noise",   "fbm",     "turbulence", "bias",
                                                "gain",    "stripes", "checker",    "wood",
                                                "marble",  "ramp",    "lut"};
    const std::string& n = e.name;
    if (!names.count(n)) return false;
    const size_t argc = e.args.size();
    Dag& d = *dag_;
    auto K = [&](double v) { return d.constant(v); };
    auto exactly = [&](size_t k, const char* signature) {
      if (argc != k)
        throw SceneError(e.loc, "'" + n + "' expects " + plural(k, "argument") + " " +
                                    signature + ", got " + std::to_string(argc));
    };
    auto scalar = [&](size_t i) {
      Value v = eval(*e.args[i], sc);
      if (v.type != Type::Scalar)
        throw SceneError(e.args[i]->loc, "argument " + std::to_string(i + 1) + " of '" + n +
                                             "' must be a scalar, found " + typeName(v.type));
      return v.s;
    };
    auto point = [&](size_t i) {
      Value v = eval(*e.args[i], sc);
      if (v.type != Type::Vec3)
        throw SceneError(e.args[i]->loc, "argument " + std::to_string(i + 1) + " of '" + n +
                                             "' must be a vec3 point, found " + typeName(v.type));
      return v;
    };
    auto constArg = [&](size_t i) {
      return constScalar(*e.args[i], sc, "argument " + std::to_string(i + 1) + " of '" + n + "'");
    };
    auto openUnit = [&](size_t i) {  // constant in (0, 1)
      double v = constArg(i);
      if (!(v > 0 && v < 1))
        throw SceneError(e.args[i]->loc, "argument " + std::to_string(i + 1) + " of '" + n +
                                             "' must be between 0 and 1 (exclusive)");
      return v;
    };
    auto positiveArg = [&](size_t i) {
      double v = constArg(i);
      if (!(v > 0))
        throw SceneError(e.args[i]->loc,
                         "argument " + std::to_string(i + 1) + " of '" + n + "' must be positive");
      return v;
    };
    auto noiseAt = [&](const Value& p, double s) {
      return d.make(Op::Noise, d.mul(p.v[0], K(s)), d.mul(p.v[1], K(s)), d.mul(p.v[2], K(s)));
    };
    // sum_{i < octaves} gain^i * g(noise(lacunarity^i * p)), g = identity or abs
    auto octaveSum = [&](const Value& p, size_t first, bool absolute) {
      double oct = constArg(first);
      if (!(oct >= 1 && oct <= 32 && oct == std::floor(oct)))
        throw SceneError(e.args[first]->loc, "the octave count of '" + n +
                                                 "' must be an integer from 1 to 32");
      double lac = positiveArg(first + 1), gain = constArg(first + 2);
      NodeId sum = K(0);
      double freq = 1, amp = 1;
      for (int i = 0; i < static_cast<int>(oct); ++i) {
        NodeId t = noiseAt(p, freq);
        if (absolute) t = d.make(Op::Abs, t);
        sum = d.add(sum, d.mul(K(amp), t));
        freq *= lac;
        amp *= gain;
      }
      return sum;
    };
    auto unit = [&](NodeId t) { return d.clamp(t, K(0), K(1)); };
    // Perlin's bias: t^(ln b / ln 0.5) on t clamped to [0, 1]; b in (0, 1) so the
    // exponent is positive: bias(b, 0) = 0, bias(b, 1) = 1, bias(b, 0.5) = b.
    auto biasOf = [&](double b, NodeId t) {
      return d.pow(unit(t), K(std::log(b) / std::log(0.5)));
    };
    auto fract = [&](NodeId v) { return d.sub(v, d.make(Op::Floor, v)); };
    auto stripesOf = [&](NodeId v, NodeId freq) {  // (1 + sin(2 pi freq v)) / 2
      NodeId s = d.make(Op::Sin, d.mul(d.mul(K(2 * M_PI), freq), v));
      return d.add(K(0.5), d.mul(K(0.5), s));
    };
    auto S = [](NodeId id) { return Value::scalar(id); };

    if (n == "noise") {
      if (argc == 3) {
        NodeId a = scalar(0), b = scalar(1);
        out = S(d.make(Op::Noise, a, b, scalar(2)));
        return true;
      }
      if (argc != 1)
        throw SceneError(e.loc, "'noise' expects 1 argument (a vec3) or 3 scalars, got " +
                                    std::to_string(argc));
      Value p = point(0);
      out = S(d.make(Op::Noise, p.v[0], p.v[1], p.v[2]));
      return true;
    }
    if (n == "fbm" || n == "turbulence") {
      exactly(4, "(p, octaves, lacunarity, gain)");
      Value p = point(0);
      out = S(octaveSum(p, 1, n == "turbulence"));
      return true;
    }
    if (n == "bias") {
      exactly(2, "(b, t)");
      double b = openUnit(0);
      out = S(biasOf(b, scalar(1)));
      return true;
    }
    if (n == "gain") {
      // Perlin's gain: t < 0.5 ? bias(1-g, 2t)/2 : 1 - bias(1-g, 2-2t)/2
      exactly(2, "(g, t)");
      double g = openUnit(0);
      NodeId t = unit(scalar(1));
      NodeId lo = d.mul(K(0.5), biasOf(1 - g, d.mul(K(2), t)));
      NodeId hi = d.sub(K(1), d.mul(K(0.5), biasOf(1 - g, d.sub(K(2), d.mul(K(2), t)))));
      out = S(d.select(d.make(Op::Lt, t, K(0.5)), lo, hi));
      return true;
    }
    if (n == "stripes") {
      exactly(2, "(v, freq)");
      NodeId v = scalar(0);
      out = S(stripesOf(v, scalar(1)));
      return true;
    }
    if (n == "checker") {
      exactly(2, "(p, size)");
      Value p = point(0);
      double inv = 1.0 / positiveArg(1);
      NodeId sum = K(0);
      for (int k = 0; k < 3; ++k) sum = d.add(sum, d.make(Op::Floor, d.mul(p.v[k], K(inv))));
      out = S(d.make(Op::Mod, sum, K(2)));
      return true;
    }
    if (n == "wood") {
      // fract(rings * (sqrt(px^2 + py^2) + turbulence * noise(p)))
      exactly(3, "(p, rings, turbulence)");
      Value p = point(0);
      NodeId rings = scalar(1), amount = scalar(2);
      NodeId r = d.make(Op::Sqrt, d.add(d.make(Op::Square, p.v[0]), d.make(Op::Square, p.v[1])));
      out = S(fract(d.mul(rings, d.add(r, d.mul(amount, noiseAt(p, 1))))));
      return true;
    }
    if (n == "marble") {
      // stripes(px + turbulence * turbulence(p, 4, 2, 0.5), freq)
      exactly(3, "(p, freq, turbulence)");
      Value p = point(0);
      NodeId freq = scalar(1), amount = scalar(2);
      NodeId turb = K(0);
      for (int i = 0; i < 4; ++i) {
        NodeId octave = d.make(Op::Abs, noiseAt(p, std::ldexp(1.0, i)));
        turb = d.add(turb, d.mul(K(std::ldexp(1.0, -i)), octave));
      }
      out = S(stripesOf(d.add(p.v[0], d.mul(amount, turb)), freq));
      return true;
    }
    if (n == "ramp") {
      // clamp((v - lo) / (hi - lo), 0, 1), constants lo < hi
      exactly(3, "(v, lo, hi)");
      NodeId v = scalar(0);
      double lo = constArg(1), hi = constArg(2);
      if (!(lo < hi))
        throw SceneError(e.args[2]->loc, "the ramp needs lo < hi (got lo = " + fmt(lo) +
                                             ", hi = " + fmt(hi) + ")");
      out = S(unit(d.div(d.sub(v, K(lo)), K(hi - lo))));
      return true;
    }
    // lut(v, [x0, ...], [y0, ...]) =
    //   y0 + sum_i (y_{i+1} - y_i) * clamp((v - x_i) / (x_{i+1} - x_i), 0, 1)
    std::vector<double> tab[2];
    if ((argc == 2 || argc == 3) && e.args[1]->kind == Expr::Kind::String) {
      // lut(v, "table.txt" [, column]): the table from a text file (see the docs).
      NodeId v = scalar(0);
      int column = argc == 3 ? int(constArg(2)) : 1;
      if (argc == 3 && !(constArg(2) >= 1 && std::floor(constArg(2)) == constArg(2)))
        throw SceneError(e.args[2]->loc, "the lut column must be a whole number >= 1 (1 = the first y column)");
      readLutFile(*e.args[1], column, tab[0], tab[1]);
      out = S(lutNodes(v, tab[0], tab[1]));
      return true;
    }
    exactly(3, "(v, [x0, x1, ...], [y0, y1, ...]) or (v, \"table.txt\" [, column])");
    NodeId v = scalar(0);
    for (int a = 0; a < 2; ++a) {
      const Expr& le = *e.args[1 + a];
      const char* which = a == 0 ? "x" : "y";
      if (le.kind != Expr::Kind::List)
        throw SceneError(le.loc, "argument " + std::to_string(2 + a) + " of 'lut' must be a list [" +
                                     which + "0, " + which + "1, ...] of constants");
      if (le.args.empty()) throw SceneError(le.loc, "a lut table needs at least one entry");
      for (const ExprPtr& x : le.args)
        tab[a].push_back(constScalar(*x, sc, std::string("a lut ") + which + " value"));
    }
    if (tab[0].size() != tab[1].size())
      throw SceneError(e.args[2]->loc, "the lut tables differ in length: " +
                                           plural(tab[0].size(), "x value") + " and " +
                                           plural(tab[1].size(), "y value"));
    for (size_t i = 1; i < tab[0].size(); ++i)
      if (!(tab[0][i] > tab[0][i - 1]))
        throw SceneError(e.args[1]->args[i]->loc,
                         "the lut x values must be strictly increasing (" + fmt(tab[0][i]) +
                             " follows " + fmt(tab[0][i - 1]) + ")");
    out = S(lutNodes(v, tab[0], tab[1]));
    return true;
  }

  // y0 + sum_i (y_{i+1} - y_i) * clamp((v - x_i) / (x_{i+1} - x_i), 0, 1)
  NodeId lutNodes(NodeId v, const std::vector<double>& xs, const std::vector<double>& ys) {
    Dag& d = *dag_;
    auto unit = [&](NodeId t) { return d.clamp(t, d.constant(0), d.constant(1)); };
    NodeId sum = d.constant(ys[0]);
    for (size_t i = 0; i + 1 < xs.size(); ++i) {
      double dy = ys[i + 1] - ys[i];
      if (dy == 0) continue;
      NodeId t = unit(d.div(d.sub(v, d.constant(xs[i])), d.constant(xs[i + 1] - xs[i])));
      sum = d.add(sum, d.mul(d.constant(dy), t));
    }
    return sum;
  }

  // A lookup table file: one row per line, "x y1 y2 ..." (spaces, tabs or commas), '#'
  // comments and blank lines ignored; x strictly increasing. `column` 1 is y1.
  void readLutFile(const Expr& nameExpr, int column, std::vector<double>& xs,
                   std::vector<double>& ys) {
    fs::path target(nameExpr.name);
    if (target.is_relative() && nameExpr.loc.file)
      target = fs::path(nameExpr.loc.file->path).parent_path() / target;
    std::string shown = target.lexically_normal().string();
    std::ifstream in(shown);
    if (!in) throw SceneError(nameExpr.loc, "cannot read lookup table '" + shown + "': " + std::strerror(errno ? errno : ENOENT));
    std::string line;
    int lineNo = 0;
    while (std::getline(in, line)) {
      ++lineNo;
      if (auto h = line.find('#'); h != std::string::npos) line.erase(h);
      for (char& c : line)
        if (c == ',' || c == '\t' || c == '\r') c = ' ';
      std::istringstream ss(line);
      std::vector<double> row;
      std::string tok;
      while (ss >> tok) {
        double val;
        if (!parseNumber(tok, val) || !std::isfinite(val))
          throw SceneError(nameExpr.loc, shown + ":" + std::to_string(lineNo) + ": '" + tok + "' is not a number");
        row.push_back(val);
      }
      if (row.empty()) continue;
      if (int(row.size()) < column + 1)
        throw SceneError(nameExpr.loc, shown + ":" + std::to_string(lineNo) + ": " + plural(row.size(), "column") +
                                           ", expected x and at least " + std::to_string(column) + " y column(s)");
      if (!xs.empty() && !(row[0] > xs.back()))
        throw SceneError(nameExpr.loc, shown + ":" + std::to_string(lineNo) + ": the x values must be strictly increasing (" +
                                           fmt(row[0]) + " follows " + fmt(xs.back()) + ")");
      xs.push_back(row[0]);
      ys.push_back(row[size_t(column)]);
    }
    if (xs.empty()) throw SceneError(nameExpr.loc, "lookup table '" + shown + "' has no rows");
  }

  static std::string fmt(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }

  // ---------------------------------------------------------------- blocks

  using Handler = std::function<void(const BlockEntry&)>;

  void runBlock(const Stmt& st, const std::string& blockName,
                const std::vector<std::pair<std::string, Handler>>& keys) {
    std::map<std::string, const BlockEntry*> seen;
    for (const BlockEntry& e : st.entries) {
      const Handler* h = nullptr;
      std::string list;
      for (const auto& k : keys) {
        list += (list.empty() ? "" : ", ") + k.first;
        if (k.first == e.key) h = &k.second;
      }
      if (!h) throw SceneError(e.keyLoc, "unknown key '" + e.key + "' in " + blockName + " (keys: " + list + ")");
      auto it = seen.find(e.key);
      if (it != seen.end())
        throw SceneError(e.keyLoc, "key '" + e.key + "' set twice in " + blockName + " (first at " +
                                       locString(it->second->keyLoc) + ")");
      seen[e.key] = &e;
      (*h)(e);
    }
  }

  double num(const BlockEntry& e) { return constScalar(*e.value, nullptr, "'" + e.key + "'"); }
  Vec3 vec3(const BlockEntry& e) { return constVec(*e.value, nullptr, "'" + e.key + "'"); }
  double positive(const BlockEntry& e) {
    double v = num(e);
    if (!(v > 0)) throw SceneError(e.value->loc, "'" + e.key + "' must be positive");
    return v;
  }
  int positiveInt(const BlockEntry& e) {
    double v = num(e);
    if (!(v >= 1) || v != std::floor(v) || v > 1e6)
      throw SceneError(e.value->loc, "'" + e.key + "' must be a positive integer");
    return static_cast<int>(v);
  }
  Vec3 nonZero(const BlockEntry& e) {
    Vec3 v = vec3(e);
    if (!(v.length() > 0)) throw SceneError(e.value->loc, "'" + e.key + "' must be non-zero");
    return v;
  }

  // npr { opacity = ...  red = ...  green = ...  blue = ... }: the names O, R, G, B (the
  // scene's opacity and colour at p) and L (the illumination at p) are in scope.
  void buildNpr(const Stmt& st) {
    Scope sc;
    Dag& d = *dag_;
    NprFunction& f = scene_.npr;
    sc.vars["L"] = Value::scalar(d.var(NprFunction::kL));
    sc.vars["O"] = Value::scalar(d.var(NprFunction::kO));
    sc.vars["R"] = Value::scalar(d.var(NprFunction::kR));
    sc.vars["G"] = Value::scalar(d.var(NprFunction::kG));
    sc.vars["B"] = Value::scalar(d.var(NprFunction::kB));
    f.enabled = true;
    f.opacity = sc.vars["O"].s;
    f.red = sc.vars["R"].s;
    f.green = sc.vars["G"].s;
    f.blue = sc.vars["B"].s;
    std::set<std::string> seen;
    for (const BlockEntry& e : st.entries) {
      NodeId* slot = e.key == "opacity" ? &f.opacity
                     : e.key == "red"   ? &f.red
                     : e.key == "green" ? &f.green
                     : e.key == "blue"  ? &f.blue
                                        : nullptr;
      if (!slot)
        throw SceneError(e.keyLoc, "unknown npr key '" + e.key + "'" +
                                       suggestion(e.key, {"opacity", "red", "green", "blue"}) +
                                       " (keys: opacity, red, green, blue)");
      if (!seen.insert(e.key).second) throw SceneError(e.keyLoc, "npr key '" + e.key + "' set twice");
      Value v = eval(*e.value, &sc);
      if (v.type != Type::Scalar)
        throw SceneError(e.value->loc, "npr " + e.key + " must be a scalar, found " + typeName(v.type));
      *slot = v.s;
    }
  }

  void buildCamera(const Stmt& st) {
    Camera& c = scene_.camera;
    c.specified = true;
    runBlock(st, "the camera block",
             {{"eye", [&](const BlockEntry& e) { c.eye = vec3(e); }},
              {"look_at", [&](const BlockEntry& e) { c.lookAt = vec3(e); }},
              {"up", [&](const BlockEntry& e) { c.up = nonZero(e); }},
              {"fov", [&](const BlockEntry& e) {
                 c.fov = num(e);
                 if (!(c.fov > 0 && c.fov < 180))
                   throw SceneError(e.value->loc, "'fov' must be between 0 and 180 degrees");
               }}});
    if ((c.eye - c.lookAt).length() == 0)
      throw SceneError(st.loc, "the camera's eye and look_at coincide");
  }

  void buildLight(const Stmt& st) {
    Light l;
    std::vector<std::pair<std::string, Handler>> keys;
    if (st.name == "directional") {
      l.kind = Light::Kind::Directional;
      keys.push_back({"direction", [&](const BlockEntry& e) { l.direction = nonZero(e); }});
    } else {
      l.kind = Light::Kind::Point;
      keys.push_back({"position", [&](const BlockEntry& e) { l.position = vec3(e); }});
    }
    keys.push_back({"color", [&](const BlockEntry& e) { l.color = vec3(e); }});
    keys.push_back({"intensity", [&](const BlockEntry& e) { l.intensity = num(e); }});
    runBlock(st, "the " + st.name + " light block", keys);
    scene_.lights.push_back(l);
  }

  void buildRender(const Stmt& st) {
    RenderSettings& r = scene_.render;
    runBlock(st, "the render block",
             {{"sampling_distance", [&](const BlockEntry& e) { r.samplingDistance = positive(e); }},
              {"step", [&](const BlockEntry& e) {
                 r.step = num(e);
                 if (!(r.step >= 0)) throw SceneError(e.value->loc, "'step' must not be negative");
               }},
              {"width", [&](const BlockEntry& e) { r.width = positiveInt(e); }},
              {"height", [&](const BlockEntry& e) { r.height = positiveInt(e); }},
              {"spp", [&](const BlockEntry& e) { r.spp = positiveInt(e); }},
              {"background", [&](const BlockEntry& e) { r.background = vec3(e); }},
              {"max_depth", [&](const BlockEntry& e) {
                 double v = num(e);
                 if (!(v >= 0 && v <= 64 && v == std::floor(v)))
                   throw SceneError(e.value->loc, "'max_depth' must be an integer in [0, 64]");
                 r.maxDepth = int(v);
               }},
              {"min_contribution", [&](const BlockEntry& e) {
                 r.minContribution = num(e);
                 if (!(r.minContribution >= 0 && r.minContribution <= 1))
                   throw SceneError(e.value->loc, "'min_contribution' must be in [0, 1]");
               }},
              {"termination_opacity", [&](const BlockEntry& e) {
                 r.terminationOpacity = num(e);
                 if (!(r.terminationOpacity > 0 && r.terminationOpacity <= 1))
                   throw SceneError(e.value->loc, "'termination_opacity' must be in (0, 1]");
               }},
              {"bounds", [&](const BlockEntry& e) {
                 const Expr& t = *e.value;
                 if (t.kind != Expr::Kind::Tuple || t.args.size() != 6)
                   throw SceneError(t.loc, "'bounds' must be 6 numbers (xmin, ymin, zmin, xmax, ymax, zmax)");
                 double b[6];
                 for (int i = 0; i < 6; ++i) b[i] = constScalar(*t.args[i], nullptr, "a 'bounds' value");
                 if (!(b[0] < b[3] && b[1] < b[4] && b[2] < b[5]))
                   throw SceneError(t.loc, "'bounds' minimum must be below its maximum on every axis");
                 r.hasBounds = true;
                 r.boundsMin = {b[0], b[1], b[2]};
                 r.boundsMax = {b[3], b[4], b[5]};
               }}});
  }
};

}  // namespace

Scene parseScene(const std::string& path, const std::string& text,
                 const ParamOverrides& overrides) {
  Builder b(overrides);
  return b.build(path, text);
}

Scene loadScene(const std::string& path, const ParamOverrides& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    int err = errno;
    throw SceneError("cannot read scene file '" + path + "': " + std::strerror(err ? err : ENOENT));
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw SceneError("cannot read scene file '" + path + "': read error");
  return parseScene(path, ss.str(), overrides);
}

void parseOverride(const std::string& arg, ParamOverrides& out) {
  size_t eq = arg.find('=');
  if (eq == std::string::npos)
    throw SceneError("--set expects name=value, got '" + arg + "'");
  std::string name = trim(arg.substr(0, eq));
  std::string value = trim(arg.substr(eq + 1));
  bool ident = !name.empty() && (std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_');
  for (char c : name) ident = ident && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
  if (!ident) throw SceneError("--set " + arg + ": '" + name + "' is not a param name");
  double v;
  if (!parseNumber(value, v))
    throw SceneError("--set " + arg + ": '" + value + "' is not a number");
  out[name] = value;
}

}  // namespace field
