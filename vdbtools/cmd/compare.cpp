// vdbtools compare A B: RMSE / PSNR / max error / p99 pixel error of two images (libvdbtools'
// image_compare.h), an optional difference image, exit 3 over --tolerance.
#include "command.h"

#include "fileio/image.h"
#include "fileio/output_path.h"
#include "vdbtools/image_compare.h"

#include <cstdio>
#include <memory>

namespace vdbtools::cmd {

Command addCompare(CLI::App& app) {
  struct Args {
    std::string a, b, diffOut;
    double tolerance = -1, diffScale = 10;
  };
  auto a = std::make_shared<Args>();
  auto* compare = app.add_subcommand(
      "compare", "RMSE, PSNR and max error between two images (RGB of the premultiplied "
                 "images, i.e. over black; alpha separately), and p99: the 99th percentile "
                 "over pixels of a pixel's largest RGBA difference. Exit 3 when over --tolerance");
  compare->add_option("a", a->a, "First image (.exr or .png)")->required();
  compare->add_option("b", a->b, "Second image (.exr or .png)")->required();
  compare->add_option("--diff", a->diffOut, "Write |a - b| (times --diff-scale) to this image");
  compare->add_option("--diff-scale", a->diffScale, "Scale of the difference image")->capture_default_str();
  compare->add_option("--tolerance", a->tolerance, "Fail (exit 3) when the RGB RMSE exceeds this");
  return {compare, [a] {
            if (!a->diffOut.empty()) {
              fileio::checkImageOutputPath(a->diffOut);
              fileio::checkNotAnInput(a->diffOut, {a->a, a->b});
            }
            fileio::Image ia = fileio::readImage(a->a), ib = fileio::readImage(a->b), d;
            vdbtools::ImageDiff r =
                vdbtools::compareImages(ia, ib, a->diffOut.empty() ? nullptr : &d, a->diffScale);
            std::printf("rmse %.6g  psnr %.3f dB  max %.6g  alpha-rmse %.6g  (%dx%d)  p99 %.6g\n",
                        r.rmse, r.psnr, r.maxAbs, r.alphaRmse, r.width, r.height, r.p99);
            if (!a->diffOut.empty()) fileio::writeImage(d, a->diffOut);
            if (a->tolerance >= 0 && r.rmse > a->tolerance) {
              std::fprintf(stderr, "vdbtools: rmse %.6g exceeds the tolerance %.6g\n", r.rmse,
                           a->tolerance);
              return 3;
            }
            return 0;
          }};
}

}  // namespace vdbtools::cmd
