// Image comparison statistics (vdbtools compare, tests, benchmarks).
#pragma once
#include "fileio/image.h"

#include <string>

namespace vdbtools {

struct ImageDiff {
  double rmse = 0;       // over the RGB channels of the premultiplied images
  double psnr = 0;       // 20 log10(1 / rmse), infinite when identical
  double maxAbs = 0;     // largest channel difference (RGB)
  double alphaRmse = 0;  // over alpha
  // The 99th percentile over pixels of a pixel's error: its largest difference in any of
  // the four premultiplied RGBA channels (what render --tolerance bounds per pixel).
  double p99 = 0;
  int width = 0, height = 0;
};

// Throws std::runtime_error when the sizes differ. `diff` (optional) receives
// |a - b| per RGB channel, scaled by `diffScale`, alpha 1.
ImageDiff compareImages(const fileio::Image& a, const fileio::Image& b,
                        fileio::Image* diff = nullptr, double diffScale = 1.0);

}  // namespace vdbtools
