// A minimal XML tokenizer, enough for VTK's XML files (private to libfield): start
// tags with their attributes (the five predefined entities and numeric character
// references decoded), end tags, empty-element tags and the text between them, as byte
// ranges of the input. Declarations, processing instructions, comments and DOCTYPEs are
// skipped; CDATA sections are text. No namespaces, no DTD entities. The caller may stop
// at any tag (VTK's raw AppendedData is not XML) and read on from `end`.
#pragma once
#include <cstddef>
#include <map>
#include <string>

namespace field::xml {

struct Token {
  enum Kind { Start, End, Empty, Text, Eof } kind = Eof;
  std::string name;                           // tags
  std::map<std::string, std::string> attrs;   // Start / Empty
  size_t begin = 0, end = 0;                  // the token's bytes: [begin, end)
  const std::string* attr(const std::string& key) const {
    auto it = attrs.find(key);
    return it == attrs.end() ? nullptr : &it->second;
  }
};

class Tokenizer {
 public:
  // `path` names the file in errors ("f.vti: XML: unterminated tag at byte 120").
  Tokenizer(const std::string& text, std::string path) : s_(text), path_(std::move(path)) {}
  // The next token; Eof at the end. Throws VolumeFileError on malformed markup.
  Token next();
  size_t position() const { return pos_; }

 private:
  [[noreturn]] void error(const std::string& what, size_t at) const;
  std::string decodeEntities(size_t a, size_t b) const;
  const std::string& s_;
  std::string path_;
  size_t pos_ = 0;
};

}  // namespace field::xml
