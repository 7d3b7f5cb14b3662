// vdbtools import: NRRD, raw, MetaImage and DICOM volumes written as OpenVDB grids keep
// their values, orientation (rotated and flipped axes included) and spacing (checked
// against the volume read directly, through the same dataset interface the scenes
// use), stay sparse where the scan is empty, and refuse bad input without leaving an
// output file.
#include "field/dense_volume.h"
#include "field/vdb_dataset.h"
#include "field/volume_file.h"
#include "vdbtools/import.h"

#include <gtest/gtest.h>

#include "support/marker_volume.h"
#include "support/temp_file.h"

#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <unistd.h>

namespace fs = std::filesystem;
using namespace field;

namespace {
std::string tmp(const std::string& name) { return testsupport::tempPath("import_" + name); }
}  // namespace

TEST(Import, ToothNrrdMatchesTheVolumeEverywhere) {
  const fs::path src = fs::path(FIELDVOL_SOURCE_DIR) / "data/volumes/tooth.nrrd";
  const std::string out = tmp("tooth.vdb");
  vdbtools::ImportOptions o;
  o.background = 0;
  auto res = vdbtools::importVolume(src.string(), out, o);
  EXPECT_EQ(res.dims[0], 103);
  EXPECT_EQ(res.sampleType, "uint8");
  EXPECT_EQ(res.voxelSize[0], 1.0);
  DenseVolume ref(readNrrd(src.string()), Interpolation::Trilinear);
  DatasetOptions dopt;
  auto grid = loadVdbDataset(out, dopt)[0];
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(-2, 104), uy(-2, 95), uz(-2, 162);
  for (int n = 0; n < 3000; ++n) {
    double x = ux(rng), y = uy(rng), z = uz(rng);
    ASSERT_NEAR(grid->sample(x, y, z), ref.sample(x, y, z), 1e-3) << x << " " << y << " " << z;
  }
  fs::remove(out);
}

TEST(Import, ObliqueSpacingBackgroundAndScale) {
  const std::string hdr = tmp("o.nhdr"), raw = tmp("o.raw"), out = tmp("o.vdb");
  {
    std::ofstream r(raw, std::ios::binary);
    for (int i = 0; i < 4 * 3 * 2; ++i) {
      int16_t v = int16_t(i % 5 == 0 ? -1000 : i * 10);
      r.write(reinterpret_cast<const char*>(&v), 2);
    }
    std::ofstream h(hdr);
    h << "NRRD0004\ntype: int16\ndimension: 3\nsizes: 4 3 2\nendian: little\nencoding: raw\n"
         "space directions: (0.5,0.5,0) (-0.5,0.5,0) (0,0,2)\nspace origin: (1,2,3)\n"
         "data file: " << fs::path(raw).filename().string() << "\n";
  }
  vdbtools::ImportOptions o;
  o.scale = 0.001;
  o.offset = 1;  // HU -> a density-like value: -1000 -> 0, the background
  auto res = vdbtools::importVolume(hdr, out, o);
  EXPECT_EQ(res.activeVoxels, 24u - 5u);  // the -1000 samples map to the background 0
  DenseVolume ref(readNrrd(hdr), Interpolation::Nearest);
  DatasetOptions dopt;
  dopt.interp = Interpolation::Nearest;
  auto grid = loadVdbDataset(out, dopt)[0];
  // sample (i, j, k) at origin + i*(0.5,0.5,0) + j*(-0.5,0.5,0) + k*(0,0,2)
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 4; ++i) {
        double x = 1 + 0.5 * i - 0.5 * j, y = 2 + 0.5 * i + 0.5 * j, z = 3 + 2 * k;
        EXPECT_NEAR(grid->sample(x, y, z), ref.sample(x, y, z) * 0.001 + 1, 1e-6);
      }
  fs::remove(out);
  fs::remove(hdr);
  fs::remove(raw);
}

TEST(Import, BadInputLeavesNoOutput) {
  const std::string raw = tmp("b.raw"), out = tmp("b.vdb");
  {
    std::ofstream r(raw, std::ios::binary);
    r << std::string(10, '\0');
  }
  vdbtools::ImportOptions o;
  RawLayout L;
  L.dims = {2, 2, 2};
  L.type = "int16";
  o.raw = L;
  try {
    vdbtools::importVolume(raw, out, o);
    FAIL();
  } catch (const VolumeFileError& e) {
    EXPECT_NE(std::string(e.what()).find("10 bytes, expected 16 (2x2x2 int16)"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
  EXPECT_THROW(vdbtools::importVolume(raw, "/nonexistent-dir/x.vdb", o), std::runtime_error);
  fs::remove(raw);
}

TEST(Import, RotatedAndFlippedVolumesKeepTheirGeometryInTheGridTransform) {
  // The marker volume (support/marker_volume.h) as MetaImage and DICOM: the grid
  // samples what the volume read directly samples, everywhere (the affine transform
  // carries the rotation and the mirror image), and the markers sit where the header
  // put them.
  const std::string dir = testsupport::tempPath("import_markers");
  fs::create_directories(dir);
  for (const std::string& geo : {std::string("rotated"), std::string("flipped")}) {
    const testsupport::MarkerGeometry g = testsupport::markerGeometry(geo);
    std::vector<std::string> inputs = {testsupport::writeMarkerMeta(dir, geo, g, testsupport::MetaKind::MhaCompressed)};
    if (dicomSupported()) inputs.push_back(testsupport::writeMarkerDicom(dir, geo + "-dicom", g));
    for (const std::string& in : inputs) {
      const std::string out = tmp(geo + ".vdb");
      vdbtools::ImportOptions o;
      o.background = -5000;
      vdbtools::importVolume(in, out, o);
      DatasetOptions dopt;
      auto grid = loadVdbDataset(out, dopt)[0];
      DenseVolume ref(readVolume(in), Interpolation::Trilinear, -5000);
      const auto m1 = g.world(1, 1, 1), m2 = g.world(5, 3, 2);
      EXPECT_NEAR(grid->sample(m1[0], m1[1], m1[2]), 3000, 1e-3) << in;
      EXPECT_NEAR(grid->sample(m2[0], m2[1], m2[2]), -1024, 1e-3) << in;
      double lo[3], hi[3];
      g.worldBox(0, lo, hi);
      std::mt19937 rng(5);
      std::uniform_real_distribution<double> ux(lo[0], hi[0]), uy(lo[1], hi[1]), uz(lo[2], hi[2]);
      for (int n = 0; n < 500; ++n) {
        double x = ux(rng), y = uy(rng), z = uz(rng);
        ASSERT_NEAR(grid->sample(x, y, z), ref.sample(x, y, z), 1e-2) << in << " at " << x << " " << y << " " << z;
      }
      fs::remove(out);
    }
  }
  fs::remove_all(dir);
}
