#include "vdbtools/image_compare.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace vdbtools {

ImageDiff compareImages(const fileio::Image& a, const fileio::Image& b,
                        fileio::Image* diff, double diffScale) {
  if (a.width != b.width || a.height != b.height)
    throw std::runtime_error("image sizes differ: " + std::to_string(a.width) + "x" +
                             std::to_string(a.height) + " vs " + std::to_string(b.width) +
                             "x" + std::to_string(b.height));
  ImageDiff d;
  d.width = a.width;
  d.height = a.height;
  if (diff) *diff = fileio::Image(a.width, a.height);
  double se = 0, sea = 0;
  const size_t n = size_t(a.width) * a.height;
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      double e = double(a.rgba[i * 4 + c]) - double(b.rgba[i * 4 + c]);
      if (!std::isfinite(e)) e = std::numeric_limits<double>::infinity();
      se += e * e;
      d.maxAbs = std::max(d.maxAbs, std::fabs(e));
      if (diff) diff->rgba[i * 4 + c] = float(std::fabs(e) * diffScale);
    }
    double ea = double(a.rgba[i * 4 + 3]) - double(b.rgba[i * 4 + 3]);
    sea += ea * ea;
    if (diff) diff->rgba[i * 4 + 3] = 1.f;
  }
  d.rmse = n ? std::sqrt(se / (3.0 * n)) : 0;
  d.alphaRmse = n ? std::sqrt(sea / n) : 0;
  d.psnr = d.rmse > 0 ? 20.0 * std::log10(1.0 / d.rmse) : std::numeric_limits<double>::infinity();
  return d;
}

}  // namespace vdbtools
