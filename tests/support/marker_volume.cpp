// The marker volume and its writers (marker_volume.h). The DICOM writer is GDCM's
// gdcm::ImageWriter, compiled only when GDCM was found (FIELDVOL_HAVE_GDCM).
#include "support/marker_volume.h"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#ifdef FIELDVOL_HAVE_GDCM
#include <gdcmAttribute.h>
#include <gdcmImage.h>
#include <gdcmImageWriter.h>
#include <gdcmMediaStorage.h>
#include <gdcmTrace.h>
#endif

namespace testsupport {

namespace fs = std::filesystem;

double markerValue(int i, int j, int k) {
  if (i == 1 && j == 1 && k == 1) return 3000;
  if (i == 5 && j == 3 && k == 2) return -1024;
  return 2.0 * (i + 7 * j + 35 * k) - 1000;
}

std::array<double, 3> MarkerGeometry::world(double i, double j, double k) const {
  std::array<double, 3> w;
  for (int c = 0; c < 3; ++c) w[c] = origin[c] + i * axis[0][c] + j * axis[1][c] + k * axis[2][c];
  return w;
}
void MarkerGeometry::worldBox(double pad, double lo[3], double hi[3]) const {
  for (int r = 0; r < 3; ++r) {
    lo[r] = INFINITY;
    hi[r] = -INFINITY;
  }
  for (int c = 0; c < 8; ++c) {
    const auto w = world(c & 1 ? kMx - 1 + pad : -pad, c & 2 ? kMy - 1 + pad : -pad, c & 4 ? kMz - 1 + pad : -pad);
    for (int r = 0; r < 3; ++r) {
      lo[r] = std::min(lo[r], w[r]);
      hi[r] = std::max(hi[r], w[r]);
    }
  }
}
double MarkerGeometry::spacing(int k) const {
  const auto& a = axis[k];
  return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}
std::array<double, 3> MarkerGeometry::direction(int k) const {
  double s = spacing(k);
  return {axis[k][0] / s, axis[k][1] / s, axis[k][2] / s};
}

MarkerGeometry markerGeometry(const std::string& name) {
  MarkerGeometry g;
  g.name = name;
  const double sp[3] = {0.5, 0.75, 1.25};
  for (int k = 0; k < 3; ++k) {
    g.axis[k] = {0, 0, 0};
    g.axis[k][k] = sp[k];
  }
  if (name == "flipped") {
    g.axis[0][0] = -sp[0];  // a mirror image: the index axes are left-handed
  } else if (name == "rotated") {
    // Rodrigues: 30 degrees about u = (1, 2, 2) / 3.
    const double u[3] = {1.0 / 3, 2.0 / 3, 2.0 / 3}, t = M_PI / 6, c = std::cos(t), s = std::sin(t);
    double R[3][3];
    for (int r = 0; r < 3; ++r)
      for (int q = 0; q < 3; ++q) R[r][q] = (r == q ? c : 0) + (1 - c) * u[r] * u[q];
    R[0][1] -= s * u[2]; R[0][2] += s * u[1];
    R[1][0] += s * u[2]; R[1][2] -= s * u[0];
    R[2][0] -= s * u[1]; R[2][1] += s * u[0];
    for (int k = 0; k < 3; ++k)
      for (int r = 0; r < 3; ++r) g.axis[k][r] = R[r][k] * sp[k];
  } else if (name == "sagittal") {
    // Rows along +y, columns down -z, slices along +x: the slice normal (row x column)
    // is -x, and every slice has the same z.
    g.axis[0] = {0, sp[0], 0};
    g.axis[1] = {0, 0, -sp[1]};
    g.axis[2] = {sp[2], 0, 0};
  } else if (name != "plain") {
    throw std::invalid_argument("unknown marker geometry " + name);
  }
  return g;
}

const std::vector<std::string>& markerGeometries() {
  static const std::vector<std::string> names = {"plain", "flipped", "rotated", "sagittal"};
  return names;
}

namespace {

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

template <class T> void put(std::string& out, T v, bool big) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  const uint16_t one = 1;
  const bool hostBig = *reinterpret_cast<const unsigned char*>(&one) == 0;
  if (big != hostBig)
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  out.append(reinterpret_cast<const char*>(b), sizeof(T));
}

// The samples, x fastest, as T.
template <class T> std::string samples(bool big, double add = 0, double div = 1) {
  std::string out;
  for (int k = 0; k < kMz; ++k)
    for (int j = 0; j < kMy; ++j)
      for (int i = 0; i < kMx; ++i) put<T>(out, T((markerValue(i, j, k) + add) / div), big);
  return out;
}

void writeFile(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f << bytes;
  if (!f) throw std::runtime_error("cannot write " + path);
}

std::string zlibCompress(const std::string& in) {
  uLongf n = compressBound(uLong(in.size()));
  std::string out(n, '\0');
  if (compress2(reinterpret_cast<Bytef*>(out.data()), &n, reinterpret_cast<const Bytef*>(in.data()),
                uLong(in.size()), 9) != Z_OK)
    throw std::runtime_error("compress2 failed");
  out.resize(n);
  return out;
}

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    uint32_t w = uint32_t(uint8_t(in[i])) << 16 | uint32_t(uint8_t(in[i + 1])) << 8 | uint8_t(in[i + 2]);
    out += t[w >> 18]; out += t[(w >> 12) & 63]; out += t[(w >> 6) & 63]; out += t[w & 63];
  }
  if (i + 1 == in.size()) {
    uint32_t w = uint32_t(uint8_t(in[i])) << 16;
    out += t[w >> 18]; out += t[(w >> 12) & 63]; out += "==";
  } else if (i + 2 == in.size()) {
    uint32_t w = uint32_t(uint8_t(in[i])) << 16 | uint32_t(uint8_t(in[i + 1])) << 8;
    out += t[w >> 18]; out += t[(w >> 12) & 63]; out += t[(w >> 6) & 63]; out += '=';
  }
  return out;
}

std::string vec(const std::array<double, 3>& v) { return "(" + num(v[0]) + "," + num(v[1]) + "," + num(v[2]) + ")"; }

}  // namespace

std::string writeMarkerNrrd(const std::string& dir, const std::string& name, const MarkerGeometry& g, bool ras) {
  const std::string path = (fs::path(dir) / (name + ".nrrd")).string();
  auto frame = [ras](std::array<double, 3> v) {
    if (ras) v[0] = -v[0], v[1] = -v[1];
    return v;
  };
  std::ostringstream h;
  h << "NRRD0004\ntype: short\ndimension: 3\nsizes: " << kMx << " " << kMy << " " << kMz
    << "\nspace: " << (ras ? "right-anterior-superior" : "left-posterior-superior")
    << "\nspace directions: " << vec(frame(g.axis[0])) << " " << vec(frame(g.axis[1])) << " "
    << vec(frame(g.axis[2])) << "\nspace origin: " << vec(frame(g.origin))
    << "\nkinds: domain domain domain\nendian: little\nencoding: raw\n\n";
  writeFile(path, h.str() + samples<int16_t>(false));
  return path;
}

std::string writeMarkerMeta(const std::string& dir, const std::string& name, const MarkerGeometry& g,
                            MetaKind kind) {
  const bool mhd = kind == MetaKind::MhdRaw, z = kind == MetaKind::MhaCompressed;
  const std::string path = (fs::path(dir) / (name + (mhd ? ".mhd" : ".mha"))).string();
  // .mha: MET_SHORT little endian (compressed: big endian); .mhd: MET_FLOAT in a .raw.
  std::string data = mhd ? samples<float>(false) : samples<int16_t>(z);
  std::ostringstream h;
  h << "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = "
    << (z ? "True" : "False") << "\nCompressedData = " << (z ? "True" : "False") << "\n";
  if (z) {
    data = zlibCompress(data);
    h << "CompressedDataSize = " << data.size() << "\n";
  }
  h << "TransformMatrix =";
  for (int k = 0; k < 3; ++k)
    for (double c : g.direction(k)) h << " " << num(c);
  h << "\nOffset = " << num(g.origin[0]) << " " << num(g.origin[1]) << " " << num(g.origin[2])
    << "\nCenterOfRotation = 0 0 0\nAnatomicalOrientation = RAI\nElementSpacing = " << num(g.spacing(0))
    << " " << num(g.spacing(1)) << " " << num(g.spacing(2)) << "\nDimSize = " << kMx << " " << kMy << " "
    << kMz << "\nElementType = " << (mhd ? "MET_FLOAT" : "MET_SHORT") << "\nElementDataFile = ";
  if (mhd) {
    h << name << ".raw\n";
    writeFile((fs::path(dir) / (name + ".raw")).string(), data);
    writeFile(path, h.str());
  } else {
    h << "LOCAL\n";
    writeFile(path, h.str() + data);
  }
  return path;
}

std::string writeMarkerVti(const std::string& dir, const std::string& name, const MarkerGeometry& g,
                           VtiKind kind) {
  const std::string path = (fs::path(dir) / (name + ".vti")).string();
  // The extent starts at (2, 0, -1): VTK's Origin is the position of index (0, 0, 0).
  const int e0[3] = {2, 0, -1};
  std::array<double, 3> o;
  for (int c = 0; c < 3; ++c) o[c] = g.origin[c] - e0[0] * g.axis[0][c] - e0[1] * g.axis[1][c] - e0[2] * g.axis[2][c];
  std::ostringstream ext;
  ext << e0[0] << " " << e0[0] + kMx - 1 << " " << e0[1] << " " << e0[1] + kMy - 1 << " " << e0[2] << " "
      << e0[2] + kMz - 1;
  const bool big = kind == VtiKind::AppendedRaw;
  const bool u64 = kind == VtiKind::Zlib;
  std::ostringstream x;
  x << "<?xml version=\"1.0\"?>\n<!-- written by fieldvol's tests -->\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\""
    << (big ? "BigEndian" : "LittleEndian") << "\" header_type=\"" << (u64 ? "UInt64" : "UInt32") << "\""
    << (kind == VtiKind::Zlib ? " compressor=\"vtkZLibDataCompressor\"" : "") << ">\n"
    << "  <ImageData WholeExtent=\"" << ext.str() << "\" Origin=\"" << num(o[0]) << " " << num(o[1]) << " "
    << num(o[2]) << "\" Spacing=\"" << num(g.spacing(0)) << " " << num(g.spacing(1)) << " " << num(g.spacing(2))
    << "\" Direction=\"";
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) x << (r || c ? " " : "") << num(g.direction(c)[r]);
  x << "\">\n  <Piece Extent=\"" << ext.str() << "\">\n    <PointData Scalars=\"hu\">\n";
  auto header = [&](uint64_t v, std::string& out) {
    if (u64) put<uint64_t>(out, v, big);
    else put<uint32_t>(out, uint32_t(v), big);
  };
  std::string appended;
  switch (kind) {
    case VtiKind::Ascii: {
      // A decoy array first: Scalars="hu" must pick the second.
      x << "      <DataArray type=\"Float32\" Name=\"decoy\" format=\"ascii\">";
      for (int n = 0; n < kMx * kMy * kMz; ++n) x << " 7";
      x << "</DataArray>\n      <DataArray type=\"Int16\" Name=\"hu\" format=\"ascii\" RangeMin=\"-1024\">\n";
      for (int k = 0; k < kMz; ++k)
        for (int j = 0; j < kMy; ++j) {
          x << "       ";
          for (int i = 0; i < kMx; ++i) x << " " << markerValue(i, j, k);
          x << "\n";
        }
      x << "      </DataArray>\n";
      break;
    }
    case VtiKind::Base64: {
      std::string d = samples<float>(false), h;
      header(d.size(), h);
      // VTK's layout: the header and the data as two base64 streams.
      x << "      <DataArray type=\"Float32\" Name=\"hu\" format=\"binary\">\n        " << base64(h)
        << base64(d) << "\n      </DataArray>\n";
      break;
    }
    case VtiKind::Zlib: {
      const std::string d = samples<int16_t>(false);
      const size_t bs = 128, nb = (d.size() + bs - 1) / bs, last = d.size() % bs;
      std::string h, blocks;
      header(nb, h);
      header(bs, h);
      header(last, h);
      for (size_t b = 0; b < nb; ++b) {
        std::string c = zlibCompress(d.substr(b * bs, bs));
        header(c.size(), h);
        blocks += c;
      }
      x << "      <DataArray type=\"Int16\" Name=\"hu\" format=\"binary\">\n        " << base64(h)
        << base64(blocks) << "\n      </DataArray>\n";
      break;
    }
    case VtiKind::AppendedRaw: {
      std::string d = samples<double>(true);
      header(d.size(), appended);
      appended += d;
      x << "      <DataArray type=\"Float64\" Name=\"hu\" format=\"appended\" offset=\"0\"/>\n";
      break;
    }
    case VtiKind::AppendedBase64: {
      std::string decoy(kMx * kMy * kMz, '\x07'), dh;
      header(decoy.size(), dh);
      std::string first = base64(dh) + base64(decoy);
      std::string d = samples<int32_t>(false), h;
      header(d.size(), h);
      appended = first + base64(h) + base64(d);
      x << "      <DataArray type=\"UInt8\" Name=\"decoy\" format=\"appended\" offset=\"0\"/>\n"
        << "      <DataArray type=\"Int32\" Name=\"hu\" format=\"appended\" offset=\"" << first.size() << "\"/>\n";
      break;
    }
  }
  x << "    </PointData>\n    <CellData>\n    </CellData>\n  </Piece>\n  </ImageData>\n";
  if (kind == VtiKind::AppendedRaw || kind == VtiKind::AppendedBase64)
    x << "  <AppendedData encoding=\"" << (kind == VtiKind::AppendedRaw ? "raw" : "base64") << "\">\n   _"
      << appended << "\n  </AppendedData>\n";
  x << "</VTKFile>\n";
  writeFile(path, x.str());
  return path;
}

#ifdef FIELDVOL_HAVE_GDCM
bool haveDicomWriter() { return true; }

namespace {

// The stored values of slices [k0, k1) (nx columns), rescaled as the writers declare
// (slope 2, intercept -1024), as the image's pixel data.
void setMarkerPixels(gdcm::Image& im, int nx, int k0, int k1) {
  std::string px;
  for (int k = k0; k < k1; ++k)
    for (int j = 0; j < kMy; ++j)
      for (int i = 0; i < nx; ++i) {
        int16_t v = int16_t((markerValue(i, j, k) + 1024) / 2);
        px.append(reinterpret_cast<const char*>(&v), 2);
      }
  gdcm::DataElement pixels(gdcm::Tag(0x7fe0, 0x0010));
  pixels.SetByteValue(px.data(), uint32_t(px.size()));
  im.SetDataElement(pixels);
}

// The SOP class and the CT modality.
void setClassAndModality(gdcm::DataSet& ds, gdcm::MediaStorage::MSType type) {
  gdcm::MediaStorage ms(type);
  gdcm::DataElement sop(gdcm::Tag(0x0008, 0x0016));
  sop.SetByteValue(ms.GetString(), uint32_t(std::strlen(ms.GetString())));
  ds.Replace(sop);
  gdcm::Attribute<0x0008, 0x0060> modality = {"CT"};
  ds.Replace(modality.GetAsDataElement());
}

}  // namespace

std::string writeMarkerDicom(const std::string& dir, const std::string& name, const MarkerGeometry& g,
                             const DicomFaults& faults) {
  gdcm::Trace::WarningOff();
  const fs::path folder = fs::path(dir) / name;
  fs::create_directories(folder);
  const std::string series = "1.2.826.0.1.3680043.2.1143.4242." + std::to_string(std::hash<std::string>()(name) % 100000);
  int file = 0;
  for (int k = kMz - 1; k >= 0; --k) {  // file names in reverse slice order
    if (k == faults.drop) continue;
    auto row = g.direction(0), col = g.direction(1);
    if (k == faults.tilt) {  // turn the row direction 1 degree towards the normal
      const double c = std::cos(M_PI / 180), s = std::sin(M_PI / 180);
      const auto n = g.direction(2);
      for (int r = 0; r < 3; ++r) row[r] = c * row[r] + s * n[r];
    }
    const int nx = k == faults.otherSize ? kMx - 1 : kMx;
    for (int copy = 0; copy < (k == faults.duplicate ? 2 : 1); ++copy) {
      gdcm::ImageWriter w;
      gdcm::Image& im = w.GetImage();
      im.SetNumberOfDimensions(2);
      im.SetDimension(0, nx);
      im.SetDimension(1, kMy);
      im.SetPixelFormat(gdcm::PixelFormat::INT16);
      im.SetPhotometricInterpretation(gdcm::PhotometricInterpretation::MONOCHROME2);
      const auto ipp = g.world(k == faults.shift ? 1.0 / g.spacing(0) : 0.0, 0, k);
      const double origin[3] = {ipp[0], ipp[1], ipp[2]};
      const double cosines[6] = {row[0], row[1], row[2], col[0], col[1], col[2]};
      for (unsigned c = 0; c < 3; ++c) im.SetOrigin(c, origin[c]);  // SetOrigin(double*) keeps 2 of a 2D image's
      im.SetDirectionCosines(cosines);
      im.SetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
      im.SetSpacing(0, g.spacing(0));
      im.SetSpacing(1, g.spacing(1));
      im.SetSpacing(2, 99);  // Slice Thickness: not the slice step, which the positions give
      im.SetIntercept(-1024);
      im.SetSlope(2);
      setMarkerPixels(im, nx, k, k + 1);
      gdcm::DataSet& ds = w.GetFile().GetDataSet();
      setClassAndModality(ds, gdcm::MediaStorage::CTImageStorage);
      gdcm::Attribute<0x0020, 0x000e> seriesUid;
      seriesUid.SetValue(series);
      ds.Replace(seriesUid.GetAsDataElement());
      gdcm::Attribute<0x0020, 0x0013> instance = {k + 1};
      ds.Replace(instance.GetAsDataElement());
      char fname[32];
      std::snprintf(fname, sizeof fname, "IM%04d.dcm", file++);
      const std::string p = (folder / fname).string();
      w.SetFileName(p.c_str());
      if (!w.Write()) throw std::runtime_error("gdcm::ImageWriter could not write " + p);
    }
  }
  return folder.string();
}
std::string writeMarkerDicomMultiFrame(const std::string& dir, const std::string& name,
                                       const MarkerGeometry& g) {
  gdcm::Trace::WarningOff();
  gdcm::ImageWriter w;
  gdcm::Image& im = w.GetImage();
  im.SetNumberOfDimensions(3);
  im.SetDimension(0, kMx);
  im.SetDimension(1, kMy);
  im.SetDimension(2, kMz);
  im.SetPixelFormat(gdcm::PixelFormat::INT16);
  im.SetPhotometricInterpretation(gdcm::PhotometricInterpretation::MONOCHROME2);
  const auto ipp = g.world(0, 0, 0);
  const auto row = g.direction(0), col = g.direction(1);
  const double cosines[6] = {row[0], row[1], row[2], col[0], col[1], col[2]};
  for (unsigned c = 0; c < 3; ++c) im.SetOrigin(c, ipp[c]);
  im.SetDirectionCosines(cosines);
  im.SetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
  for (unsigned c = 0; c < 3; ++c) im.SetSpacing(c, g.spacing(int(c)));
  im.SetIntercept(-1024);
  im.SetSlope(2);
  setMarkerPixels(im, kMx, 0, kMz);
  setClassAndModality(w.GetFile().GetDataSet(), gdcm::MediaStorage::EnhancedCTImageStorage);
  fs::create_directories(dir);
  const std::string p = (fs::path(dir) / (name + ".dcm")).string();
  w.SetFileName(p.c_str());
  if (!w.Write()) throw std::runtime_error("gdcm::ImageWriter could not write " + p);
  return p;
}
#else
bool haveDicomWriter() { return false; }
std::string writeMarkerDicomMultiFrame(const std::string&, const std::string&, const MarkerGeometry&) {
  throw std::runtime_error("built without GDCM: no DICOM writer");
}
std::string writeMarkerDicom(const std::string&, const std::string&, const MarkerGeometry&, const DicomFaults&) {
  throw std::runtime_error("built without GDCM: no DICOM writer");
}
#endif

std::vector<std::pair<std::string, std::string>> writeAllMarkerVolumes(const std::string& dir) {
  std::vector<std::pair<std::string, std::string>> out;
  fs::create_directories(dir);
  for (const std::string& gn : markerGeometries()) {
    const MarkerGeometry g = markerGeometry(gn);
    auto add = [&](const std::string& fmt, const std::string& path) { out.push_back({gn + "/" + fmt, path}); };
    add("nrrd", writeMarkerNrrd(dir, gn + "-lps", g));
    add("nrrd-ras", writeMarkerNrrd(dir, gn + "-ras", g, true));
    add("mha", writeMarkerMeta(dir, gn + "-raw", g, MetaKind::Mha));
    add("mha-zlib", writeMarkerMeta(dir, gn + "-zlib", g, MetaKind::MhaCompressed));
    add("mhd", writeMarkerMeta(dir, gn + "-mhd", g, MetaKind::MhdRaw));
    add("vti-ascii", writeMarkerVti(dir, gn + "-ascii", g, VtiKind::Ascii));
    add("vti-base64", writeMarkerVti(dir, gn + "-base64", g, VtiKind::Base64));
    add("vti-zlib", writeMarkerVti(dir, gn + "-zlib", g, VtiKind::Zlib));
    add("vti-appended-raw", writeMarkerVti(dir, gn + "-appraw", g, VtiKind::AppendedRaw));
    add("vti-appended-base64", writeMarkerVti(dir, gn + "-app64", g, VtiKind::AppendedBase64));
    if (haveDicomWriter()) add("dicom", writeMarkerDicom(dir, gn + "-dicom", g));
  }
  return out;
}

}  // namespace testsupport
