// bindImages (bindings.h): fieldvol.read_image and fieldvol.write_image through fileio
// (the codecs the CLIs use: EXR float RGBA, 8-bit sRGB PNG), and the arrays of
// images.h.
#include "images.h"

#include "args.h"
#include "bindings.h"
#include "errors.h"

#include <memory>

namespace py = pybind11;

namespace fieldvol_py {

py::array_t<float> rgbaArray(fileio::Image&& image) {
  auto owner = std::make_unique<fileio::Image>(std::move(image));
  const fileio::Image& im = *owner;
  float* data = const_cast<float*>(im.rgba.data());
  const py::ssize_t h = im.height, w = im.width;
  py::capsule free(owner.get(), [](void* p) { delete static_cast<fileio::Image*>(p); });
  owner.release();
  return py::array_t<float>({h, w, py::ssize_t(4)}, data, free);
}

py::array_t<float> depthArray(fileio::Image& image) {
  py::array_t<float> d({py::ssize_t(image.height), py::ssize_t(image.width)});
  std::copy(image.depth.begin(), image.depth.end(), d.mutable_data());
  return d;
}

void bindImages(py::module_& m) {
  m.def(
      "read_image",
      [](const py::object& path) {
        const std::string p = pathArg(path, "path");
        fileio::Image im;
        {
          py::gil_scoped_release nogil;
          im = fileio::readImage(p);
        }
        return rgbaArray(std::move(im));
      },
      py::arg("path"),
      "Read a .exr or .png (as the CLIs write them) into an (H, W, 4) float32 array of "
      "premultiplied RGBA.");
  m.def(
      "write_image",
      [](const py::array_t<float, py::array::c_style | py::array::forcecast>& rgba,
         const py::object& path) {
        const std::string p = pathArg(path, "path");
        if (rgba.ndim() != 3 || rgba.shape(2) != 4 || rgba.shape(0) < 1 || rgba.shape(1) < 1)
          throw ArgumentError("rgba must be an (H, W, 4) array");
        fileio::Image im(int(rgba.shape(1)), int(rgba.shape(0)));
        std::copy(rgba.data(), rgba.data() + im.rgba.size(), im.rgba.begin());
        py::gil_scoped_release nogil;
        fileio::checkImageOutputPath(p);
        fileio::writeImage(im, p);
      },
      py::arg("rgba"), py::arg("path"),
      "Write an (H, W, 4) array of premultiplied RGBA to .exr (float) or .png (8-bit "
      "sRGB), atomically, as `render -o` does.");
}

}  // namespace fieldvol_py
