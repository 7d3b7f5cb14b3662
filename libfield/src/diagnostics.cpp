// Source files, locations and the SceneError type (see diagnostics.h).
#include "field/diagnostics.h"

#include <cstdio>
#include <sstream>

namespace field {

namespace {
constexpr size_t kExcerptWidth = 160;  // columns of a source line shown under a message
}  // namespace

SourceFile::SourceFile(std::string p, std::string t) : path(std::move(p)), text(std::move(t)) {
  lineStarts.push_back(0);
  for (size_t i = 0; i < text.size(); ++i)
    if (text[i] == '\n') lineStarts.push_back(i + 1);
}

std::string SourceFile::lineText(int line) const {
  if (line < 1 || static_cast<size_t>(line) > lineStarts.size()) return {};
  size_t begin = lineStarts[line - 1];
  size_t end = text.find('\n', begin);
  if (end == std::string::npos) end = text.size();
  if (end > begin && text[end - 1] == '\r') --end;
  return text.substr(begin, end - begin);
}

std::string formatDiagnostic(const SourceLoc& loc, const std::string& message) {
  if (!loc.file) return "error: " + message;
  std::ostringstream out;
  out << loc.file->path;
  if (loc.line > 0) {
    out << ':' << loc.line;
    if (loc.column > 0) out << ':' << loc.column;
  }
  out << ": error: " << message << '\n';
  if (loc.line > 0) {
    // A window of the line around the column: a generated scene can be one line of
    // megabytes. Tabs are kept so the caret lines up.
    std::string text = loc.file->lineText(loc.line);
    size_t col = loc.column > 0 ? size_t(loc.column - 1) : 0;
    size_t from = 0;
    std::string prefix, suffix;
    if (text.size() > kExcerptWidth) {
      from = col > kExcerptWidth / 2 ? col - kExcerptWidth / 2 : 0;
      if (from + kExcerptWidth > text.size()) from = text.size() > kExcerptWidth ? text.size() - kExcerptWidth : 0;
      if (from > 0) prefix = "...";
      if (from + kExcerptWidth < text.size()) suffix = "...";
      text = text.substr(from, kExcerptWidth);
    }
    char num[32];
    std::snprintf(num, sizeof num, "%5d", loc.line);
    out << num << " | " << prefix << text << suffix << '\n';
    out << "      | " << std::string(prefix.size(), ' ');
    if (loc.column > 0) {
      for (size_t i = from; i < col; ++i)
        out << (i - from < text.size() && text[i - from] == '\t' ? '\t' : ' ');
      out << '^';
    }
    out << '\n';
  }
  return out.str();
}

SceneError::SceneError(const SourceLoc& loc, const std::string& message)
    : std::runtime_error(formatDiagnostic(loc, message)), loc_(loc), message_(message) {}

SceneError::SceneError(const std::string& message)
    : std::runtime_error(formatDiagnostic(SourceLoc{}, message)), message_(message) {}

}  // namespace field
