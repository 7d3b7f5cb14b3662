#include "vdbtools/image_compare.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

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
  std::vector<double> pixel(n, 0.0);  // the largest RGBA difference of each pixel
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      double e = double(a.rgba[i * 4 + c]) - double(b.rgba[i * 4 + c]);
      if (!std::isfinite(e)) e = std::numeric_limits<double>::infinity();
      se += e * e;
      d.maxAbs = std::max(d.maxAbs, std::fabs(e));
      pixel[i] = std::max(pixel[i], std::fabs(e));
      if (diff) diff->rgba[i * 4 + c] = float(std::fabs(e) * diffScale);
    }
    double ea = double(a.rgba[i * 4 + 3]) - double(b.rgba[i * 4 + 3]);
    sea += ea * ea;
    pixel[i] = std::max(pixel[i], std::isfinite(ea) ? std::fabs(ea) : std::numeric_limits<double>::infinity());
    if (diff) diff->rgba[i * 4 + 3] = 1.f;
  }
  if (n) {
    const size_t k = std::min(n - 1, size_t(std::ceil(0.99 * double(n))) - 1);
    std::nth_element(pixel.begin(), pixel.begin() + std::ptrdiff_t(k), pixel.end());
    d.p99 = pixel[k];
  }
  d.rmse = n ? std::sqrt(se / (3.0 * n)) : 0;
  d.alphaRmse = n ? std::sqrt(sea / n) : 0;
  d.psnr = d.rmse > 0 ? 20.0 * std::log10(1.0 / d.rmse) : std::numeric_limits<double>::infinity();
  return d;
}

}  // namespace vdbtools
