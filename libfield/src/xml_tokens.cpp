// The minimal XML tokenizer (xml_tokens.h).
#include "xml_tokens.h"

#include "field/volume_file.h"

#include <cctype>
#include <cstdlib>

namespace field::xml {

namespace {
bool nameChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' ||
         c == ':' || static_cast<unsigned char>(c) >= 0x80;
}
bool space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

void appendUtf8(std::string& out, unsigned long cp) {
  if (cp < 0x80) out += char(cp);
  else if (cp < 0x800) {
    out += char(0xC0 | (cp >> 6));
    out += char(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += char(0xE0 | (cp >> 12));
    out += char(0x80 | ((cp >> 6) & 0x3F));
    out += char(0x80 | (cp & 0x3F));
  } else {
    out += char(0xF0 | (cp >> 18));
    out += char(0x80 | ((cp >> 12) & 0x3F));
    out += char(0x80 | ((cp >> 6) & 0x3F));
    out += char(0x80 | (cp & 0x3F));
  }
}
}  // namespace

void Tokenizer::error(const std::string& what, size_t at) const {
  throw VolumeFileError(path_ + ": XML: " + what + " at byte " + std::to_string(at));
}

std::string Tokenizer::decodeEntities(size_t a, size_t b) const {
  std::string out;
  out.reserve(b - a);
  for (size_t i = a; i < b; ++i) {
    if (s_[i] != '&') {
      out += s_[i];
      continue;
    }
    size_t semi = s_.find(';', i);
    if (semi == std::string::npos || semi >= b || semi - i > 12) error("bad entity reference", i);
    std::string ent = s_.substr(i + 1, semi - i - 1);
    if (ent == "lt") out += '<';
    else if (ent == "gt") out += '>';
    else if (ent == "amp") out += '&';
    else if (ent == "quot") out += '"';
    else if (ent == "apos") out += '\'';
    else if (ent.size() > 1 && ent[0] == '#') {
      const bool hex = ent[1] == 'x' || ent[1] == 'X';
      char* end = nullptr;
      unsigned long cp = std::strtoul(ent.c_str() + (hex ? 2 : 1), &end, hex ? 16 : 10);
      if (*end || cp == 0 || cp > 0x10FFFF) error("bad character reference '&" + ent + ";'", i);
      appendUtf8(out, cp);
    } else {
      error("unknown entity '&" + ent + ";'", i);
    }
    i = semi;
  }
  return out;
}

Token Tokenizer::next() {
  Token t;
  const size_t n = s_.size();
  while (true) {
    t.begin = pos_;
    if (pos_ >= n) {
      t.kind = Token::Eof;
      t.end = pos_;
      return t;
    }
    if (s_[pos_] != '<') {
      size_t lt = s_.find('<', pos_);
      t.kind = Token::Text;
      t.end = lt == std::string::npos ? n : lt;
      pos_ = t.end;
      return t;
    }
    // Markup that is not an element: skip (CDATA is text).
    auto skipPast = [&](const char* close, const char* what) {
      size_t e = s_.find(close, pos_);
      if (e == std::string::npos) error(std::string("unterminated ") + what, pos_);
      pos_ = e + std::char_traits<char>::length(close);
    };
    if (s_.compare(pos_, 4, "<!--") == 0) {
      skipPast("-->", "comment");
      continue;
    }
    if (s_.compare(pos_, 9, "<![CDATA[") == 0) {
      size_t e = s_.find("]]>", pos_);
      if (e == std::string::npos) error("unterminated CDATA section", pos_);
      t.kind = Token::Text;
      t.begin = pos_ + 9;
      t.end = e;
      pos_ = e + 3;
      return t;
    }
    if (s_.compare(pos_, 2, "<?") == 0) {
      skipPast("?>", "processing instruction");
      continue;
    }
    if (s_.compare(pos_, 2, "<!") == 0) {  // DOCTYPE (no internal subset support needed)
      skipPast(">", "declaration");
      continue;
    }
    break;
  }
  // An element tag.
  size_t i = pos_ + 1;
  const bool closing = i < n && s_[i] == '/';
  if (closing) ++i;
  size_t nameStart = i;
  while (i < n && nameChar(s_[i])) ++i;
  if (i == nameStart) error("expected a tag name", pos_);
  t.name = s_.substr(nameStart, i - nameStart);
  while (true) {
    while (i < n && space(s_[i])) ++i;
    if (i >= n) error("unterminated tag <" + t.name, t.begin);
    if (s_[i] == '>') {
      t.kind = closing ? Token::End : Token::Start;
      ++i;
      break;
    }
    if (s_[i] == '/' && !closing) {
      if (i + 1 >= n || s_[i + 1] != '>') error("expected '/>'", i);
      t.kind = Token::Empty;
      i += 2;
      break;
    }
    if (closing) error("unexpected characters in </" + t.name + ">", i);
    size_t a = i;
    while (i < n && nameChar(s_[i])) ++i;
    if (i == a) error("expected an attribute name in <" + t.name + ">", i);
    std::string key = s_.substr(a, i - a);
    while (i < n && space(s_[i])) ++i;
    if (i >= n || s_[i] != '=') error("expected '=' after attribute '" + key + "'", i);
    ++i;
    while (i < n && space(s_[i])) ++i;
    if (i >= n || (s_[i] != '"' && s_[i] != '\'')) error("expected a quoted value for '" + key + "'", i);
    const char q = s_[i++];
    size_t close = s_.find(q, i);
    if (close == std::string::npos) error("unterminated value of '" + key + "'", i);
    if (t.attrs.count(key)) error("attribute '" + key + "' given twice", a);
    t.attrs[key] = decodeEntities(i, close);
    i = close + 1;
  }
  t.end = i;
  pos_ = i;
  return t;
}

}  // namespace field::xml
