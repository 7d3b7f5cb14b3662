// vdbtools::compareImages (image_compare.h): RMSE over RGB, alpha apart, and the 99th
// percentile of a pixel's largest RGBA difference (what the tolerance tests bound).
#include "vdbtools/image_compare.h"

#include <gtest/gtest.h>

#include <cmath>

TEST(ImageCompare, P99IsThePercentileOfEachPixelsLargestChannelDifference) {
  fileio::Image a(10, 10), b(10, 10);
  // 100 pixels: one off by 0.5 in alpha only, two by 0.2 in green, the rest equal.
  b.rgba[4 * 7 + 3] = 0.5f;
  b.rgba[4 * 30 + 1] = 0.2f;
  b.rgba[4 * 61 + 1] = 0.2f;
  const vdbtools::ImageDiff d = vdbtools::compareImages(a, b);
  EXPECT_NEAR(d.p99, 0.2, 1e-7) << "the 99th of 100 sorted pixel errors";
  EXPECT_NEAR(d.maxAbs, 0.2, 1e-7) << "max is over RGB";
  EXPECT_NEAR(d.alphaRmse, 0.05, 1e-7);
  EXPECT_NEAR(d.rmse, std::sqrt(2 * 0.04 / 300.0), 1e-7);
  // One pixel in 100 off: p99 still sees the second largest, i.e. 0.
  fileio::Image c(10, 10);
  c.rgba[4 * 5 + 0] = 1.f;
  EXPECT_EQ(vdbtools::compareImages(a, c).p99, 0.0);
}
