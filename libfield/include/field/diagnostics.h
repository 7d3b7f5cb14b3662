// Source locations and the error type every scene diagnostic uses.
//
// A SceneError's what() is the full, user-ready message:
//   scenes/a.cvg:12:7: error: unknown name 'F3'
//      12 | field G = F3 + 1
//         |           ^
#pragma once
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace field {

struct SourceFile {
  std::string path;     // as given (used in messages)
  std::string text;
  std::vector<size_t> lineStarts;  // byte offset of each line
  explicit SourceFile(std::string p, std::string t);
  std::string lineText(int line) const;  // 1-based, without the newline
};

struct SourceLoc {
  std::shared_ptr<const SourceFile> file;  // null: no location (e.g. command line)
  int line = 0;    // 1-based
  int column = 0;  // 1-based, in bytes
};

class SceneError : public std::runtime_error {
 public:
  SceneError(const SourceLoc& loc, const std::string& message);
  explicit SceneError(const std::string& message);  // no location
  const SourceLoc& location() const { return loc_; }
  const std::string& message() const { return message_; }  // without location/caret

 private:
  SourceLoc loc_;
  std::string message_;
};

// "path:line:col: error: msg" plus the source line (160 columns of it around the column
// when it is longer) and a caret under the column.
std::string formatDiagnostic(const SourceLoc& loc, const std::string& message);

}  // namespace field
