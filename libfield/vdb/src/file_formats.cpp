#include "field/file_formats.h"

#include "field/image_volume.h"
#include "field/vdb_dataset.h"
#include "fileio/image.h"

#include <mutex>

namespace field {

void registerFileFormats() {
  static std::once_flag once;
  std::call_once(once, [] {
    registerVdbDatasetLoader();
    setImageReader([](const std::string& path) {
      fileio::Image im = fileio::readImage(path);  // linear, premultiplied
      RgbaImage out;
      out.width = im.width;
      out.height = im.height;
      out.rgba.assign(im.rgba.begin(), im.rgba.end());
      for (size_t i = 0; i + 3 < out.rgba.size(); i += 4) {
        float a = out.rgba[i + 3];
        for (int c = 0; c < 3; ++c) out.rgba[i + c] = a > 0 ? out.rgba[i + c] / a : 0.f;
      }
      return out;
    });
  });
}

}  // namespace field
