// fileio::Image <-> NumPy: an image as an (H, W, 4) float32 array of premultiplied RGBA,
// rows from the top, that owns the image's pixels (no copy).
#pragma once
#include "fileio/image.h"

#include <pybind11/numpy.h>

namespace fieldvol_py {

pybind11::array_t<float> rgbaArray(fileio::Image&& image);
// The image's depth channel as an (H, W) float32 array (inf where no matter).
pybind11::array_t<float> depthArray(fileio::Image& image);

}  // namespace fieldvol_py
