// render: direct (live fields) and indirect (voxelised grids) volume rendering.
// This CLI is a thin layer over librender (issue 4). Until that lands it parses the
// command line, validates the scene and says plainly that rendering is not available.
#include "field/scene.h"

#include <CLI/CLI.hpp>

#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{
      "render: ray-march a .cvg scene directly from its live fields, or indirectly from\n"
      "the grids voxelize wrote (--volume), or any third-party .vdb file.\n\n"
      "STATUS: the integrator is not implemented yet in this version; this command\n"
      "checks the scene and exits with status 2."};
  std::string input, output;
  std::vector<std::string> sets;
  app.add_option("input", input, "Scene (.cvg) or grid file (.vdb)")->required();
  app.add_option("-o,--output", output, "Output image (.exr or .png)");
  app.add_option("--set", sets, "Override a scene param: name=value (repeatable)");
  CLI11_PARSE(app, argc, argv);
  try {
    field::ParamOverrides ov;
    for (const auto& s : sets) field::parseOverride(s, ov);
    if (input.size() > 4 && input.substr(input.size() - 4) == ".cvg") {
      field::Scene scene = field::loadScene(input, ov);
      (void)scene;
    }
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
  std::cerr << "render: error: rendering is not implemented in fieldvol " FIELDVOL_VERSION
               " (scene parsed fine; no image written)\n";
  return 2;
}
