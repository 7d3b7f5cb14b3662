// A float RGBA image (premultiplied alpha) with an optional depth channel, and its
// writers: EXR (float RGBA [+ Z]) and PNG (8-bit sRGB, straight alpha). Both write to a
// temporary file and rename it, so a failure never leaves a partial image.
#pragma once
#include "fileio/page_buffer.h"

#include <string>
#include <vector>

namespace fileio {

struct Image {
  int width = 0, height = 0;
  // premultiplied, row-major from the top (huge pages: page faults are the cost of a
  // large image before rendering starts)
  std::vector<float, PageAllocator<float>> rgba;
  std::vector<float> depth;  // distance along the ray to the first sample with alpha
                             // > 0.5 (inf where none); empty when not requested
  Image() = default;
  Image(int w, int h) : width(w), height(h), rgba(size_t(w) * h * 4, 0.f) {}
  float* px(int x, int y) { return &rgba[(size_t(y) * width + x) * 4]; }
  const float* px(int x, int y) const { return &rgba[(size_t(y) * width + x) * 4]; }
};

// Throws std::runtime_error naming the file on failure. The format follows the
// extension (.exr or .png); anything else is an error.
void writeImage(const Image& img, const std::string& path);
// The checks writeImage's path must pass, to run before any rendering: a .exr or .png
// name in a writable directory, not an existing FIFO, device or other non-regular file
// (output_path.h). Throws std::runtime_error naming the path.
void checkImageOutputPath(const std::string& path);
// Reads .exr or .png into premultiplied float RGBA (for comparisons and tests).
Image readImage(const std::string& path);

}  // namespace fileio
