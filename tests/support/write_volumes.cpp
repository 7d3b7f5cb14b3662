// fieldvol_write_volumes DIR: writes the marker volume (support/marker_volume.h) in every
// format and geometry into DIR and prints one line per file, "LABEL PATH", for the
// CLI checks (tests/cli/import.sh); DIR/bounds.txt has one line per geometry, "GEO x0
// y0 z0 x1 y1 z1", the analytic world box of the samples widened by half a voxel (what
// `vdbtools info` reports as world_bbox). A test tool, not installed.
#include "support/marker_volume.h"

#include <cstdio>
#include <exception>
#include <fstream>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fieldvol_write_volumes DIR\n");
    return 2;
  }
  try {
    for (const auto& [label, path] : testsupport::writeAllMarkerVolumes(argv[1]))
      std::printf("%s %s\n", label.c_str(), path.c_str());
    std::ofstream bounds(std::string(argv[1]) + "/bounds.txt");
    for (const std::string& name : testsupport::markerGeometries()) {
      const testsupport::MarkerGeometry g = testsupport::markerGeometry(name);
      double lo[3], hi[3];
      g.worldBox(0.5, lo, hi);
      char line[256];
      std::snprintf(line, sizeof line, "%s %.9g %.9g %.9g %.9g %.9g %.9g\n", name.c_str(), lo[0], lo[1], lo[2],
                    hi[0], hi[1], hi[2]);
      bounds << line;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fieldvol_write_volumes: %s\n", e.what());
    return 1;
  }
  return 0;
}
