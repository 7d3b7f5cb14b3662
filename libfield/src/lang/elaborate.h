// Private to libfield's scene-language elaboration (src/lang/*.cpp): the values an
// expression elaborates to, declarations and scopes, the Elaborator that turns parsed
// .cvg programs into a Scene, the argument checks, and the ONE table of builtins
// (constants and functions: name, arity, named options, handler). Each builtins_*.cpp
// file contributes its family's entries; builtins.cpp concatenates them and dispatches
// calls through the table. See docs/scene-language.md.
#pragma once
#include "field/ast.h"
#include "field/dag.h"
#include "field/diagnostics.h"
#include "field/nesting.h"
#include "field/parser.h"
#include "field/scene.h"
#include "field/spatial_object.h"
#include "field/vec3.h"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <utility>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace field::lang {

namespace fs = std::filesystem;

// ---------------------------------------------------------------- files

constexpr std::uintmax_t kMaxSceneBytes = std::uintmax_t(256) << 20;  // one scene or include
constexpr size_t kMaxIncludeDepth = 100;

// Reads a scene (at = null) or an included file (at = the include's path) whole; a
// SceneError naming it when it is missing, not a regular file or over kMaxSceneBytes.
std::string readSceneFile(const std::string& path, const SourceLoc* at, const char* what);

// ---------------------------------------------------------------- values

enum class Type { Scalar, Vec3, Object, List };

const char* typeName(Type t);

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

// Bindings of a user fn's parameters while its body is inlined (and of O, R, G, B, L in
// the npr block).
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

const char* kindWord(Decl::Kind k);

// ---------------------------------------------------------------- message helpers

std::string locString(const SourceLoc& l);
// "; did you mean 'c'?" for the first closest candidate (edit distance 1, or 2 for
// names of 5 or more characters), else "".
std::string suggestion(const std::string& name, const std::vector<std::string>& candidates);
bool parseNumber(const std::string& text, double& out);  // whole text, finite
std::string trim(const std::string& s);                  // spaces and tabs
std::string plural(size_t n, const char* word);          // "1 argument", "2 arguments"
std::string fmt(double v);                               // as an ostream prints it
NodeId clamp01(Dag& d, NodeId t);                        // clamp(t, 0, 1)

// ---------------------------------------------------------------- argument checks
// Each throws a SceneError at `at` (or the expression's location) naming `what`.

void needNumeric(const Value& v, const Expr& at, const std::string& what);  // scalar or vec3
void needScalar(const Value& v, const Expr& at, const std::string& what);
// A string literal (a file name or an option such as interp = "tricubic").
std::string stringArg(const Expr& x, const std::string& what);

// ---------------------------------------------------------------- the builtin table

class Elaborator;
struct Call;

// How many positional arguments a builtin takes.
struct Arity {
  static constexpr size_t kMany = std::numeric_limits<size_t>::max();
  size_t min = 0, max = 0;
  bool endsOnly = false;  // min or max, nothing between (noise: 1 or 3)

  static Arity none() { return {0, 0, false}; }
  static Arity exactly(size_t k) { return {k, k, false}; }
  static Arity atLeast(size_t k) { return {k, kMany, false}; }
  static Arity range(size_t lo, size_t hi) { return {lo, hi, false}; }
  static Arity either(size_t a, size_t b) { return {a, b, true}; }
  bool allows(size_t n) const {
    return endsOnly ? n == min || n == max : n >= min && n <= max;
  }
};

// One entry of the table. A Constant (p, x, y, z, pi) is used as a name: no arguments,
// its handler gets a Call without any. A Function is called as name(...): the call's
// options are checked against `options`, then its positional arguments against
// `arity`, before the handler runs.
struct Builtin {
  enum class Kind { Constant, Function };
  std::string name;
  Kind kind = Kind::Function;
  Arity arity;
  // What the arity error says after "'name' expects "; empty: "2 arguments" or "at
  // least 2 arguments" from an exactly / atLeast arity (others must spell it out).
  std::string expects;
  // The `key = value` options it accepts, in the order error messages list them. A
  // builtin without options rejects named arguments ("takes no named arguments").
  std::vector<std::string> options;
  // The arity error counts "positional arguments" (builtins with options, warp, bend).
  bool countsPositional = false;
  std::function<Value(Call&)> handler;
};

// Entry builders for the family files. `entry`: a function without options; its arity
// error counts all arguments. `entryWithOptions`: named options; the arity is that of
// the positional arguments and its error counts them ("got 2 positional arguments").
Builtin entry(std::string name, Arity arity, std::function<Value(Call&)> handler,
              std::string expects = "");
Builtin entryWithOptions(std::string name, std::vector<std::string> options, Arity arity,
                         std::string expects, std::function<Value(Call&)> handler);

// Each family's entries (builtins_math.cpp, builtins_procedural.cpp,
// builtins_spatial.cpp, builtins_discrete.cpp, scene_blocks.cpp).
std::vector<Builtin> mathBuiltins();
std::vector<Builtin> proceduralBuiltins();
std::vector<Builtin> spatialBuiltins();
std::vector<Builtin> discreteBuiltins();
std::vector<Builtin> sceneBuiltins();

// The table: every family's entries, by name (builtins.cpp).
const std::map<std::string, const Builtin*>& builtinIndex();
const Builtin* findBuiltin(const std::string& name);  // nullptr when not a builtin
bool isBuiltin(const std::string& name, Builtin::Kind kind);
std::vector<std::string> builtinNames(Builtin::Kind kind);  // sorted

struct CallArgs {
  std::vector<const Expr*> pos;
  std::map<std::string, const Expr*> named;
};

// One call of a builtin being elaborated: its table entry, the call expression, the
// scope its arguments are evaluated in, and its arguments split into positional and
// named ones (already checked against the entry's options and arity). The accessors
// evaluate positional argument i and check it, naming it "argument i+1 of 'name'".
struct Call {
  Elaborator& el;
  const Builtin& fn;
  const Expr& e;
  const Scope* sc;
  CallArgs a;

  Dag& dag() const;
  size_t argc() const { return a.pos.size(); }
  const Expr& at(size_t i) const { return *a.pos[i]; }
  const Expr* option(const std::string& key) const;  // nullptr when not given
  std::string argName(size_t i) const;               // "argument 2 of 'clamp'"
  NodeId K(double v) const;                          // a constant node

  Value arg(size_t i) const;
  NodeId scalar(size_t i) const;
  Value vec(size_t i) const;
  Value point(size_t i) const;  // a vec3, called a point in the message
  SpatialObject object(size_t i) const;
  double constArg(size_t i) const;
  double positiveArg(size_t i) const;
  double openUnit(size_t i) const;  // a constant in (0, 1)

  [[noreturn]] void arityError() const;
};

// ---------------------------------------------------------------- the elaborator

// Turns a scene's source units into a Scene. One per parseScene call; its member
// functions are defined in elaborate.cpp (files, declarations, objects, the root),
// expressions.cpp, builtins.cpp (calls) and scene_blocks.cpp (effect flags, blocks).
class Elaborator {
 public:
  explicit Elaborator(const ParamOverrides& overrides) : overrides_(overrides) {}

  Scene build(const std::string& path, const std::string& text);

  // ------------------------------------------------ what the builtins use
  Dag& dag() { return *dag_; }
  Scene& scene() { return scene_; }
  // Datasets loaded so far, by file and options, so each is read once.
  std::map<std::string, std::vector<DatasetPtr>>& datasets() { return datasets_; }

  Value eval(const Expr& e, const Scope* sc);
  bool constOf(NodeId n, double& out) const;  // false when n depends on the point
  double constScalar(const Expr& e, const Scope* sc, const std::string& what);
  Vec3 constVec(const Expr& e, const Scope* sc, const std::string& what);
  double constPositive(const Expr& e, const Scope* sc, const std::string& what);

  static std::string canonicalKey(const std::string& path);

  // Effect flags (scene_blocks.cpp): visible, in_reflections, casts_shadows, refracts
  // and receives_shadows scale what a class of rays sees of an object.
  static bool isEffectFlag(const std::string& k);
  SpatialObject applyFlags(SpatialObject o, const std::map<std::string, NodeId>& flags);

 private:
  // files, declarations (elaborate.cpp)
  void addFile(const std::string& path, const std::string& text, const Stmt* includedBy);
  void include(const Stmt& st, const std::string& fromPath);
  void single(const Stmt*& slot, const Stmt& st, const char* what);
  void declare(const Stmt& st, Decl::Kind kind);
  void declareAttribute(const Stmt& st);
  // Object-block keys: opacity, the standard attributes, the effect flags, `color` (a
  // vec3 for red, green, blue) and the declared user attributes. Throws at the key,
  // with a did-you-mean, for any other.
  void checkAttributeKey(const BlockEntry& e, const Stmt& object) const;
  void checkOverrides();
  void checkFnNames(const Stmt& fn);
  const Value& force(size_t idx, const SourceLoc& refLoc);
  Value objectBlock(const Stmt& st);
  Value objectTerm(const Stmt& st);
  void buildRoot();

  // expressions (expressions.cpp)
  [[noreturn]] void unknownName(const Expr& e, const std::set<std::string>* locals);
  [[noreturn]] void unknownFunction(const Expr& e);
  Value lookup(const Expr& e, const Scope* sc);
  Value binary(const Expr& e, const Scope* sc);
  Value applyBinary(const Expr& e, const Value& a, const Value& b);

  // calls (builtins.cpp)
  Value call(const Expr& e, const Scope* sc);
  Value inlineFn(const Stmt& fn, const Expr& e, const Scope* sc);
  Value builtin(const Builtin& b, const Expr& e, const Scope* sc);
  CallArgs splitArgs(const Expr& e, const std::vector<std::string>& allowed);

  // camera, light, render and npr blocks (scene_blocks.cpp)
  void buildNpr(const Stmt& st);
  void buildCamera(const Stmt& st);
  void buildLight(const Stmt& st);
  void buildRender(const Stmt& st);

  const ParamOverrides& overrides_;
  std::map<std::string, double> overrideValues_;
  std::map<std::string, std::string> fieldOverrides_;  // --field NAME=FILE: name -> file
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
  int depth_ = 0;  // nesting of eval(), bounded by kMaxElaboration (field/nesting.h)
  const Stmt* sceneStmt_ = nullptr;
  const Stmt* cameraStmt_ = nullptr;
  const Stmt* renderStmt_ = nullptr;
  const Stmt* nprStmt_ = nullptr;
  std::vector<const Stmt*> lightStmts_;
  std::map<std::string, const Stmt*> userAttributes_;  // `attribute NAME` statements
  std::map<std::string, std::vector<DatasetPtr>> datasets_;
};

}  // namespace field::lang
