// The image codecs (image.h): EXR through OpenEXR, PNG through libpng, written to a
// temporary file (removed on a fatal signal: temp_file_guard.h) and renamed.
#include "fileio/image.h"

#include "fileio/output_path.h"
#include "fileio/temp_file_guard.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfThreading.h>
#include <png.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <thread>
#include <unistd.h>

namespace fileio {

namespace {

bool endsWith(const std::string& s, const std::string& suf) {
  if (s.size() < suf.size()) return false;
  for (size_t i = 0; i < suf.size(); ++i)
    if (std::tolower(s[s.size() - suf.size() + i]) != suf[i]) return false;
  return true;
}

std::string tempPathFor(const std::string& path) {
  size_t slash = path.find_last_of('/');
  std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  return dir + "/." + base + ".tmp" + std::to_string(::getpid());
}

void commit(const std::string& tmp, const std::string& path) {
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    int e = errno;
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write '" + path + "': " + std::strerror(e));
  }
}

void writeExr(const Image& img, const std::string& path) {
  Imf::Header header(img.width, img.height);
  const char* names[4] = {"R", "G", "B", "A"};
  for (const char* n : names) header.channels().insert(n, Imf::Channel(Imf::FLOAT));
  if (!img.depth.empty()) header.channels().insert("Z", Imf::Channel(Imf::FLOAT));
  Imf::FrameBuffer fb;
  const size_t xs = 4 * sizeof(float), ys = xs * img.width;
  for (int c = 0; c < 4; ++c)
    fb.insert(names[c], Imf::Slice(Imf::FLOAT, (char*)(img.rgba.data() + c), xs, ys));
  if (!img.depth.empty())
    fb.insert("Z", Imf::Slice(Imf::FLOAT, (char*)img.depth.data(), sizeof(float),
                              sizeof(float) * img.width));
  // Compress the line blocks on all cores (OpenEXR's default is the calling thread only;
  // vdb_render sets 8 threads too).
  static const bool pool = [] {
    Imf::setGlobalThreadCount(int(std::min(8u, std::max(1u, std::thread::hardware_concurrency()))));
    return true;
  }();
  (void)pool;
  // zlib level 3 instead of OpenEXR's default 6: lossless either way, the same pixels.
  // Measured on a 1024^2 fog-sphere image (16 MB of floats): 38 ms instead of 53 ms on
  // 2 cores, for a file 4% larger (1.43 MB instead of 1.37 MB). Levels 1-3 take the same
  // time (zlib's fast deflate); level 3 compresses best of them.
  header.zipCompressionLevel() = 3;
  Imf::OutputFile file(path.c_str(), header);
  file.setFrameBuffer(fb);
  file.writePixels(img.height);
}

inline float linearToSrgb(float v) {
  v = v < 0.f ? 0.f : (v > 1.f ? 1.f : v);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.f / 2.4f) - 0.055f;
}

void writePng(const Image& img, const std::string& path) {
  FILE* fp = std::fopen(path.c_str(), "wb");
  if (!fp) throw std::runtime_error(std::string("cannot open: ") + std::strerror(errno));
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    std::fclose(fp);
    throw std::runtime_error("libpng: out of memory");
  }
  std::vector<unsigned char> row(size_t(img.width) * 4);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(fp);
    throw std::runtime_error("libpng: write failed");
  }
  png_init_io(png, fp);
  png_set_IHDR(png, info, img.width, img.height, 8, PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  png_write_info(png, info);
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const float* p = img.px(x, y);
      float a = p[3] < 0.f ? 0.f : (p[3] > 1.f ? 1.f : p[3]);
      for (int c = 0; c < 3; ++c) {
        float straight = a > 0.f ? p[c] / a : 0.f;  // PNG alpha is not premultiplied
        row[size_t(x) * 4 + c] = (unsigned char)std::lround(linearToSrgb(straight) * 255.f);
      }
      row[size_t(x) * 4 + 3] = (unsigned char)std::lround(a * 255.f);
    }
    png_write_row(png, row.data());
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(fp) != 0) throw std::runtime_error(std::strerror(errno));
}

inline float srgbToLinear(float v) {
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

Image readPng(const std::string& path) {
  png_image im;
  std::memset(&im, 0, sizeof im);
  im.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&im, path.c_str()))
    throw std::runtime_error("cannot read PNG '" + path + "': " + im.message);
  im.format = PNG_FORMAT_RGBA;
  std::vector<unsigned char> buf(PNG_IMAGE_SIZE(im));
  if (!png_image_finish_read(&im, nullptr, buf.data(), 0, nullptr))
    throw std::runtime_error("cannot read PNG '" + path + "': " + im.message);
  Image img(int(im.width), int(im.height));
  for (size_t i = 0; i < size_t(im.width) * im.height; ++i) {
    float a = buf[i * 4 + 3] / 255.f;
    for (int c = 0; c < 3; ++c) img.rgba[i * 4 + c] = srgbToLinear(buf[i * 4 + c] / 255.f) * a;
    img.rgba[i * 4 + 3] = a;
  }
  return img;
}

Image readExr(const std::string& path) {
  Imf::InputFile file(path.c_str());
  Imath::Box2i dw = file.header().dataWindow();
  int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
  Image img(w, h);
  Imf::FrameBuffer fb;
  const char* names[4] = {"R", "G", "B", "A"};
  const size_t xs = 4 * sizeof(float), ys = xs * w;
  char* base = (char*)img.rgba.data() - (dw.min.x * xs + dw.min.y * ys);
  for (int c = 0; c < 4; ++c)
    fb.insert(names[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), xs, ys, 1, 1,
                                   c == 3 ? 1.0 : 0.0));
  file.setFrameBuffer(fb);
  file.readPixels(dw.min.y, dw.max.y);
  return img;
}

}  // namespace

void checkImageOutputPath(const std::string& path) {
  if (!endsWith(path, ".exr") && !endsWith(path, ".png"))
    throw std::runtime_error("output '" + path + "': use a .exr or .png file name");
  checkReplaceable(path);
  size_t slash = path.find_last_of('/');
  std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  if (dir.empty()) dir = "/";
  if (::access(dir.c_str(), W_OK) != 0)
    throw std::runtime_error("output '" + path + "': directory '" + dir +
                             "' is not writable or does not exist");
}

void writeImage(const Image& img, const std::string& path) {
  checkImageOutputPath(path);
  bool exr = endsWith(path, ".exr");
  std::string tmp = tempPathFor(path);
  TempFileGuard guard(tmp);
  try {
    if (exr) writeExr(img, tmp);
    else writePng(img, tmp);
  } catch (const std::exception& e) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write '" + path + "': " + e.what());
  }
  commit(tmp, path);
}

Image readImage(const std::string& path) {
  checkInputFile(path);  // a FIFO would block, a device never end
  try {
    if (endsWith(path, ".png")) return readPng(path);
    if (endsWith(path, ".exr")) return readExr(path);
  } catch (const std::runtime_error& e) {
    throw;
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot read '" + path + "': " + e.what());
  }
  throw std::runtime_error("'" + path + "': unknown image format (use .exr or .png)");
}

}  // namespace fileio
