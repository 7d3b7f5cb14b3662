// The tools' shared command-line helpers (cli_args.h).
#include "cli/cli_args.h"

#include "field/diagnostics.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <stdexcept>

namespace cli {

namespace {

// A number (strtod: decimal, exponent, also inf/nan), the whole text but for blanks.
bool parseAnyNumber(const std::string& text, double& value) {
  const char* s = text.c_str();
  char* end = nullptr;
  double v = std::strtod(s, &end);
  if (end == s) return false;
  while (*end == ' ' || *end == '\t') ++end;
  if (*end != '\0') return false;
  value = v;
  return true;
}

// Exactly n comma-separated numbers.
bool parseNumbers(const std::string& text, size_t n, std::vector<double>& out) {
  out.clear();
  for (const std::string& item : splitList(text)) {
    double v = 0;
    if (!parseAnyNumber(item, v)) return false;
    out.push_back(v);
  }
  return out.size() == n;
}

}  // namespace

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) items.push_back(item);
  return items;
}

bool tryParseNumber(const std::string& text, double& value) {
  double v = 0;
  if (!parseAnyNumber(text, v) || !std::isfinite(v)) return false;
  value = v;
  return true;
}

double parseNumber(const std::string& text, const std::string& what) {
  double v = 0;
  if (!tryParseNumber(text, v)) throw std::runtime_error(what + ": '" + text + "' is not a number");
  return v;
}

bool tryParseVec3(const std::string& text, std::array<double, 3>& v) {
  std::vector<double> n;
  if (!parseNumbers(text, 3, n)) return false;
  for (double d : n)
    if (!std::isfinite(d)) return false;
  v = {n[0], n[1], n[2]};
  return true;
}

std::array<double, 3> parseVec3(const std::string& option, const std::string& text) {
  std::array<double, 3> v;
  if (!tryParseVec3(text, v)) throw std::runtime_error(option + ": expected x,y,z");
  return v;
}

void parseBounds(const std::string& option, const std::string& text, double lo[3],
                 double hi[3]) {
  std::vector<double> v;
  if (!parseNumbers(text, 6, v))
    throw std::runtime_error(option + " expects six comma-separated numbers x0,y0,z0,x1,y1,z1, got '" +
                             text + "'");
  for (int i = 0; i < 3; ++i) lo[i] = v[i], hi[i] = v[i + 3];
}

Size parseSize(const std::string& option, const std::string& text, int maxSide) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || x != 'x' || w <= 0 ||
      h <= 0 || w > maxSide || h > maxSide)
    throw std::runtime_error(option + " '" + text + "': expected WxH with 1 <= W, H <= " +
                             std::to_string(maxSide));
  return {w, h};
}

uint64_t parseBytes(const std::string& option, const std::string& text) {
  const std::string error = option + " expects a size such as 4G, 512M or a byte count, got '" + text + "'";
  char* end = nullptr;
  double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || !(v > 0)) throw std::runtime_error(error);
  std::string unit(end);
  double mul = 1;
  if (unit == "" || unit == "B") mul = 1;
  else if (unit == "K" || unit == "KiB" || unit == "k") mul = 1024.0;
  else if (unit == "M" || unit == "MiB") mul = 1024.0 * 1024;
  else if (unit == "G" || unit == "GiB") mul = 1024.0 * 1024 * 1024;
  else if (unit == "T" || unit == "TiB") mul = 1024.0 * 1024 * 1024 * 1024;
  else throw std::runtime_error(error);
  uint64_t bytes = uint64_t(v * mul);
  if (!bytes) throw std::runtime_error(error);
  return bytes;
}

std::vector<double> parsePositiveList(const std::string& option, const std::string& text) {
  std::vector<double> v;
  for (const std::string& item : splitList(text)) {
    size_t used = 0;
    double d = 0;
    try {
      d = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || !(d > 0))
      throw std::runtime_error(option + " '" + text + "': expected positive numbers separated by commas");
    v.push_back(d);
  }
  if (v.empty()) throw std::runtime_error(option + ": give at least one value");
  return v;
}

int printError(const std::string& tool, const std::exception& e) {
  if (const auto* se = dynamic_cast<const field::SceneError*>(&e)) {
    if (se->location().file) {
      std::string w = se->what();
      std::cerr << w;
      if (w.empty() || w.back() != '\n') std::cerr << "\n";
      return 1;
    }
    return printError(tool, se->message());
  }
  return printError(tool, std::string(e.what()));
}

int printError(const std::string& tool, const std::string& message) {
  std::cerr << tool << ": error: " << message << "\n";
  return 1;
}

}  // namespace cli
