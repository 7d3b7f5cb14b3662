// The .cvg lexer (see lexer.h and docs/scene-language.md, "Lexical structure").
#include "field/lexer.h"

#include <algorithm>

#include <cctype>
#include <cstdio>
#include <cstdlib>

namespace field {

namespace {

bool isIdentStart(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool isIdentChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }
bool isDigit(char c) { return c >= '0' && c <= '9'; }

struct Punct { const char* text; Tok kind; };
// longest first
const Punct kPuncts[] = {
    {"==", Tok::Eq}, {"!=", Tok::Ne}, {"<=", Tok::Le}, {">=", Tok::Ge},
    {"&&", Tok::AndAnd}, {"||", Tok::OrOr},
    {"(", Tok::LParen}, {")", Tok::RParen}, {"[", Tok::LBracket}, {"]", Tok::RBracket},
    {"{", Tok::LBrace}, {"}", Tok::RBrace}, {",", Tok::Comma}, {";", Tok::Semicolon},
    {".", Tok::Dot}, {"?", Tok::Question}, {":", Tok::Colon}, {"=", Tok::Assign},
    {"<", Tok::Lt}, {">", Tok::Gt}, {"+", Tok::Plus}, {"-", Tok::Minus},
    {"*", Tok::Star}, {"/", Tok::Slash}, {"%", Tok::Percent}, {"^", Tok::Caret},
    {"!", Tok::Not},
};

}  // namespace

std::string tokName(Tok k) {
  switch (k) {
    case Tok::End: return "end of file";
    case Tok::Number: return "a number";
    case Tok::Ident: return "a name";
    case Tok::String: return "a string";
    default: break;
  }
  for (const Punct& p : kPuncts)
    if (p.kind == k) return std::string("'") + p.text + "'";
  return "?";
}

std::string describeToken(const Token& t) {
  switch (t.kind) {
    case Tok::End: return "end of file";
    case Tok::Number: return "number '" + t.text + "'";
    case Tok::Ident: return "'" + t.text + "'";
    case Tok::String: return "string \"" + t.text + "\"";
    default: return tokName(t.kind);
  }
}

std::vector<Token> lex(const std::shared_ptr<const SourceFile>& file) {
  const std::string& s = file->text;
  std::vector<Token> out;
  // About a token per 3 bytes in expression-heavy scenes (100 000 blobs: 2.4 M tokens
  // in 6 MB); reserved once instead of regrown by copying 72-byte tokens, at most 4 M
  // (a file of comments must not reserve gigabytes).
  out.reserve(std::min<size_t>(s.size() / 3 + 16, size_t(1) << 22));
  size_t i = 0;
  int line = 1;
  size_t lineStart = 0;
  auto locAt = [&](size_t pos) {
    SourceLoc l;
    l.file = file;
    l.line = line;
    l.column = static_cast<int>(pos - lineStart) + 1;
    return l;
  };
  while (i < s.size()) {
    char c = s[i];
    if (c == '\n') {
      ++i;
      ++line;
      lineStart = i;
      continue;
    }
    if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
      ++i;
      continue;
    }
    if (c == '#') {
      while (i < s.size() && s[i] != '\n') ++i;
      continue;
    }
    Token t;
    t.loc = locAt(i);
    if (isIdentStart(c)) {
      size_t b = i;
      while (i < s.size() && isIdentChar(s[i])) ++i;
      if (i - b > kMaxIdentifier)
        throw SceneError(t.loc, "identifier '" + s.substr(b, 24) + "...' is " +
                                    std::to_string(i - b) + " characters long (at most " +
                                    std::to_string(kMaxIdentifier) + ")");
      t.kind = Tok::Ident;
      t.text = s.substr(b, i - b);
      out.push_back(std::move(t));
      continue;
    }
    if (isDigit(c) || (c == '.' && i + 1 < s.size() && isDigit(s[i + 1]))) {
      size_t b = i;
      bool ok = true;
      while (i < s.size() && isDigit(s[i])) ++i;
      if (i < s.size() && s[i] == '.') {
        ++i;
        while (i < s.size() && isDigit(s[i])) ++i;
      }
      if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
        ++i;
        if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
        if (i >= s.size() || !isDigit(s[i])) ok = false;
        while (i < s.size() && isDigit(s[i])) ++i;
      }
      // a number must not run into a name or another '.': "2x", "1.2.3", "1e"
      if (i < s.size() && (isIdentChar(s[i]) || s[i] == '.')) ok = false;
      if (!ok) {
        while (i < s.size() && (isIdentChar(s[i]) || s[i] == '.')) ++i;
        std::string text = i - b > 40 ? s.substr(b, 32) + "..." : s.substr(b, i - b);
        throw SceneError(t.loc, "malformed number '" + text + "'");
      }
      t.kind = Tok::Number;
      t.text = s.substr(b, i - b);
      t.number = std::strtod(t.text.c_str(), nullptr);
      out.push_back(std::move(t));
      continue;
    }
    if (c == '"') {
      ++i;
      std::string value;
      bool closed = false;
      while (i < s.size() && s[i] != '\n') {
        if (s[i] == '"') {
          closed = true;
          ++i;
          break;
        }
        if (s[i] == '\\' && i + 1 < s.size() && s[i + 1] != '\n') {
          char e = s[i + 1];
          if (e == 'n') value += '\n';
          else if (e == 't') value += '\t';
          else if (e == '"' || e == '\\') value += e;
          else throw SceneError(locAt(i), std::string("unknown escape '\\") + e + "' in string");
          i += 2;
          continue;
        }
        value += s[i++];
      }
      if (!closed) throw SceneError(t.loc, "unterminated string");
      t.kind = Tok::String;
      t.text = value;
      out.push_back(std::move(t));
      continue;
    }
    bool matched = false;
    for (const Punct& p : kPuncts) {
      size_t n = std::char_traits<char>::length(p.text);
      if (s.compare(i, n, p.text) == 0) {
        t.kind = p.kind;
        t.text = p.text;
        i += n;
        matched = true;
        break;
      }
    }
    if (!matched) {
      std::string shown;
      if (std::isprint(static_cast<unsigned char>(c))) {
        shown = std::string("'") + c + "'";
      } else {
        char buf[16];
        std::snprintf(buf, sizeof buf, "0x%02x", static_cast<unsigned char>(c));
        shown = buf;
      }
      if (c == '&' || c == '|')
        throw SceneError(t.loc, "unexpected character " + shown + " (did you mean '" +
                                    std::string(2, c) + "'?)");
      throw SceneError(t.loc, "unexpected character " + shown);
    }
    out.push_back(std::move(t));
  }
  Token end;
  end.kind = Tok::End;
  end.loc = locAt(i);
  out.push_back(std::move(end));
  return out;
}

}  // namespace field
