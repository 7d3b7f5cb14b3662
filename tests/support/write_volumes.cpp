// fieldvol_write_volumes DIR: writes the marker volume (support/marker_volume.h) in every
// format and geometry into DIR and prints one line per file, "LABEL PATH", for the
// CLI checks (tests/cli/import.sh). A test tool, not installed.
#include "support/marker_volume.h"

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fieldvol_write_volumes DIR\n");
    return 2;
  }
  try {
    for (const auto& [label, path] : testsupport::writeAllMarkerVolumes(argv[1]))
      std::printf("%s %s\n", label.c_str(), path.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fieldvol_write_volumes: %s\n", e.what());
    return 1;
  }
  return 0;
}
