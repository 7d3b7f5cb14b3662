// Source files, locations and the SceneError type (see diagnostics.h).
#include "field/diagnostics.h"

#include <cstdio>
#include <sstream>

namespace field {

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
    std::string text = loc.file->lineText(loc.line);
    char num[32];
    std::snprintf(num, sizeof num, "%5d", loc.line);
    out << num << " | " << text << '\n';
    out << "      | ";
    if (loc.column > 0) {
      // keep tabs so the caret lines up with the source line
      for (int i = 0; i + 1 < loc.column; ++i)
        out << (static_cast<size_t>(i) < text.size() && text[i] == '\t' ? '\t' : ' ');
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
