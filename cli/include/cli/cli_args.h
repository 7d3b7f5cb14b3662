// The tools' shared command-line helpers (render, voxelize, vdbtools): parsing the
// option values they have in common (image sizes WxH, vectors x,y,z, bounds
// x0,y0,z0,x1,y1,z1, byte sizes such as 4G, numbers and lists of numbers) and printing
// errors the one way every tool does. Parse errors are std::runtime_error with the
// message the tool prints after "TOOL: error: ".
#pragma once
#include <array>
#include <cstdint>
#include <exception>
#include <string>
#include <vector>

namespace cli {

// The items of a comma-separated list, split as std::getline splits: "a,,b" has an
// empty item, a trailing comma adds none, "" has no items.
std::vector<std::string> splitList(const std::string& text);

// A finite number, the whole text (surrounding blanks allowed); false otherwise.
bool tryParseNumber(const std::string& text, double& value);
// A finite number, or the error "WHAT: 'TEXT' is not a number".
double parseNumber(const std::string& text, const std::string& what);

// "x,y,z": three finite numbers; false otherwise.
bool tryParseVec3(const std::string& text, std::array<double, 3>& v);
// "x,y,z", or the error "OPTION: expected x,y,z".
std::array<double, 3> parseVec3(const std::string& option, const std::string& text);

// "x0,y0,z0,x1,y1,z1" (six numbers, not checked further: the caller judges the box),
// or the error "OPTION expects six comma-separated numbers x0,y0,z0,x1,y1,z1, got
// 'TEXT'".
void parseBounds(const std::string& option, const std::string& text, double lo[3],
                 double hi[3]);

struct Size {
  int width = 0, height = 0;
};
// "WxH" with 1 <= W, H <= maxSide (each tool has its own limit), or the error
// "OPTION 'TEXT': expected WxH with 1 <= W, H <= MAXSIDE".
Size parseSize(const std::string& option, const std::string& text, int maxSide);

// "4G", "512M", "1000000" (units B, K/k/KiB, M/MiB, G/GiB, T/TiB, powers of 1024) in
// bytes, or the error "OPTION expects a size such as 4G, 512M or a byte count, got
// 'TEXT'".
uint64_t parseBytes(const std::string& option, const std::string& text);

// Positive numbers separated by commas, or the errors "OPTION 'TEXT': expected positive
// numbers separated by commas" and "OPTION: give at least one value".
std::vector<double> parsePositiveList(const std::string& option, const std::string& text);

// Prints an error on stderr the one way every tool does and returns 1 (the exit status
// of a failed run): a scene error with a location as field::SceneError::what() gives it
// (file:line:column: error: ..., the line and a caret); anything else, a scene error
// without a location included, as "TOOL: error: MESSAGE".
int printError(const std::string& tool, const std::exception& e);
int printError(const std::string& tool, const std::string& message);

}  // namespace cli
