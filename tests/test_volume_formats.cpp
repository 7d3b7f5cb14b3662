// The volume readers against one written volume (support/marker_volume.h): NRRD (LPS
// and RAS), MetaImage (.mha raw and compressed, .mhd + .raw), VTK ImageData (ascii,
// base64, zlib, appended raw and base64) and DICOM (a GDCM-written series), each in an
// axis-aligned, a flipped, a rotated and a sagittal geometry. Every reader must put
// every sample, the two markers included, at the world position computed from the
// header that was written, with its value; scenes' volume("...") reads them too. Bad
// input (truncated, corrupt compressed streams, absurd sizes, NaN in header numbers,
// ...) gives a VolumeFileError naming the file; DICOM's own faults are in
// test_dicom.cpp.
#include "field/dataset_loader.h"
#include "field/dense_volume.h"
#include "field/scene.h"
#include "field/volume_file.h"

#include <gtest/gtest.h>

#include "support/marker_volume.h"
#include "support/temp_file.h"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>
#include <string>

using namespace field;
using namespace testsupport;
namespace fs = std::filesystem;

namespace {

const fs::path& dir() { return sharedTempDir("formats"); }

void writeFile(const fs::path& p, const std::string& bytes) { writeBytes(p.string(), bytes); }
std::string readFile(const fs::path& p) { return readBytes(p.string()); }

// Every sample at its analytic world position, with its value; the geometry itself.
void expectMarkerVolume(const VolumeData& v, const MarkerGeometry& g, const std::string& label) {
  SCOPED_TRACE(label);
  ASSERT_EQ(v.values.size(), size_t(kMx * kMy * kMz));
  DenseVolume ds(v, Interpolation::Nearest, -12345);
  for (int k = 0; k < kMz; ++k)
    for (int j = 0; j < kMy; ++j)
      for (int i = 0; i < kMx; ++i) {
        const auto w = g.world(i, j, k);
        ASSERT_EQ(ds.sample(w[0], w[1], w[2]), markerValue(i, j, k)) << "(" << i << ", " << j << ", " << k << ")";
      }
  // The markers by value: exactly one sample each, at the right place.
  const auto m1 = g.world(1, 1, 1), m2 = g.world(5, 3, 2);
  EXPECT_EQ(ds.sample(m1[0], m1[1], m1[2]), 3000);
  EXPECT_EQ(ds.sample(m2[0], m2[1], m2[2]), -1024);
  EXPECT_EQ(std::count(v.values.begin(), v.values.end(), 3000.f), 1);
  // The world box of the samples is the analytic one (whatever the index order).
  double lo[3], hi[3];
  DenseVolume nearest(v, Interpolation::Nearest);
  nearest.bounds(lo, hi);
  double alo[3], ahi[3];
  g.worldBox(0.5, alo, ahi);  // the nearest reconstruction's support
  for (int r = 0; r < 3; ++r) {
    EXPECT_NEAR(lo[r], alo[r], 1e-6) << "axis " << r;
    EXPECT_NEAR(hi[r], ahi[r], 1e-6) << "axis " << r;
  }
}

void expectError(const std::function<void()>& read, const std::string& file, const std::string& needle) {
  try {
    read();
    ADD_FAILURE() << file << ": accepted (expected '" << needle << "')";
  } catch (const VolumeFileError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(file), std::string::npos) << m;
    EXPECT_NE(m.find(needle), std::string::npos) << m;
  }
}

}  // namespace

TEST(VolumeFormats, EveryReaderPutsTheMarkersAtTheSameWorldPositions) {
  const auto files = writeAllMarkerVolumes((dir() / "all").string());
  ASSERT_GE(files.size(), 40u);
  for (const auto& [label, path] : files) {
    const MarkerGeometry g = markerGeometry(label.substr(0, label.find('/')));
    if (label.find("dicom") != std::string::npos && !dicomSupported()) continue;
    expectMarkerVolume(readVolume(path), g, label);
  }
}

TEST(VolumeFormats, GeometryIsTheHeadersExactly) {
  const MarkerGeometry g = markerGeometry("rotated");
  for (const std::string& p :
       {writeMarkerMeta(dir().string(), "geo", g, MetaKind::Mha), writeMarkerVti(dir().string(), "geo", g, VtiKind::Zlib),
        writeMarkerNrrd(dir().string(), "geo-ras", g, true)}) {
    VolumeData v = readVolume(p);
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(v.geometry.axis[k][c], g.axis[k][c], 1e-12) << p;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(v.geometry.origin[c], g.origin[c], 1e-12) << p;
  }
  VolumeData m = readMetaImage(writeMarkerMeta(dir().string(), "orient", g, MetaKind::Mha));
  EXPECT_EQ(m.orientation, "RAI");  // recorded, not applied
  EXPECT_EQ(m.sampleType, "int16");
}

TEST(VolumeFormats, ScenesReadEveryFormat) {
  const MarkerGeometry g = markerGeometry("rotated");
  const auto m = g.world(1, 1, 1);
  std::vector<std::string> names = {writeMarkerMeta(dir().string(), "scene", g, MetaKind::MhaCompressed),
                                    writeMarkerMeta(dir().string(), "scene", g, MetaKind::MhdRaw),
                                    writeMarkerVti(dir().string(), "scene", g, VtiKind::AppendedBase64)};
  if (dicomSupported()) names.push_back(writeMarkerDicom(dir().string(), "scene-dicom", g) + "/");
  for (const std::string& p : names) {
    const std::string rel = fs::path(p).lexically_relative(dir()).string();
    Scene s = parseScene((dir() / "s.cvg").string(),
                         "field v = volume(\"" + rel + "\", interp = \"nearest\")\nobject o { opacity = v / 3000 }\n");
    EXPECT_EQ(s.dag->evalReference(s.fields.at("v"), m[0], m[1], m[2]), 3000) << p;
  }
  // .vti: `grid` names the PointData array.
  const std::string vti = writeMarkerVti(dir().string(), "named", g, VtiKind::Ascii);
  Scene s = parseScene((dir() / "s.cvg").string(), "field v = volume(\"named.vti\", grid = \"decoy\")\nobject o { opacity = v }\n");
  EXPECT_EQ(s.dag->evalReference(s.fields.at("v"), m[0], m[1], m[2]), 7);
  expectError([&] { readVtkImageData(vti, "nope"); }, "named.vti", "no PointData array 'nope' (arrays: 'decoy', 'hu')");
}

TEST(VolumeFormats, NegativeSpacingIsAFlipInScenesAndRawAlike) {
  // 2x1x1 raw uint8 (10, 20), spacing -1 along x: sample 1 at x = -1.
  writeFile(dir() / "flip.raw", std::string("\x0a\x14", 2));
  RawLayout L;
  L.dims = {2, 1, 1};
  L.spacing = {-1, 1, 1};
  DenseVolume raw(readRaw((dir() / "flip.raw").string(), L), Interpolation::Nearest);
  EXPECT_EQ(raw.sample(-1, 0, 0), 20);
  Scene s = parseScene((dir() / "s.cvg").string(),
                       "field v = volume(\"flip.raw\", dims = (2, 1, 1), spacing = (-1, 1, 1), interp = \"nearest\")\n"
                       "object o { opacity = v }\n");
  EXPECT_EQ(s.dag->evalReference(s.fields.at("v"), -1, 0, 0), 20);
  EXPECT_EQ(s.dag->evalReference(s.fields.at("v"), 0, 0, 0), 10);
  try {
    parseScene((dir() / "s.cvg").string(), "field v = volume(\"flip.raw\", dims = (2, 1, 1), spacing = (0, 1, 1))\n");
    ADD_FAILURE() << "zero spacing accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("non-zero"), std::string::npos) << e.what();
  }
  // MetaImage: a negative ElementSpacing is the same flip.
  writeFile(dir() / "neg.mha", "NDims = 3\nDimSize = 2 1 1\nElementSpacing = -1 1 1\nElementType = MET_UCHAR\n"
                               "ElementDataFile = LOCAL\n" + std::string("\x0a\x14", 2));
  DenseVolume mha(readVolume((dir() / "neg.mha").string()), Interpolation::Nearest);
  EXPECT_EQ(mha.sample(-1, 0, 0), 20);
}

TEST(VolumeFormats, MetaImageTwoDimensionsAndListAndAscii) {
  writeFile(dir() / "slice.mha", "ObjectType = Image\nNDims = 2\nDimSize = 3 2\nElementSpacing = 0.5 2\nOffset = 1 2\n"
                                 "ElementType = MET_CHAR\nElementDataFile = LOCAL\n" + std::string("\x01\x02\x03\xff\xfe\xfd", 6));
  VolumeData v = readVolume((dir() / "slice.mha").string());
  EXPECT_EQ(v.geometry.dims[2], 1);
  DenseVolume ds(v, Interpolation::Nearest);
  EXPECT_EQ(ds.sample(1 + 1.0, 2 + 2, 0), -3);  // (2, 1): byte 5 = 0xfd
  writeFile(dir() / "s0.raw", std::string("\x01\x00\x02\x00", 4));
  writeFile(dir() / "s1.raw", std::string("\x03\x00\x04\x00", 4));
  writeFile(dir() / "list.mhd", "NDims = 3\nDimSize = 2 1 2\nElementType = MET_USHORT\nElementDataFile = LIST 2D\ns0.raw\ns1.raw\n");
  VolumeData l = readVolume((dir() / "list.mhd").string());
  EXPECT_EQ(l.values, (std::vector<float>{1, 2, 3, 4}));
  writeFile(dir() / "ascii.mha", "NDims = 3\nDimSize = 2 1 1\nBinaryData = False\nElementType = MET_DOUBLE\nElementDataFile = LOCAL\n1.5 -2.5\n");
  EXPECT_EQ(readVolume((dir() / "ascii.mha").string()).values, (std::vector<float>{1.5f, -2.5f}));
  // HeaderSize -1: the data are the file's last bytes.
  writeFile(dir() / "tail.raw", "junk-header" + std::string("\x05\x06", 2));
  writeFile(dir() / "tail.mhd", "NDims = 3\nDimSize = 2 1 1\nHeaderSize = -1\nElementType = MET_UCHAR\nElementDataFile = tail.raw\n");
  EXPECT_EQ(readVolume((dir() / "tail.mhd").string()).values, (std::vector<float>{5, 6}));
}

TEST(VolumeFormats, BadMetaImageFiles) {
  const std::string head = "NDims = 3\nDimSize = 7 5 4\nElementType = MET_SHORT\n";
  auto bad = [&](const std::string& name, const std::string& text, const std::string& needle) {
    writeFile(dir() / name, text);
    expectError([&] { readVolume((dir() / name).string()); }, name, needle);
  };
  bad("trunc.mha", head + "ElementDataFile = LOCAL\n" + std::string(100, 'x'), "100 bytes of data, expected 280 (7x5x4 int16)");
  bad("huge.mha", "NDims = 3\nDimSize = 1000000 1000000 1000000\nElementType = MET_UCHAR\nElementDataFile = LOCAL\nxx",
      "more than the 4294967296 a volume may have");
  bad("toobig.mha", "NDims = 3\nDimSize = 2000000 1 1\nElementType = MET_UCHAR\nElementDataFile = LOCAL\nxx", "bad size 2000000");
  bad("nan.mha", head + "ElementSpacing = 1 nan 1\nElementDataFile = LOCAL\n", "'ElementSpacing': expected 3 finite numbers, found '1 nan 1'");
  bad("naninf.mha", head + "Offset = 0 0 inf\nElementDataFile = LOCAL\n", "'Offset'");
  bad("type.mha", "NDims = 3\nDimSize = 1 1 1\nElementType = MET_FLOAT_ARRAY\nElementDataFile = LOCAL\nxxxx", "unsupported ElementType 'MET_FLOAT_ARRAY'");
  bad("rgb.mha", head + "ElementNumberOfChannels = 3\nElementDataFile = LOCAL\n", "ElementNumberOfChannels 3: only scalar volumes");
  bad("ndims.mha", "NDims = 4\nDimSize = 1 1 1 1\nElementType = MET_UCHAR\nElementDataFile = LOCAL\nx", "NDims 4");
  bad("nodata.mha", head, "no 'ElementDataFile'");
  writeFile(dir() / "missing.mhd", head + "ElementDataFile = nowhere.raw\n");
  expectError([&] { readVolume((dir() / "missing.mhd").string()); }, "nowhere.raw", "no such file");
  bad("notz.mha", head + "CompressedData = True\nElementDataFile = LOCAL\n" + std::string(200, 'q'), "corrupt compressed data");
  bad("singular.mha", head + "TransformMatrix = 1 0 0 1 0 0 0 0 1\nElementDataFile = LOCAL\n" + std::string(280, '\0'), "singular");
  // A zlib stream cut short, and one that inflates to more than DimSize says.
  std::string full(280, '\x01'), z(compressBound(280), '\0');
  uLongf zn = z.size();
  compress2(reinterpret_cast<Bytef*>(z.data()), &zn, reinterpret_cast<const Bytef*>(full.data()), 280, 9);
  z.resize(zn);
  bad("cut.mha", head + "CompressedData = True\nElementDataFile = LOCAL\n" + z.substr(0, z.size() / 2), "truncated compressed data");
  bad("bomb.mha", "NDims = 3\nDimSize = 7 5 3\nElementType = MET_SHORT\nCompressedData = True\nElementDataFile = LOCAL\n" + z,
      "inflates to more than the expected 210 bytes");
  bad("csize.mha", head + "CompressedData = True\nCompressedDataSize = 99999\nElementDataFile = LOCAL\n" + z, "'CompressedDataSize' says 99999");
}

TEST(VolumeFormats, BadVtiFiles) {
  const MarkerGeometry g = markerGeometry("plain");
  auto variant = [&](VtiKind kind, const std::string& name) { return readFile(writeMarkerVti(dir().string(), name, g, kind)); };
  auto bad = [&](const std::string& name, const std::string& text, const std::string& needle) {
    writeFile(dir() / name, text);
    expectError([&] { readVolume((dir() / name).string()); }, name, needle);
  };
  // Truncated anywhere: never a crash, always a message naming the file.
  for (VtiKind kind : {VtiKind::Ascii, VtiKind::Base64, VtiKind::Zlib, VtiKind::AppendedRaw, VtiKind::AppendedBase64}) {
    const std::string full = variant(kind, "t");
    for (size_t cut : {size_t(0), size_t(10), full.size() / 3, full.size() / 2, full.size() - 40, full.size() - 12}) {
      writeFile(dir() / "cut.vti", full.substr(0, cut));
      try {
        readVolume((dir() / "cut.vti").string());
        // a cut inside the trailing markup may leave the data whole: then it must be right
        if (cut < full.size() / 2) ADD_FAILURE() << "cut at " << cut << " accepted";
      } catch (const VolumeFileError& e) {
        EXPECT_NE(std::string(e.what()).find("cut.vti"), std::string::npos) << e.what();
      }
    }
  }
  std::string z = variant(VtiKind::Zlib, "z");
  // Corrupt the compressed blocks (after the header in the base64 text).
  size_t at = z.find("format=\"binary\">") + 100;
  for (size_t i = at; i < at + 40; ++i) z[i] = z[i] == 'A' ? 'B' : 'A';
  bad("corrupt.vti", z, "corrupt compressed data");
  bad("poly.vti", "<VTKFile type=\"PolyData\"></VTKFile>", "only ImageData");
  bad("lz4.vti", "<VTKFile type=\"ImageData\" compressor=\"vtkLZ4DataCompressor\"></VTKFile>", "vtkLZ4DataCompressor");
  bad("huge.vti", "<VTKFile type=\"ImageData\"><ImageData WholeExtent=\"0 999999 0 999999 0 999999\"><Piece>"
                  "<PointData><DataArray type=\"UInt8\" format=\"ascii\">1</DataArray></PointData></Piece></ImageData></VTKFile>",
      "more than the 4294967296");
  bad("nan.vti", "<VTKFile type=\"ImageData\"><ImageData WholeExtent=\"0 0 0 0 0 0\" Spacing=\"1 NaN 1\"></ImageData></VTKFile>",
      "'Spacing': expected 3 finite numbers");
  bad("vec.vti", "<VTKFile type=\"ImageData\"><ImageData WholeExtent=\"0 0 0 0 0 0\"><Piece><PointData><DataArray type=\"Float32\" "
                 "NumberOfComponents=\"3\" format=\"ascii\">1 2 3</DataArray></PointData></Piece></ImageData></VTKFile>",
      "3 components");
  bad("bit.vti", "<VTKFile type=\"ImageData\"><ImageData WholeExtent=\"0 0 0 0 0 0\"><Piece><PointData><DataArray type=\"Bit\" "
                 "format=\"ascii\">1</DataArray></PointData></Piece></ImageData></VTKFile>",
      "unsupported type 'Bit'");
  bad("cells.vti", "<VTKFile type=\"ImageData\"><ImageData WholeExtent=\"0 1 0 1 0 1\"><Piece><CellData><DataArray type=\"Float32\" "
                   "format=\"ascii\">1</DataArray></CellData></Piece></ImageData></VTKFile>",
      "only CellData arrays");
  bad("few.vti", "<VTKFile type=\"ImageData\"><ImageData WholeExtent=\"0 1 0 0 0 0\"><Piece><PointData><DataArray type=\"Float32\" "
                 "format=\"ascii\">1</DataArray></PointData></Piece></ImageData></VTKFile>",
      "1 ascii values, expected 2");
  bad("xml.vti", "<VTKFile type=\"ImageData\"><ImageData WholeExtent=\"0 1 0 0 0 0></VTKFile>", "XML");
  bad("mismatch.vti", "<VTKFile type=\"ImageData\"><ImageData></Piece></VTKFile>", "does not close");
  // A header that claims more bytes than the extent holds.
  std::string b = variant(VtiKind::AppendedRaw, "hdr");
  size_t u = b.find('_', b.find("<AppendedData"));
  b[u + 1] = '\x7f';
  bad("hdr.vti", b, "its header says");
}

TEST(VolumeFormats, NrrdRasIsConvertedToLps) {
  // The same voxel, once in LPS and once in RAS: the same world point.
  writeFile(dir() / "ras.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 1 1\nspace: RAS\n"
                                "space directions: (1,0,0) (0,1,0) (0,0,1)\nspace origin: (5,6,7)\nencoding: raw\n\n" +
                                    std::string("\x01\x02", 2));
  VolumeData v = readNrrd((dir() / "ras.nrrd").string());
  EXPECT_EQ(v.geometry.origin[0], -5);
  EXPECT_EQ(v.geometry.origin[1], -6);
  EXPECT_EQ(v.geometry.origin[2], 7);
  EXPECT_EQ(v.geometry.axis[0][0], -1);  // +i is towards the right: -x in LPS
  EXPECT_EQ(v.orientation, "RAS");
  // gzip that inflates past the sizes is refused before it fills memory.
  std::string big(1000, 'x'), z(compressBound(1000), '\0');
  uLongf zn = z.size();
  compress2(reinterpret_cast<Bytef*>(z.data()), &zn, reinterpret_cast<const Bytef*>(big.data()), 1000, 9);
  z.resize(zn);
  writeFile(dir() / "bomb.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\n\n" + z);
  expectError([&] { readNrrd((dir() / "bomb.nrrd").string()); }, "bomb.nrrd", "inflates to more than the expected 8 bytes");
  writeFile(dir() / "hugeascii.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 1000000 1000000 1000\nencoding: ascii\n\n1 2 3\n");
  expectError([&] { readNrrd((dir() / "hugeascii.nrrd").string()); }, "hugeascii.nrrd", "more than the 4294967296");
}
