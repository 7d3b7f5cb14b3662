// Frame ranges and the file names of a sequence (frames.h).
#include "cli/frames.h"

#include <cctype>
#include <stdexcept>

namespace cli {

namespace {

// A frame number: digits only, 0 ... kMaxFrameNumber; false otherwise.
bool parseFrameNumber(const std::string& s, long& out) {
  if (s.empty() || s.size() > 9) return false;
  long v = 0;
  for (char c : s) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
    v = v * 10 + (c - '0');
  }
  out = v;
  return v <= kMaxFrameNumber;
}

std::string padded(long frame, size_t width) {
  std::string digits = std::to_string(frame);
  if (digits.size() < width) digits.insert(0, width - digits.size(), '0');
  return digits;
}

size_t fileNameStart(const std::string& path) {
  size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? 0 : slash + 1;
}

}  // namespace

std::vector<long> FrameRange::frames() const {
  std::vector<long> out;
  for (long f = first; f <= last; f += step) out.push_back(f);
  return out;
}

FrameRange parseFrameRange(const std::string& option, const std::string& text) {
  auto bad = [&](const std::string& why) {
    return std::runtime_error(option + " '" + text + "': " + why);
  };
  const char* expected =
      "expected A-B, A-B:STEP or N (whole frame numbers from 0 to 999999999, e.g. 1-48)";
  FrameRange r;
  std::string range = text, stepText;
  if (size_t colon = text.find(':'); colon != std::string::npos) {
    range = text.substr(0, colon);
    stepText = text.substr(colon + 1);
  }
  size_t dash = range.find('-');
  std::string a = range.substr(0, dash), b = dash == std::string::npos ? a : range.substr(dash + 1);
  if (!parseFrameNumber(a, r.first) || !parseFrameNumber(b, r.last)) throw bad(expected);
  if (dash == std::string::npos && text.find(':') != std::string::npos)
    throw bad("a step needs a range A-B:STEP");
  if (!stepText.empty() || text.find(':') != std::string::npos) {
    if (!parseFrameNumber(stepText, r.step) || r.step < 1)
      throw bad("the step must be a whole number >= 1");
  }
  if (r.last < r.first)
    throw bad("the last frame (" + std::to_string(r.last) + ") is before the first (" +
              std::to_string(r.first) + ")");
  const long count = (r.last - r.first) / r.step + 1;
  if (count > kMaxFrames)
    throw bad(std::to_string(count) + " frames, more than the " + std::to_string(kMaxFrames) +
              " one run takes (split the range)");
  return r;
}

bool hasFramePattern(const std::string& path) {
  return path.find('#', fileNameStart(path)) != std::string::npos;
}

std::string framePath(const std::string& pattern, long frame) {
  const size_t name = fileNameStart(pattern);
  const size_t lastHash = pattern.find_last_of('#');
  if (lastHash != std::string::npos && lastHash >= name) {
    size_t runStart = lastHash;
    while (runStart > name && pattern[runStart - 1] == '#') --runStart;
    return pattern.substr(0, runStart) + padded(frame, lastHash - runStart + 1) +
           pattern.substr(lastHash + 1);
  }
  size_t dot = pattern.find_last_of('.');
  if (dot == std::string::npos || dot <= name) dot = pattern.size();  // ".hidden", "out": no extension
  return pattern.substr(0, dot) + "_" + padded(frame, 4) + pattern.substr(dot);
}

field::ParamOverrides framedFieldOverrides(const field::ParamOverrides& ov, long frame) {
  field::ParamOverrides o = ov;
  for (auto& [key, value] : o)
    if (key.rfind(field::kFieldOverridePrefix, 0) == 0 && hasFramePattern(value))
      value = framePath(value, frame);
  return o;
}

}  // namespace cli
