// The .cvg lexer: turns a source file into tokens, each with its 1-based line/column.
#pragma once
#include "field/diagnostics.h"

#include <memory>
#include <string>
#include <vector>

namespace field {

enum class Tok {
  End, Number, Ident, String,
  LParen, RParen, LBracket, RBracket, LBrace, RBrace,
  Comma, Semicolon, Dot, Question, Colon,
  Assign,                       // =
  Eq, Ne, Lt, Le, Gt, Ge,       // == != < <= > >=
  Plus, Minus, Star, Slash, Percent, Caret,
  Not, AndAnd, OrOr,            // ! && ||
};

struct Token {
  Tok kind = Tok::End;
  std::string text;    // source spelling (identifier name, string contents unescaped)
  double number = 0.0;
  SourceLoc loc;
};

// "')'", "identifier 'foo'", "number '1.5'", "end of file", ... for messages.
std::string describeToken(const Token& t);
// The spelling of a token kind, e.g. "')'" or "an identifier".
std::string tokName(Tok k);

// Names longer than this are refused by the lexer (so are the did-you-mean searches that
// compare names, which cost the product of the lengths).
constexpr size_t kMaxIdentifier = 1024;

// Throws SceneError at the offending character on an unexpected character, an
// unterminated string, a malformed number or an over-long name. The last token is always Tok::End.
std::vector<Token> lex(const std::shared_ptr<const SourceFile>& file);

}  // namespace field
