// vdbtools: inspect and compare. A thin CLI over libvdbtools.
//   vdbtools info F.vdb [--json]
//   vdbtools compare A.exr|png B.exr|png [--diff D.png] [--tolerance RMSE]
#include "render/image.h"
#include "vdbtools/image_compare.h"
#include "vdbtools/info.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{
      "vdbtools: inspect and compare volumes and images.\n"
      "Not yet implemented: diff (grid against grid), import (raw/NRRD), convert, bench."};
  app.require_subcommand(1);

  auto* info = app.add_subcommand(
      "info", "Every grid of a .vdb: type, class, voxel size (non-cubic noted), active voxels "
              "and tiles, value range, memory, metadata");
  std::string infoFile;
  bool json = false;
  info->add_option("file", infoFile, "The .vdb file")->required();
  info->add_flag("--json", json, "Machine-readable output");

  auto* compare = app.add_subcommand(
      "compare", "RMSE, PSNR and max error between two images (RGB of the premultiplied "
                 "images, i.e. over black; alpha separately). Exit 3 when over --tolerance");
  std::string a, b, diffOut;
  double tolerance = -1, diffScale = 10;
  compare->add_option("a", a, "First image (.exr or .png)")->required();
  compare->add_option("b", b, "Second image (.exr or .png)")->required();
  compare->add_option("--diff", diffOut, "Write |a - b| (times --diff-scale) to this image");
  compare->add_option("--diff-scale", diffScale, "Scale of the difference image")->capture_default_str();
  compare->add_option("--tolerance", tolerance, "Fail (exit 3) when the RGB RMSE exceeds this");

  for (const char* name : {"diff", "import", "convert", "bench"})
    app.add_subcommand(name, std::string("(not implemented yet) ") + name);

  CLI11_PARSE(app, argc, argv);
  try {
    if (*info) {
      std::cout << vdbtools::describeVdb(infoFile, json);
      return 0;
    }
    if (*compare) {
      render::Image ia = render::readImage(a), ib = render::readImage(b), d;
      vdbtools::ImageDiff r = vdbtools::compareImages(ia, ib, diffOut.empty() ? nullptr : &d, diffScale);
      std::printf("rmse %.6g  psnr %.3f dB  max %.6g  alpha-rmse %.6g  (%dx%d)\n", r.rmse,
                  r.psnr, r.maxAbs, r.alphaRmse, r.width, r.height);
      if (!diffOut.empty()) render::writeImage(d, diffOut);
      if (tolerance >= 0 && r.rmse > tolerance) {
        std::fprintf(stderr, "vdbtools: rmse %.6g exceeds the tolerance %.6g\n", r.rmse, tolerance);
        return 3;
      }
      return 0;
    }
    std::cerr << "vdbtools: error: '" << app.get_subcommands().front()->get_name()
              << "' is not implemented in fieldvol " FIELDVOL_VERSION "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "vdbtools: error: " << e.what() << "\n";
    return 1;
  }
}
