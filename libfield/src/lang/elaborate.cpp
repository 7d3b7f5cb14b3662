// Elaborates parsed .cvg programs into a Scene: collects every declaration (across
// includes) first, then elaborates lazily with memoisation, so declarations may appear
// in any order. This file holds the files and includes, the declarations and their
// lazy elaboration, objects and the root, and the public entry points parseScene,
// loadScene and parseOverride; expressions are in expressions.cpp, calls and the
// builtin table in builtins.cpp. See docs/scene-language.md.
#include "elaborate.h"

#include "field/cvg.h"
#include "field/parser.h"
#include "field/scene.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>

namespace field {

namespace lang {

// A scene or included file, read whole after the checks that keep a careless path from
// blocking (a FIFO), never ending (/dev/zero) or exhausting memory: it must be a regular
// file of at most kMaxSceneBytes. `at` is the include statement (null for the scene).
std::string readSceneFile(const std::string& path, const SourceLoc* at, const char* what) {
  auto fail = [&](const std::string& why) -> SceneError {
    std::string m = std::string("cannot read ") + what + " '" + path + "': " + why;
    return at ? SceneError(*at, m) : SceneError(m);
  };
  std::error_code ec;
  fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw fail(std::strerror(ENOENT));
  if (fs::is_directory(st)) throw fail("it is a directory");
  if (!fs::is_regular_file(st))
    throw fail("it is not a regular file (a FIFO, a socket or a device node)");
  auto size = fs::file_size(path, ec);
  if (!ec && size > kMaxSceneBytes)
    throw fail("it is " + std::to_string(size >> 20) + " MiB; scene files are at most " +
               std::to_string(kMaxSceneBytes >> 20) + " MiB");
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    int err = errno;
    throw fail(std::strerror(err ? err : ENOENT));
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw fail("read error");
  return ss.str();
}

const char* typeName(Type t) {
  switch (t) {
    case Type::Scalar: return "scalar";
    case Type::Vec3: return "vec3";
    case Type::Object: return "object";
    case Type::List: return "list";
  }
  return "?";
}

const char* kindWord(Decl::Kind k) {
  switch (k) {
    case Decl::Kind::Param: return "param";
    case Decl::Kind::Fn: return "fn";
    case Decl::Kind::Field: return "field";
    case Decl::Kind::Object: return "object";
  }
  return "?";
}

std::string locString(const SourceLoc& l) {
  if (!l.file) return "<command line>";
  return l.file->path + ":" + std::to_string(l.line) + ":" + std::to_string(l.column);
}

namespace {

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

}  // namespace

std::string suggestion(const std::string& name, const std::vector<std::string>& candidates) {
  std::string best;
  size_t bestD = 3;
  for (const std::string& c : candidates) {
    // The distance is at least the difference in length: skip what cannot be close.
    if ((name.size() > c.size() ? name.size() - c.size() : c.size() - name.size()) > 2) continue;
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

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

Scene Elaborator::build(const std::string& path, const std::string& text) {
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

// ---------------------------------------------------------------- files, declarations

std::string Elaborator::canonicalKey(const std::string& path) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(fs::absolute(fs::path(path), ec), ec);
  if (ec) return fs::path(path).lexically_normal().string();
  return c.string();
}

void Elaborator::addFile(const std::string& path, const std::string& text, const Stmt* includedBy) {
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
      case Stmt::Kind::Attribute: declareAttribute(st); break;
    }
  }
  includeStack_.pop_back();
  includeStackShown_.pop_back();
}

void Elaborator::include(const Stmt& st, const std::string& fromPath) {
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
  if (includeStack_.size() >= kMaxIncludeDepth)
    throw SceneError(st.nameLoc, "includes nested deeper than " +
                                     std::to_string(kMaxIncludeDepth) + " files");
  addFile(shown, readSceneFile(shown, &st.nameLoc, "included file"), &st);
}

void Elaborator::single(const Stmt*& slot, const Stmt& st, const char* what) {
  if (slot)
    throw SceneError(st.loc, std::string("duplicate '") + what + "' statement (first at " +
                                 locString(slot->loc) + ")");
  slot = &st;
}

void Elaborator::declareAttribute(const Stmt& st) {
  if (st.name == "opacity" || st.name == "color" || isStandardAttribute(st.name) ||
      isEffectFlag(st.name))
    throw SceneError(st.nameLoc, "'" + st.name +
                                     "' is a standard attribute; 'attribute' declares other names");
  auto [it, fresh] = userAttributes_.emplace(st.name, &st);
  if (!fresh)
    throw SceneError(st.nameLoc, "attribute '" + st.name + "' declared twice (first at " +
                                     locString(it->second->nameLoc) + ")");
}

void Elaborator::checkAttributeKey(const BlockEntry& e, const Stmt& object) const {
  if (e.key == "opacity" || e.key == "color" || isStandardAttribute(e.key) ||
      isEffectFlag(e.key) || userAttributes_.count(e.key))
    return;
  std::vector<std::string> known = {"opacity", "color", "visible", "in_reflections",
                                    "casts_shadows", "refracts"};
  for (const AttributeInfo& a : standardAttributes()) known.push_back(a.name);
  for (const auto& [name, st] : userAttributes_) known.push_back(name);
  std::string hint = suggestion(e.key, known);
  if (hint.empty() && (e.key == "colour" || e.key == "rgb"))
    hint = "; did you mean 'color'?";
  throw SceneError(e.keyLoc, "unknown attribute '" + e.key + "' in object '" + object.name + "'" +
                                 hint + " (a user attribute is declared first: attribute " +
                                 e.key + ")");
}

void Elaborator::declare(const Stmt& st, Decl::Kind kind) {
  if (findBuiltin(st.name))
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

void Elaborator::checkOverrides() {
  std::vector<std::string> params;
  for (const Decl& d : decls_)
    if (d.kind == Decl::Kind::Param) params.push_back(d.stmt->name);
  std::vector<std::string> fields;
  for (const Decl& d : decls_)
    if (d.kind == Decl::Kind::Field) fields.push_back(d.stmt->name);
  const std::string prefix = kFieldOverridePrefix;
  for (const auto& kv : overrides_) {
    if (kv.first.compare(0, prefix.size(), prefix) == 0) {
      const std::string name = kv.first.substr(prefix.size());
      auto it = declIndex_.find(name);
      if (it == declIndex_.end() || decls_[it->second].kind != Decl::Kind::Field) {
        std::string list;
        for (const std::string& f : fields) list += (list.empty() ? "" : ", ") + f;
        throw SceneError("--field " + name + "=" + kv.second + ": the scene has no field '" +
                         name + "' (" +
                         (fields.empty() ? std::string("it declares no fields")
                                         : "fields: " + list) +
                         ")");
      }
      fieldOverrides_[name] = kv.second;
      continue;
    }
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
void Elaborator::checkFnNames(const Stmt& fn) {
  std::set<std::string> locals(fn.fnParams.begin(), fn.fnParams.end());
  // Pre-order, left to right, with an explicit stack: a body may be a sum of 100 000 terms.
  std::vector<const Expr*> todo{fn.expr.get()};
  while (!todo.empty()) {
    const Expr& e = *todo.back();
    todo.pop_back();
    if (e.kind == Expr::Kind::Name) {
      if (!locals.count(e.name) && !declIndex_.count(e.name) &&
          !isBuiltin(e.name, Builtin::Kind::Constant))
        unknownName(e, &locals);
    } else if (e.kind == Expr::Kind::Call) {
      if (!declIndex_.count(e.name) && !isBuiltin(e.name, Builtin::Kind::Function))
        unknownFunction(e);
    }
    for (auto it = e.args.rbegin(); it != e.args.rend(); ++it) todo.push_back(it->get());
  }
}

// ---------------------------------------------------------------- lazy elaboration
// force() elaborates a declaration on first use and memoises it; a declaration met
// again while in progress is a cycle.

const Value& Elaborator::force(size_t idx, const SourceLoc& refLoc) {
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
      auto ov = fieldOverrides_.find(st.name);
      if (ov != fieldOverrides_.end()) {
        // --field NAME=FILE: volume("FILE", grid = "NAME") in place of the definition.
        auto str = [&](const std::string& text) {
          auto e = std::make_shared<Expr>();
          e->kind = Expr::Kind::String;
          e->loc = st.expr->loc;
          e->name = text;
          return ExprPtr(e);
        };
        auto callExpr = std::make_shared<Expr>();
        callExpr->kind = Expr::Kind::Call;
        callExpr->loc = st.expr->loc;
        callExpr->name = "volume";
        callExpr->args = {str(ov->second), str(st.name)};
        callExpr->argNames = {"", "grid"};
        try {
          v = eval(*callExpr, nullptr);
        } catch (const SceneError& e) {
          throw SceneError("--field " + st.name + "=" + ov->second + ": " + e.message());
        }
        if (v.type != Type::Scalar)
          throw SceneError("--field " + st.name + "=" + ov->second + ": grid '" + st.name +
                           "' is not a float grid");
        break;
      }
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

// ---------------------------------------------------------------- objects and the root

Value Elaborator::objectBlock(const Stmt& st) {
  SpatialObject o;
  std::map<std::string, const BlockEntry*> seen;
  std::map<std::string, NodeId> flags;
  for (const BlockEntry& e : st.entries) {
    checkAttributeKey(e, st);
    // `color` is red, green and blue at once: each is set once, by either spelling.
    const bool color = e.key == "color";
    std::vector<std::string> sets = color ? std::vector<std::string>{"red", "green", "blue"}
                                          : std::vector<std::string>{e.key};
    for (const std::string& k : sets) {
      auto it = seen.find(k);
      if (it == seen.end()) continue;
      throw SceneError(e.keyLoc, "attribute '" + k + "' set twice in object '" + st.name + "'" +
                                     (color ? " ('color' sets red, green and blue)" : "") +
                                     " (first at " + locString(it->second->keyLoc) +
                                     (it->second->key != k ? ", by 'color'" : "") + ")");
    }
    Value v = eval(*e.value, nullptr);
    if (color) {
      if (v.type != Type::Vec3)
        throw SceneError(e.value->loc, std::string("attribute 'color' must be a vec3 (red, green, blue), found ") +
                                           typeName(v.type) +
                                           "; for a grey give vec3(g, g, g) or set red, green, blue");
      for (int c = 0; c < 3; ++c) {
        static const char* kRgb[3] = {"red", "green", "blue"};
        o.attributes[kRgb[c]] = v.v[c];
        seen[kRgb[c]] = &e;
      }
      continue;
    }
    seen[e.key] = &e;
    if (v.type != Type::Scalar)
      throw SceneError(e.value->loc,
                       "attribute '" + e.key + "' must be a scalar field, found " +
                           typeName(v.type) +
                           (v.type == Type::Vec3 && (e.key == "red" || e.key == "green" ||
                                                     e.key == "blue")
                                ? "; 'color' takes a vec3 for red, green and blue"
                                : ""));
    if (e.key == "opacity") o.opacity = v.s;
    else if (isEffectFlag(e.key)) flags[e.key] = v.s;
    else o.attributes[e.key] = v.s;
  }
  if (o.opacity == kNoNode)
    throw SceneError(st.nameLoc, "object '" + st.name + "' has no 'opacity' attribute");
  return Value::object(applyFlags(o, flags));
}

Value Elaborator::objectTerm(const Stmt& st) {
  Value v = eval(*st.expr, nullptr);
  if (v.type != Type::Object)
    throw SceneError(st.expr->loc, "object '" + st.name + "' must be an object term, found " +
                                       typeName(v.type));
  return v;
}

void Elaborator::buildRoot() {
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

}  // namespace lang


Scene parseScene(const std::string& path, const std::string& text,
                 const ParamOverrides& overrides) {
  Scene scene;
  runOnDeepStack([&] {
    lang::Elaborator b(overrides);
    scene = b.build(path, text);
  });
  return scene;
}

Scene loadScene(const std::string& path, const ParamOverrides& overrides) {
  return parseScene(path, lang::readSceneFile(path, nullptr, "scene file"), overrides);
}

namespace {

// "NAME=REST" of a command-line option (`option`, `what` the name is) split and checked:
// NAME an identifier, REST trimmed.
std::pair<std::string, std::string> splitNamed(const std::string& arg, const char* option,
                                               const char* form, const char* what) {
  size_t eq = arg.find('=');
  if (eq == std::string::npos)
    throw SceneError(std::string(option) + " expects " + form + ", got '" + arg + "'");
  std::string name = lang::trim(arg.substr(0, eq));
  bool ident = !name.empty() && (std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_');
  for (char c : name) ident = ident && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
  if (!ident)
    throw SceneError(std::string(option) + " " + arg + ": '" + name + "' is not a " + what + " name");
  return {name, lang::trim(arg.substr(eq + 1))};
}

}  // namespace

void parseFieldOverride(const std::string& arg, ParamOverrides& out) {
  auto [name, file] = splitNamed(arg, "--field", "NAME=FILE.vdb", "field");
  if (file.empty()) throw SceneError("--field " + arg + ": no file after '='");
  out[kFieldOverridePrefix + name] = std::filesystem::absolute(file).lexically_normal().string();
}

void parseOverride(const std::string& arg, ParamOverrides& out) {
  auto [name, value] = splitNamed(arg, "--set", "name=value", "param");
  double v;
  if (!lang::parseNumber(value, v))
    throw SceneError("--set " + arg + ": '" + value + "' is not a number");
  out[name] = value;
}

}  // namespace field
