// The checks on output and input paths (output_path.h).
#include "fileio/output_path.h"

#include <filesystem>
#include <stdexcept>

namespace fileio {

namespace fs = std::filesystem;

namespace {

// What an existing path that is not a regular file is; nullptr for a regular file or a
// path that does not exist.
const char* nonRegularKind(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st) || fs::is_regular_file(st)) return nullptr;
  return fs::is_directory(st)        ? "a directory"
         : fs::is_fifo(st)           ? "a FIFO"
         : fs::is_character_file(st) ? "a character device"
         : fs::is_block_file(st)     ? "a block device"
         : fs::is_socket(st)         ? "a socket"
                                     : "not a regular file";
}

}  // namespace

void checkReplaceable(const std::string& path) {
  if (const char* what = nonRegularKind(path))
    throw std::runtime_error("output '" + path + "': it exists and is " + what +
                             "; refusing to replace it");
}

void checkInputFile(const std::string& path) {
  if (const char* what = nonRegularKind(path))
    throw std::runtime_error("input '" + path + "': it is " + what + "; expected a regular file");
}

void checkNotAnInput(const std::string& path, const std::vector<std::string>& inputs) {
  for (const std::string& in : inputs) {
    if (in.empty()) continue;
    std::error_code ec;
    if (fs::equivalent(path, in, ec) && !ec)
      throw std::runtime_error("output '" + path + "' is the input '" + in +
                               "': refusing to overwrite it");
  }
}

}  // namespace fileio
