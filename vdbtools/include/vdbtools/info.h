// `vdbtools info`: what a .vdb file holds, as text or JSON.
#pragma once
#include <string>

namespace vdbtools {

// Throws std::runtime_error naming the file when it cannot be read.
std::string describeVdb(const std::string& path, bool json);

}  // namespace vdbtools
