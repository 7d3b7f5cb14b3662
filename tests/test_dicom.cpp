// The DICOM reader (libfield/src/dicom_series.cpp, through GDCM): series written by
// GDCM's own writer with a fault each (a missing, duplicated, resized, tilted or
// shifted slice, two series in one folder, a slice cut short) give errors naming the
// file; stray non-DICOM files are skipped. Real files from Debian's python3-pydicom
// (data/fetch-dicom-samples.sh: a CT series, a refused unevenly spaced series, MR_small
// in three lossless compressions, one with its code stream overwritten, an RGB image,
// a file cut short) when they were fetched, else skipped with a notice. The marker
// volume's geometry and values in every format are checked in test_volume_formats.cpp.
#include "field/dense_volume.h"
#include "field/volume_file.h"

#include <gtest/gtest.h>

#include "support/marker_volume.h"
#include "support/temp_file.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

using namespace field;
using namespace testsupport;
namespace fs = std::filesystem;

namespace {

const fs::path& dir() { return sharedTempDir("dicom"); }

std::string errorOf(const std::string& path) {
  try {
    readDicom(path);
  } catch (const VolumeFileError& e) {
    return e.what();
  }
  return "(accepted)";
}

const fs::path kSamples = fs::path(FIELDVOL_SOURCE_DIR) / "data/dicom";

}  // namespace

TEST(Dicom, WithoutGdcmTheErrorSaysSo) {
  if (dicomSupported()) GTEST_SKIP() << "built with GDCM";
  EXPECT_NE(errorOf(dir().string()).find("built without DICOM support"), std::string::npos);
}

TEST(Dicom, BadSeriesAreRefusedNamingTheFiles) {
  if (!dicomSupported() || !haveDicomWriter()) GTEST_SKIP() << "built without GDCM";
  const MarkerGeometry g = markerGeometry("rotated");
  auto series = [&](const std::string& name, DicomFaults f) { return writeMarkerDicom(dir().string(), name, g, f); };
  struct Case {
    const char* name;
    int DicomFaults::*fault;
    int slice;
    const char* needle;
  };
  const Case cases[] = {
      {"drop", &DicomFaults::drop, 2, "not evenly spaced: IM0001.dcm and IM0000.dcm are 2.5 apart, the others 1.25 (a missing slice?)"},
      {"dup", &DicomFaults::duplicate, 1, "duplicated slice: IM000"},
      {"size", &DicomFaults::otherSize, 2, "6x5 pixels, but"},
      {"tilt", &DicomFaults::tilt, 1, "Image Orientation (Patient) differs"},
      {"shift", &DicomFaults::shift, 2, "off the line through the other slices"}};
  std::string m;
  for (const Case& c : cases) {
    DicomFaults f;
    f.*c.fault = c.slice;
    m = errorOf(series(c.name, f));
    EXPECT_NE(m.find(c.needle), std::string::npos) << c.name << ": " << m;
  }
  // Two series in one folder.
  const std::string two = series("two", {});
  fs::copy_file(fs::path(series("other", {})) / "IM0000.dcm", fs::path(two) / "XX.dcm");
  m = errorOf(two);
  EXPECT_NE(m.find("more than one series"), std::string::npos) << m;
  // A stray file is skipped, an empty folder refused.
  const std::string ok = series("stray", {});
  std::ofstream(fs::path(ok) / "README.txt") << "not DICOM\n";
  EXPECT_EQ(readDicom(ok).geometry.dims[2], kMz);
  fs::create_directories(dir() / "empty");
  EXPECT_NE(errorOf((dir() / "empty").string()).find("no DICOM images"), std::string::npos);
  // A slice cut short inside its pixel data: named, whatever GDCM makes of it.
  const std::string cut = series("cut", {});
  const fs::path victim = fs::path(cut) / "IM0001.dcm";
  fs::resize_file(victim, fs::file_size(victim) - 30);
  m = errorOf(cut);
  EXPECT_NE(m.find("IM0001.dcm"), std::string::npos) << m;
  // Not there at all.
  EXPECT_NE(errorOf((dir() / "nope").string()).find("no such file"), std::string::npos);
}

TEST(Dicom, TheSliceStepComesFromThePositionsNotSliceThickness) {
  if (!dicomSupported() || !haveDicomWriter()) GTEST_SKIP() << "built without GDCM";
  const MarkerGeometry g = markerGeometry("flipped");
  VolumeData v = readDicom(writeMarkerDicom(dir().string(), "step", g));
  // The writer's Slice Thickness is 99; the positions are 1.25 apart.
  const auto& a = v.geometry.axis[2];
  EXPECT_NEAR(std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]), 1.25, 1e-6);
  EXPECT_EQ(v.orientation, "LPS");
  EXPECT_EQ(v.sampleType, "int16");
  // Rescaled: the stored 2012 of the bright marker is 2 * 2012 - 1024 HU.
  EXPECT_EQ(*std::max_element(v.values.begin(), v.values.end()), 3000);
}

TEST(Dicom, AMultiFrameFileIsOneVolume) {
  if (!dicomSupported() || !haveDicomWriter()) GTEST_SKIP() << "built without GDCM";
  for (const char* name : {"plain", "rotated"}) {
    const MarkerGeometry g = markerGeometry(name);
    const std::string path = writeMarkerDicomMultiFrame(dir().string(), std::string("multi-") + name, g);
    VolumeData v = readDicom(path);
    ASSERT_EQ(v.geometry.dims, (std::array<int, 3>{kMx, kMy, kMz})) << name;
    for (int a = 0; a < 3; ++a)
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(v.geometry.axis[a][c], g.axis[a][c], 1e-6) << name << " axis " << a << " " << c;
    const auto o = g.world(0, 0, 0);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(v.geometry.origin[c], o[c], 1e-6) << name;
    // Every frame in order, rescaled to the written Hounsfield units, markers included.
    ASSERT_EQ(v.values.size(), size_t(kMx * kMy * kMz));
    for (int k = 0; k < kMz; ++k)
      for (int j = 0; j < kMy; ++j)
        for (int i = 0; i < kMx; ++i)
          ASSERT_EQ(v.values[(size_t(k) * kMy + j) * kMx + i], markerValue(i, j, k))
              << name << " " << i << " " << j << " " << k;
  }
  // A multi-frame file dropped into a folder of slices is refused, naming it (it is
  // another series).
  const MarkerGeometry g = markerGeometry("plain");
  const std::string series = writeMarkerDicom(dir().string(), "mixed", g);
  writeMarkerDicomMultiFrame(series, "extra", g);
  const std::string m = errorOf(series);
  EXPECT_NE(m.find("extra.dcm"), std::string::npos) << m;
}

TEST(Dicom, RealFilesFromDebian) {
  if (!dicomSupported()) GTEST_SKIP() << "built without GDCM";
  if (!fs::exists(kSamples / "CT5N"))
    GTEST_SKIP() << "notice: data/dicom not present (data/fetch-dicom-samples.sh, run by "
                    "scripts/install-deps.sh --test): the real DICOM files were not checked";
  // The CT series: 5 slices of 16 x 16, 2.5 mm apart, lowest at z = -1.2375.
  VolumeData ct = readDicom((kSamples / "CT5N").string());
  EXPECT_EQ(ct.geometry.dims, (std::array<int, 3>{16, 16, 5}));
  EXPECT_NEAR(ct.geometry.axis[2][2], 2.5, 1e-6);
  EXPECT_NEAR(ct.geometry.axis[0][0], 0.488281, 1e-6);
  EXPECT_NEAR(ct.geometry.origin[0], -72.2, 1e-5);
  EXPECT_NEAR(ct.geometry.origin[2], -1.2375, 1e-5);
  // Hounsfield units (intercept -1024): air and tissue, within the CT range.
  EXPECT_GE(*std::min_element(ct.values.begin(), ct.values.end()), -1024);
  EXPECT_LE(*std::max_element(ct.values.begin(), ct.values.end()), 3071);
  // Each slice of the series is that file read alone (files 3353 ... 2062 bottom up).
  const char* order[] = {"3353", "3023", "2693", "2392", "2062"};
  for (int k = 0; k < 5; ++k) {
    VolumeData s = readDicom((kSamples / "CT5N" / order[k]).string());
    ASSERT_EQ(s.values.size(), 256u);
    for (size_t i = 0; i < 256; ++i) ASSERT_EQ(ct.values[k * 256 + i], s.values[i]) << order[k] << " " << i;
  }
  // A series whose slices are not evenly spaced (-99.48, 103.02, 104.27, 105.52).
  std::string m = errorOf((kSamples / "CT2").string());
  EXPECT_NE(m.find("not evenly spaced"), std::string::npos) << m;
  // Lossless compressions decode (through GDCM) to the uncompressed values.
  VolumeData mr = readDicom((kSamples / "MR_small.dcm").string());
  EXPECT_EQ(mr.geometry.dims, (std::array<int, 3>{64, 64, 1}));
  for (const char* f : {"MR_small_RLE.dcm", "MR_small_jpeg_ls_lossless.dcm", "MR_small_jp2klossless.dcm"}) {
    VolumeData c = readDicom((kSamples / f).string());
    EXPECT_EQ(c.values, mr.values) << f;
  }
  VolumeData small = readDicom((kSamples / "CT_small.dcm").string());
  EXPECT_EQ(small.geometry.dims, (std::array<int, 3>{128, 128, 1}));
  m = errorOf((kSamples / "SC_rgb_small_odd.dcm").string());
  EXPECT_NE(m.find("photometric interpretation RGB"), std::string::npos) << m;
  // Compressed pixel data that do not decode (JPEG-LS with its code stream overwritten):
  // GDCM cannot decode them, and the file is named.
  std::string bytes = readBytes((kSamples / "MR_small_jpeg_ls_lossless.dcm").string());
  const size_t soi = bytes.find("\xff\xd8\xff\xf7");  // JPEG-LS: SOI, then SOF55
  ASSERT_NE(soi, std::string::npos);
  bytes[soi] = bytes[soi + 1] = 0;
  const fs::path bad = dir() / "bad_jpeg_ls.dcm";
  writeBytes(bad.string(), bytes);
  m = errorOf(bad.string());
  EXPECT_NE(m.find("bad_jpeg_ls.dcm: GDCM cannot"), std::string::npos) << m;
  // A real file cut short.
  fs::copy_file(kSamples / "CT_small.dcm", dir() / "ct_cut.dcm", fs::copy_options::overwrite_existing);
  fs::resize_file(dir() / "ct_cut.dcm", fs::file_size(dir() / "ct_cut.dcm") / 2);
  m = errorOf((dir() / "ct_cut.dcm").string());
  EXPECT_NE(m.find("ct_cut.dcm"), std::string::npos) << m;
}
