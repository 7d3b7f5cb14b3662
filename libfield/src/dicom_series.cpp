// DICOM reader through GDCM, the one translation unit that includes GDCM headers: a
// directory holding one series of single-frame slices, or one (multi-frame) file.
// Values are the modality's (Rescale Slope and Intercept applied: Hounsfield units for
// CT). Slices are ordered by their position along the slice normal (Image Position
// (Patient) · (row direction × column direction)); the slice step is taken from the
// positions, never from Slice Thickness, and must be uniform (a missing or duplicated
// slice is an error naming the files). Image Orientation (Patient) and Pixel Spacing
// give the in-plane axes: sample (i, j, k) = column i, row j, slice k is at
// IPP_0 + i*Δcol*rowdir + j*Δrow*coldir + k*step, in DICOM's patient frame LPS, which
// is the world frame (volume_file.h). Only MONOCHROME1/2 images with one sample per
// pixel; compressed transfer syntaxes GDCM cannot decode are errors naming the file.
// Without GDCM at build time (FIELDVOL_HAVE_GDCM undefined) every call says so.
#include "field/volume_file.h"

#include "volume_bytes.h"

#ifdef FIELDVOL_HAVE_GDCM
#include <gdcmAttribute.h>
#include <gdcmImage.h>
#include <gdcmImageReader.h>
#include <gdcmReader.h>
#include <gdcmTrace.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <vector>
#endif

namespace field {

#ifndef FIELDVOL_HAVE_GDCM

bool dicomSupported() { return false; }

VolumeData readDicom(const std::string& path) {
  volumeio::fail(path, "built without DICOM support (GDCM, Debian's libgdcm-dev, was not found "
                       "when fieldvol was configured)");
}

#else

namespace {

namespace fs = std::filesystem;
using namespace volumeio;
using V3 = std::array<double, 3>;

double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V3 cross(const V3& a, const V3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm(const V3& a) { return std::sqrt(dot(a, a)); }

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

struct Slice {
  std::string path;
  std::string series;
  unsigned cols = 0, rows = 0, frames = 1;
  V3 ipp{0, 0, 0}, rowDir{1, 0, 0}, colDir{0, 1, 0};
  double dx = 1, dy = 1, dz = 1;  // column spacing, row spacing, GDCM's frame spacing
  bool hasPosition = false;
  std::unique_ptr<gdcm::ImageReader> reader;  // kept until the pixels are decoded
  double along = 0;                           // ipp · normal
};

std::string tagString(const gdcm::DataSet& ds, uint16_t g, uint16_t e) {
  const gdcm::Tag t(g, e);
  if (!ds.FindDataElement(t)) return {};
  const gdcm::ByteValue* bv = ds.GetDataElement(t).GetByteValue();
  if (!bv) return {};
  std::string s(bv->GetPointer(), bv->GetLength());
  while (!s.empty() && (s.back() == '\0' || s.back() == ' ')) s.pop_back();
  return s;
}

// Reads one file's header and image description; false when it is not DICOM at all or
// holds no image (a DICOMDIR, a structured report): such files in a folder are skipped.
bool readSlice(const std::string& file, Slice& s) {
  {
    gdcm::Reader probe;
    probe.SetFileName(file.c_str());
    if (!probe.CanRead()) return false;
  }
  auto r = std::make_unique<gdcm::ImageReader>();
  r->SetFileName(file.c_str());
  if (!r->Read()) {
    gdcm::Reader plain;
    plain.SetFileName(file.c_str());
    if (!plain.Read()) fail(file, "not a readable DICOM file (GDCM could not parse it)");
    if (!plain.GetFile().GetDataSet().FindDataElement(gdcm::Tag(0x7fe0, 0x0010))) return false;
    fail(file, "GDCM cannot read its image (transfer syntax " +
                   std::string(plain.GetFile().GetHeader().GetDataSetTransferSyntax().GetString()
                                   ? plain.GetFile().GetHeader().GetDataSetTransferSyntax().GetString()
                                   : "?") +
                   ")");
  }
  const gdcm::Image& im = r->GetImage();
  const gdcm::DataSet& ds = r->GetFile().GetDataSet();
  s.path = file;
  s.series = tagString(ds, 0x0020, 0x000e);
  const unsigned* d = im.GetDimensions();
  s.cols = d[0];
  s.rows = d[1];
  s.frames = im.GetNumberOfDimensions() > 2 ? d[2] : 1;
  const gdcm::PhotometricInterpretation pi = im.GetPhotometricInterpretation();
  if (pi != gdcm::PhotometricInterpretation::MONOCHROME1 &&
      pi != gdcm::PhotometricInterpretation::MONOCHROME2)
    fail(file, std::string("photometric interpretation ") + (pi.GetString() ? pi.GetString() : "?") +
                   ": only greyscale (MONOCHROME1, MONOCHROME2) images are volumes");
  if (im.GetPixelFormat().GetSamplesPerPixel() != 1)
    fail(file, std::to_string(im.GetPixelFormat().GetSamplesPerPixel()) +
                   " samples per pixel: only one is supported");
  s.hasPosition = ds.FindDataElement(gdcm::Tag(0x0020, 0x0032)) &&
                  ds.FindDataElement(gdcm::Tag(0x0020, 0x0037));
  const double* o = im.GetOrigin();
  const double* c = im.GetDirectionCosines();
  const double* sp = im.GetSpacing();
  s.ipp = {o[0], o[1], o[2]};
  s.rowDir = {c[0], c[1], c[2]};
  s.colDir = {c[3], c[4], c[5]};
  s.dx = sp[0];
  s.dy = sp[1];
  s.dz = im.GetNumberOfDimensions() > 2 ? sp[2] : 1.0;
  for (double v : {o[0], o[1], o[2], c[0], c[1], c[2], c[3], c[4], c[5], sp[0], sp[1], s.dz})
    if (!std::isfinite(v)) fail(file, "non-finite Image Position, Orientation or Pixel Spacing");
  if (!(s.dx > 0) || !(s.dy > 0)) fail(file, "Pixel Spacing must be positive");
  const double nr = norm(s.rowDir), nc = norm(s.colDir);
  if (std::fabs(nr - 1) > 1e-3 || std::fabs(nc - 1) > 1e-3 || std::fabs(dot(s.rowDir, s.colDir)) > 1e-3)
    fail(file, "Image Orientation (Patient) is not two orthogonal unit vectors");
  s.reader = std::move(r);
  return true;
}

// Whether the file holds all `length` bytes of its native Pixel Data element: GDCM pads
// the pixel data of a file cut short with zeros, silently. The element is the last
// (7fe0,0010) tag in the file whose length field says `length` (little or big endian,
// explicit VR with a 12-byte header or implicit with 8).
bool holdsPixelData(const std::string& file, uint32_t length) {
  std::ifstream in(file, std::ios::binary);
  std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto le32 = [&](size_t at) {
    return uint32_t(uint8_t(b[at])) | uint32_t(uint8_t(b[at + 1])) << 8 | uint32_t(uint8_t(b[at + 2])) << 16 |
           uint32_t(uint8_t(b[at + 3])) << 24;
  };
  auto be32 = [&](size_t at) {
    return uint32_t(uint8_t(b[at + 3])) | uint32_t(uint8_t(b[at + 2])) << 8 | uint32_t(uint8_t(b[at + 1])) << 16 |
           uint32_t(uint8_t(b[at])) << 24;
  };
  for (const bool big : {false, true}) {
    const std::string tag = big ? std::string("\x7f\xe0\x00\x10", 4) : std::string("\xe0\x7f\x10\x00", 4);
    for (size_t at = b.rfind(tag); at != std::string::npos; at = at ? b.rfind(tag, at - 1) : std::string::npos) {
      auto len = [&](size_t p) { return p + 4 <= b.size() ? (big ? be32(p) : le32(p)) : 0u; };
      if (at + 12 <= b.size() && (b.compare(at + 4, 2, "OW") == 0 || b.compare(at + 4, 2, "OB") == 0) && len(at + 8) == length)
        return b.size() >= at + 12 + length;
      if (len(at + 4) == length) return b.size() >= at + 8 + length;
    }
  }
  return true;  // not found: nothing to tell
}

// The pixels of one file (all its frames) as floats, rescaled, into out.
void decodePixels(const Slice& s, size_t count, float* out) {
  const gdcm::Image& im = s.reader->GetImage();
  const unsigned long len = im.GetBufferLength();
  const gdcm::PixelFormat& pf = im.GetPixelFormat();
  const unsigned bits = pf.GetBitsAllocated();
  const size_t bytes = bits / 8;
  if ((bits != 8 && bits != 16 && bits != 32 && bits != 64) || len != count * bytes)
    fail(s.path, "unsupported pixel data (" + std::to_string(bits) + " bits allocated, " +
                     std::to_string(len) + " bytes for " + std::to_string(count) + " pixels)");
  // Native pixel data shorter than the image (a truncated file): GDCM would pad them.
  const gdcm::DataElement& pd = im.GetDataElement();
  if (!im.GetTransferSyntax().IsEncapsulated()) {
    const gdcm::ByteValue* bv = pd.GetByteValue();
    if (!bv || bv->GetLength() < len)
      fail(s.path, "truncated pixel data: " + std::to_string(bv ? size_t(bv->GetLength()) : size_t(0)) + " bytes, expected " +
                       std::to_string(len));
    // GDCM pads pixel data that a file cut short ends in the middle of: check the file
    // holds them (an element header is at least 8 bytes).
    if (!holdsPixelData(s.path, uint32_t(bv->GetLength())))
      fail(s.path, "truncated file: it ends inside its pixel data (" + std::to_string(size_t(bv->GetLength())) +
                       " bytes)");
  }
  std::vector<char> buf(len);
  if (!im.GetBuffer(buf.data()))
    fail(s.path, std::string("GDCM cannot decode its pixel data (transfer syntax ") +
                     (im.GetTransferSyntax().GetString() ? im.GetTransferSyntax().GetString() : "?") + ")");
  const double slope = im.GetSlope(), intercept = im.GetIntercept();
  if (!std::isfinite(slope) || !std::isfinite(intercept) || slope == 0)
    fail(s.path, "bad Rescale Slope / Intercept (" + num(slope) + ", " + num(intercept) + ")");
  const gdcm::PixelFormat::ScalarType st = pf.GetScalarType();
  const bool isFloat = st == gdcm::PixelFormat::FLOAT32 || st == gdcm::PixelFormat::FLOAT64;
  const bool sign = pf.GetPixelRepresentation() == 1;
  std::string type = isFloat ? (bits == 32 ? "float" : "double")
                             : std::string(sign ? "int" : "uint") + std::to_string(bits);
  // GDCM gives the pixels in the host's byte order.
  std::vector<float> v = decodeSamples(s.path, reinterpret_cast<const unsigned char*>(buf.data()),
                                       count, type, hostBigEndian());
  // Bits Stored < Bits Allocated: GDCM has masked (and sign-extended) the samples.
  for (size_t i = 0; i < count; ++i) {
    double hu = double(v[i]) * slope + intercept;
    if (!std::isfinite(float(hu))) fail(s.path, "a rescaled sample overflows a float");
    out[i] = float(hu);
  }
}

}  // namespace

bool dicomSupported() { return true; }

VolumeData readDicom(const std::string& path) {
  gdcm::Trace::WarningOff();
  gdcm::Trace::ErrorOff();
  gdcm::Trace::DebugOff();
  std::error_code ec;
  if (!fs::exists(path, ec)) fail(path, "no such file or directory");
  std::vector<Slice> slices;
  size_t skipped = 0;
  if (fs::is_directory(path, ec)) {
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(path, ec))
      if (e.is_regular_file(ec)) files.push_back(e.path().string());
    if (ec) fail(path, "cannot list the directory: " + ec.message());
    std::sort(files.begin(), files.end());
    for (const std::string& f : files) {
      Slice s;
      if (readSlice(f, s)) slices.push_back(std::move(s));
      else ++skipped;
    }
    if (slices.empty())
      fail(path, "no DICOM images in the directory (" + std::to_string(files.size()) + " files, " +
                     std::to_string(skipped) + " not DICOM images)");
  } else {
    if (!fs::is_regular_file(path, ec))
      fail(path, "is not a regular file (a FIFO, a socket or a device node), expected a DICOM file");
    Slice s;
    if (!readSlice(path, s)) fail(path, "not a DICOM image file");
    slices.push_back(std::move(s));
  }
  // One series, same image size and orientation throughout.
  const Slice& a = slices.front();
  for (const Slice& s : slices) {
    if (s.series != a.series)
      fail(path, "holds more than one series (" + fs::path(a.path).filename().string() + " is in " + a.series +
                     ", " + fs::path(s.path).filename().string() + " in " + s.series +
                     "): give a directory with one series");
    if (s.cols != a.cols || s.rows != a.rows)
      fail(s.path, std::to_string(s.cols) + "x" + std::to_string(s.rows) + " pixels, but " + a.path + " has " +
                       std::to_string(a.cols) + "x" + std::to_string(a.rows));
    if (slices.size() > 1 && s.frames != 1)
      fail(s.path, "a multi-frame file (" + std::to_string(s.frames) + " frames) in a series of slices");
    if (norm({s.rowDir[0] - a.rowDir[0], s.rowDir[1] - a.rowDir[1], s.rowDir[2] - a.rowDir[2]}) > 1e-4 ||
        norm({s.colDir[0] - a.colDir[0], s.colDir[1] - a.colDir[1], s.colDir[2] - a.colDir[2]}) > 1e-4)
      fail(s.path, "Image Orientation (Patient) differs from that of " + a.path);
    if (std::fabs(s.dx - a.dx) > 1e-4 * a.dx || std::fabs(s.dy - a.dy) > 1e-4 * a.dy)
      fail(s.path, "Pixel Spacing " + num(s.dy) + "\\" + num(s.dx) + " differs from " + a.path + "'s " +
                       num(a.dy) + "\\" + num(a.dx));
    if (slices.size() > 1 && !s.hasPosition)
      fail(s.path, "has no Image Position / Orientation (Patient): the slices cannot be ordered");
  }
  const V3 normal = cross(a.rowDir, a.colDir);
  for (Slice& s : slices) s.along = dot(s.ipp, normal);
  std::stable_sort(slices.begin(), slices.end(), [](const Slice& x, const Slice& y) { return x.along < y.along; });
  const size_t n = slices.size();
  VolumeData out;
  out.path = path;
  out.orientation = "LPS";
  auto& g = out.geometry;
  const long long nz = n > 1 ? (long long)n : (long long)a.frames;
  const size_t perFile = size_t(a.cols) * a.rows * (n > 1 ? 1 : a.frames);
  const size_t count = sampleCount(path, {(long long)a.cols, (long long)a.rows, nz});
  g.dims = {int(a.cols), int(a.rows), int(nz)};
  g.origin = slices.front().ipp;
  for (int c = 0; c < 3; ++c) {
    g.axis[0][c] = a.rowDir[c] * a.dx;
    g.axis[1][c] = a.colDir[c] * a.dy;
  }
  if (n > 1) {
    // The step between slices from their positions: uniform, no duplicates or gaps.
    std::vector<double> gaps;
    for (size_t k = 0; k + 1 < n; ++k) gaps.push_back(slices[k + 1].along - slices[k].along);
    auto pairOf = [&](size_t k) {
      return fs::path(slices[k].path).filename().string() + " and " +
             fs::path(slices[k + 1].path).filename().string();
    };
    for (size_t k = 0; k < gaps.size(); ++k)
      if (gaps[k] < 1e-3 * std::max(a.dx, a.dy))
        fail(path, "duplicated slice: " + pairOf(k) + " are both at " + num(slices[k].along) +
                       " along the slice normal");
    // The step is the smallest gap: a larger one is a missing slice (or an uneven series).
    const double typical = *std::min_element(gaps.begin(), gaps.end());
    const double tol = std::max(1e-3, 0.01 * typical);  // mm
    for (size_t k = 0; k < gaps.size(); ++k) {
      const std::string pair = pairOf(k);
      if (std::fabs(gaps[k] - typical) > tol)
        fail(path, "slices are not evenly spaced: " + pair + " are " + num(gaps[k]) +
                       " apart, the others " + num(typical) +
                       (std::fabs(gaps[k] / typical - std::round(gaps[k] / typical)) < 0.05
                            ? " (a missing slice?)"
                            : ""));
    }
    const V3& p0 = slices.front().ipp;
    const V3& pn = slices.back().ipp;
    for (int c = 0; c < 3; ++c) g.axis[2][c] = (pn[c] - p0[c]) / double(n - 1);
    // Every slice where the step puts it (a shifted slice is an error, a gantry tilt a shear).
    for (size_t k = 0; k < n; ++k) {
      V3 e;
      for (int c = 0; c < 3; ++c) e[c] = slices[k].ipp[c] - (p0[c] + double(k) * g.axis[2][c]);
      if (norm(e) > std::max(tol, 0.01 * std::max(a.dx, a.dy)))
        fail(slices[k].path, "Image Position (Patient) is " + num(norm(e)) +
                                 " off the line through the other slices");
    }
  } else {
    for (int c = 0; c < 3; ++c) g.axis[2][c] = normal[c] * (a.dz > 0 ? a.dz : 1.0);
  }
  checkAxes(path, g, "Image Orientation / Position (Patient)");
  out.values.resize(count);
  const gdcm::PixelFormat& pf = a.reader->GetImage().GetPixelFormat();
  out.sampleType = pf.GetScalarType() == gdcm::PixelFormat::FLOAT32 ? "float"
                   : pf.GetScalarType() == gdcm::PixelFormat::FLOAT64
                       ? "double"
                       : std::string(pf.GetPixelRepresentation() == 1 ? "int" : "uint") +
                             std::to_string(pf.GetBitsAllocated());
  for (size_t k = 0; k < n; ++k) {
    decodePixels(slices[k], perFile, out.values.data() + k * perFile);
    slices[k].reader.reset();
  }
  (void)skipped;
  return out;
}

#endif

}  // namespace field
