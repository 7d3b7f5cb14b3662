// Recursive-descent parser for .cvg (see docs/scene-language.md for the grammar).
#include "field/parser.h"

#include "field/lexer.h"
#include "field/nesting.h"

#include <set>

namespace field {

namespace {

const std::set<std::string>& keywords() {
  static const std::set<std::string> k = {"param",  "fn",      "field",  "object", "scene",
                                          "include", "camera", "light", "render", "npr",
                                          "attribute"};
  return k;
}

class Parser {
 public:
  explicit Parser(const std::shared_ptr<const SourceFile>& file) : toks_(lex(file)) {}

  SourceUnit program(const std::shared_ptr<const SourceFile>& file) {
    SourceUnit prog;
    prog.file = file;
    while (peek().kind != Tok::End) {
      if (accept(Tok::Semicolon)) continue;
      prog.stmts.push_back(statement());
    }
    return prog;
  }

  ExprPtr wholeExpression() {
    ExprPtr e = expression();
    expect(Tok::End, "end of input");
    return e;
  }

 private:
  std::vector<Token> toks_;
  size_t pos_ = 0;
  int depth_ = 0;  // nesting of ternary() and unary(), bounded by kMaxNesting

  const Token& peek(size_t ahead = 0) const {
    size_t i = pos_ + ahead;
    return i < toks_.size() ? toks_[i] : toks_.back();
  }
  const Token& next() {
    const Token& t = peek();
    if (pos_ < toks_.size() - 1) ++pos_;
    return t;
  }
  bool accept(Tok k) {
    if (peek().kind != k) return false;
    next();
    return true;
  }
  [[noreturn]] void fail(const std::string& expected) const {
    throw SceneError(peek().loc, "expected " + expected + ", found " + describeToken(peek()));
  }
  const Token& expect(Tok k, const std::string& what = {}) {
    if (peek().kind != k) fail(what.empty() ? tokName(k) : what);
    return next();
  }
  bool atKeyword(const char* kw) const {
    return peek().kind == Tok::Ident && peek().text == kw;
  }
  const Token& declName(const char* what) {
    if (peek().kind != Tok::Ident) fail(std::string("a ") + what + " name");
    if (keywords().count(peek().text))
      throw SceneError(peek().loc, "'" + peek().text + "' is a keyword and cannot name a " + what);
    return next();
  }

  Stmt statement() {
    const Token& kw = peek();
    if (kw.kind != Tok::Ident || !keywords().count(kw.text)) {
      std::string hint;
      if (kw.kind == Tok::Ident && peek(1).kind == Tok::Assign)
        hint = " (declare it with 'param', 'field' or 'object')";
      throw SceneError(kw.loc, "expected a statement (param, fn, field, object, attribute, scene, "
                               "include, camera, light, render or npr), found " +
                                   describeToken(kw) + hint);
    }
    Stmt st;
    st.loc = kw.loc;
    std::string k = next().text;
    if (k == "param" || k == "field") {
      st.kind = k == "param" ? Stmt::Kind::Param : Stmt::Kind::Field;
      const Token& n = declName(k.c_str());
      st.name = n.text;
      st.nameLoc = n.loc;
      expect(Tok::Assign);
      st.expr = expression();
    } else if (k == "fn") {
      st.kind = Stmt::Kind::Fn;
      const Token& n = declName("function");
      st.name = n.text;
      st.nameLoc = n.loc;
      expect(Tok::LParen);
      if (peek().kind != Tok::RParen) {
        do {
          const Token& pn = declName("parameter");
          for (const std::string& prev : st.fnParams)
            if (prev == pn.text)
              throw SceneError(pn.loc, "duplicate parameter '" + pn.text + "' of fn '" +
                                           st.name + "'");
          st.fnParams.push_back(pn.text);
          st.fnParamLocs.push_back(pn.loc);
        } while (accept(Tok::Comma));
      }
      expect(Tok::RParen, "',' or ')'");
      expect(Tok::Assign);
      st.expr = expression();
    } else if (k == "object") {
      const Token& n = declName("object");
      st.name = n.text;
      st.nameLoc = n.loc;
      if (accept(Tok::Assign)) {
        st.kind = Stmt::Kind::ObjectTerm;
        st.expr = expression();
      } else if (peek().kind == Tok::LBrace) {
        st.kind = Stmt::Kind::ObjectBlock;
        st.entries = block();
      } else {
        fail("'{' or '='");
      }
    } else if (k == "scene") {
      st.kind = Stmt::Kind::Scene;
      st.nameLoc = st.loc;
      expect(Tok::Assign);
      st.expr = expression();
    } else if (k == "attribute") {
      st.kind = Stmt::Kind::Attribute;
      const Token& n = declName("attribute");
      st.name = n.text;
      st.nameLoc = n.loc;
    } else if (k == "include") {
      st.kind = Stmt::Kind::Include;
      const Token& s = expect(Tok::String, "a file name in double quotes");
      st.name = s.text;
      st.nameLoc = s.loc;
    } else if (k == "camera" || k == "render" || k == "npr") {
      st.kind = k == "camera" ? Stmt::Kind::Camera : (k == "render" ? Stmt::Kind::Render : Stmt::Kind::Npr);
      st.nameLoc = st.loc;
      st.entries = block();
    } else {  // light
      st.kind = Stmt::Kind::Light;
      if (peek().kind != Tok::Ident) fail("a light kind (directional or point)");
      const Token& n = next();
      if (n.text != "directional" && n.text != "point")
        throw SceneError(n.loc, "unknown light kind '" + n.text + "' (expected directional or point)");
      st.name = n.text;
      st.nameLoc = n.loc;
      st.entries = block();
    }
    return st;
  }

  std::vector<BlockEntry> block() {
    expect(Tok::LBrace);
    std::vector<BlockEntry> entries;
    for (;;) {
      if (accept(Tok::Comma) || accept(Tok::Semicolon)) continue;
      if (accept(Tok::RBrace)) break;
      if (peek().kind != Tok::Ident) fail("a key or '}'");
      BlockEntry e;
      e.key = peek().text;
      e.keyLoc = next().loc;
      expect(Tok::Assign);
      e.value = expression();
      entries.push_back(std::move(e));
    }
    return entries;
  }

  static std::shared_ptr<Expr> make(Expr::Kind k, const SourceLoc& loc) {
    auto e = std::make_shared<Expr>();
    e->kind = k;
    e->loc = loc;
    return e;
  }

  ExprPtr expression() { return ternary(); }

  // Every nesting of the grammar (parentheses, calls, lists, ?: branches) passes through
  // ternary(); prefix operators and powers recurse through unary() without it. Each of
  // the three counts one level, so "((x))" is 3 levels and "--x" 3.
  ExprPtr ternary() {
    NestingGuard guard(depth_, kMaxNesting, peek().loc, "expression");
    ExprPtr c = binary(0);
    if (peek().kind != Tok::Question) return c;
    auto e = make(Expr::Kind::Ternary, c->loc);
    e->opLoc = next().loc;
    e->args.push_back(c);
    e->args.push_back(ternary());
    expect(Tok::Colon, "':' of the conditional");
    e->args.push_back(ternary());
    return e;
  }

  // binary levels, lowest first: || ; && ; == != ; < <= > >= ; + - ; * / %
  static int level(Tok k) {
    switch (k) {
      case Tok::OrOr: return 0;
      case Tok::AndAnd: return 1;
      case Tok::Eq: case Tok::Ne: return 2;
      case Tok::Lt: case Tok::Le: case Tok::Gt: case Tok::Ge: return 3;
      case Tok::Plus: case Tok::Minus: return 4;
      case Tok::Star: case Tok::Slash: case Tok::Percent: return 5;
      default: return -1;
    }
  }

  ExprPtr binary(int minLevel) {
    if (minLevel > 5) return unary();
    ExprPtr lhs = binary(minLevel + 1);
    while (level(peek().kind) == minLevel) {
      const Token& op = next();
      auto e = make(Expr::Kind::Binary, lhs->loc);
      e->opLoc = op.loc;
      e->op = op.text;
      e->args.push_back(lhs);
      e->args.push_back(binary(minLevel + 1));
      lhs = e;
    }
    return lhs;
  }

  ExprPtr unary() {
    Tok k = peek().kind;
    if (k == Tok::Minus || k == Tok::Plus || k == Tok::Not) {
      NestingGuard guard(depth_, kMaxNesting, peek().loc, "expression");
      const Token& op = next();
      auto e = make(Expr::Kind::Unary, op.loc);
      e->opLoc = op.loc;
      e->op = op.text;
      e->args.push_back(unary());
      return e;
    }
    return power();
  }

  ExprPtr power() {
    ExprPtr base = postfix();
    if (peek().kind != Tok::Caret) return base;
    NestingGuard guard(depth_, kMaxNesting, peek().loc, "expression");
    auto e = make(Expr::Kind::Binary, base->loc);
    e->opLoc = next().loc;
    e->op = "^";
    e->args.push_back(base);
    e->args.push_back(unary());  // right-assoc; allows 2^-1
    return e;
  }

  ExprPtr postfix() {
    ExprPtr e = primary();
    while (peek().kind == Tok::Dot) {
      SourceLoc dot = next().loc;
      if (peek().kind != Tok::Ident) fail("a component name (x, y or z) after '.'");
      const Token& n = next();
      if (n.text != "x" && n.text != "y" && n.text != "z")
        throw SceneError(n.loc, "unknown component '" + n.text + "' (expected x, y or z)");
      auto m = make(Expr::Kind::Member, e->loc);
      m->opLoc = dot;
      m->name = n.text;
      m->args.push_back(e);
      e = m;
    }
    return e;
  }

  ExprPtr primary() {
    const Token& t = peek();
    switch (t.kind) {
      case Tok::Number: {
        auto e = make(Expr::Kind::Number, t.loc);
        e->number = t.number;
        next();
        return e;
      }
      case Tok::Ident: {
        if (keywords().count(t.text))
          throw SceneError(t.loc, "expected an expression, found keyword '" + t.text + "'");
        next();
        if (peek().kind == Tok::LParen) {
          auto e = make(Expr::Kind::Call, t.loc);
          e->name = t.text;
          next();
          if (peek().kind != Tok::RParen) {
            do {
              // `key = value`: a named argument (after the positional ones).
              if (peek().kind == Tok::Ident && peek(1).kind == Tok::Assign) {
                std::string key = next().text;
                next();
                e->args.push_back(expression());
                e->argNames.push_back(key);
              } else {
                if (!e->argNames.empty() && !e->argNames.back().empty())
                  fail("a named argument 'name = value' (positional arguments come first)");
                e->args.push_back(expression());
                e->argNames.push_back("");
              }
            } while (accept(Tok::Comma));
          }
          expect(Tok::RParen, "',' or ')'");
          return e;
        }
        auto e = make(Expr::Kind::Name, t.loc);
        e->name = t.text;
        return e;
      }
      case Tok::String: {
        auto e = make(Expr::Kind::String, t.loc);
        e->name = t.text;
        next();
        return e;
      }
      case Tok::LParen: {
        SourceLoc loc = next().loc;
        ExprPtr first = expression();
        if (!accept(Tok::Comma)) {
          expect(Tok::RParen, "')'");
          return first;
        }
        auto e = make(Expr::Kind::Tuple, loc);
        e->args.push_back(first);
        do e->args.push_back(expression());
        while (accept(Tok::Comma));
        expect(Tok::RParen, "',' or ')'");
        return e;
      }
      case Tok::LBracket: {
        auto e = make(Expr::Kind::List, next().loc);
        if (peek().kind != Tok::RBracket) {
          do e->args.push_back(expression());
          while (accept(Tok::Comma));
        }
        expect(Tok::RBracket, "',' or ']'");
        return e;
      }
      default:
        fail("an expression");
    }
  }
};

}  // namespace

bool isKeyword(const std::string& name) { return keywords().count(name) != 0; }

SourceUnit parseSourceUnit(const std::shared_ptr<const SourceFile>& file) {
  Parser p(file);
  return p.program(file);
}

ExprPtr parseExpression(const std::shared_ptr<const SourceFile>& file) {
  Parser p(file);
  return p.wholeExpression();
}

}  // namespace field
