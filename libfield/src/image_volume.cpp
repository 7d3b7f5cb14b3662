#include "field/image_volume.h"

#include "field/volume_file.h"

#include <mutex>

namespace field {

namespace {
std::mutex& readerMutex() {
  static std::mutex m;
  return m;
}
ImageReader& reader() {
  static ImageReader r;
  return r;
}
}  // namespace

void setImageReader(ImageReader r) {
  std::lock_guard<std::mutex> lock(readerMutex());
  reader() = std::move(r);
}

RgbaImage readImageFile(const std::string& path) {
  ImageReader r;
  {
    std::lock_guard<std::mutex> lock(readerMutex());
    r = reader();
  }
  if (!r) throw VolumeFileError(path + ": no image reader registered (a tool without PNG/EXR support)");
  RgbaImage img;
  try {
    img = r(path);
  } catch (const VolumeFileError&) {
    throw;
  } catch (const std::exception& e) {
    std::string m = e.what();
    throw VolumeFileError(m.find(path) == std::string::npos ? path + ": " + m : m);
  }
  if (img.width <= 0 || img.height <= 0 || img.rgba.size() != size_t(img.width) * img.height * 4)
    throw VolumeFileError(path + ": the image reader returned an inconsistent image");
  return img;
}

bool parseImageChannel(const std::string& s, ImageChannel& out) {
  if (s == "r" || s == "red") out = ImageChannel::Red;
  else if (s == "g" || s == "green") out = ImageChannel::Green;
  else if (s == "b" || s == "blue") out = ImageChannel::Blue;
  else if (s == "a" || s == "alpha") out = ImageChannel::Alpha;
  else if (s == "l" || s == "luminance") out = ImageChannel::Luminance;
  else return false;
  return true;
}

VolumeData imageVolume(const std::vector<RgbaImage>& frames, const std::vector<std::string>& paths,
                       ImageChannel channel, double width, double height, double depth) {
  if (frames.empty()) throw VolumeFileError("image sequence: no frames");
  const int W = frames[0].width, H = frames[0].height;
  for (size_t f = 1; f < frames.size(); ++f)
    if (frames[f].width != W || frames[f].height != H)
      throw VolumeFileError(paths[f] + ": " + std::to_string(frames[f].width) + "x" +
                            std::to_string(frames[f].height) + " pixels, expected " +
                            std::to_string(W) + "x" + std::to_string(H) + " like " + paths[0]);
  if (!(width > 0 && height > 0 && depth > 0))
    throw VolumeFileError(paths[0] + ": the image size and depth must be positive");
  const int layers = frames.size() == 1 ? 2 : int(frames.size());
  VolumeData v;
  v.path = paths[0];
  v.sampleType = "image";
  v.geometry.dims = {W, H, layers};
  const double sx = width / W, sy = height / H, sz = depth / (layers - 1);
  // Pixel (c, r) centre: x = -w/2 + (c + 1/2) sx, y = h/2 - (r + 1/2) sy.
  v.geometry.origin = {-width / 2 + sx / 2, height / 2 - sy / 2, -depth / 2};
  v.geometry.axis = {{{sx, 0, 0}, {0, -sy, 0}, {0, 0, sz}}};
  v.values.resize(size_t(W) * H * layers);
  for (int k = 0; k < layers; ++k) {
    const RgbaImage& img = frames[frames.size() == 1 ? 0 : size_t(k)];
    for (int r = 0; r < H; ++r)
      for (int c = 0; c < W; ++c) {
        const float* p = &img.rgba[(size_t(r) * W + c) * 4];
        float val;
        switch (channel) {
          case ImageChannel::Red: val = p[0]; break;
          case ImageChannel::Green: val = p[1]; break;
          case ImageChannel::Blue: val = p[2]; break;
          case ImageChannel::Alpha: val = p[3]; break;
          default: val = 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2]; break;
        }
        v.values[size_t(c) + size_t(W) * (size_t(r) + size_t(H) * size_t(k))] = val;
      }
  }
  return v;
}

}  // namespace field
