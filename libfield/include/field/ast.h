// The .cvg abstract syntax tree, as produced by the parser (parser.h) and elaborated by
// the scene builder (scene.h) into Dag nodes and spatial objects.
#pragma once
#include "field/diagnostics.h"

#include <memory>
#include <string>
#include <vector>

namespace field {

struct Expr;
using ExprPtr = std::shared_ptr<const Expr>;

struct Expr {
  enum class Kind {
    Number,   // number
    Name,     // name
    Call,     // name(args..., key = value...)   argNames: "" for positional arguments
    String,   // "text"                    name: the unescaped contents
    Unary,    // op args[0]              op: "-", "+", "!"
    Binary,   // args[0] op args[1]      op: "+", "-", "*", "/", "%", "^", "<", ..., "&&", "||"
    Ternary,  // args[0] ? args[1] : args[2]
    Tuple,    // (args...), at least 2 components
    List,     // [args...]
    Member,   // args[0] . name          name: "x", "y", "z"
  };
  Kind kind = Kind::Number;
  SourceLoc loc;     // where the expression starts
  SourceLoc opLoc;   // Unary/Binary/Ternary/Member: the operator token
  double number = 0.0;
  std::string name;  // Name, Call, Member
  std::string op;    // Unary, Binary
  std::vector<ExprPtr> args;
  std::vector<std::string> argNames;  // Call: one per argument, "" when positional

  Expr() = default;
  Expr(const Expr&) = default;
  Expr(Expr&&) = default;
  Expr& operator=(const Expr&) = default;
  Expr& operator=(Expr&&) = default;
  // Iterative: a chain of 100 000 operators would overflow the stack if each node's
  // destructor destroyed its children recursively (ast.cpp).
  ~Expr();
};

// `key = value` inside a `{ ... }` block.
struct BlockEntry {
  std::string key;
  SourceLoc keyLoc;
  ExprPtr value;
};

struct Stmt {
  enum class Kind { Param, Fn, Field, ObjectBlock, ObjectTerm, Scene, Include, Camera, Light, Render, Npr,
                    Attribute };
  Kind kind = Kind::Param;
  SourceLoc loc;                     // the statement's keyword
  std::string name;                  // declared name; Include: the path; Light: the kind;
                                     // Attribute: the user attribute declared
  SourceLoc nameLoc;                 // the name (Include: the string; Light: the kind)
  std::vector<std::string> fnParams;  // Fn
  std::vector<SourceLoc> fnParamLocs;
  ExprPtr expr;                      // Param, Fn, Field, ObjectTerm, Scene
  std::vector<BlockEntry> entries;   // ObjectBlock, Camera, Light, Render
};

struct SourceUnit {
  std::shared_ptr<const SourceFile> file;
  std::vector<Stmt> stmts;
};

}  // namespace field
