// Test support: one small volume with asymmetric markers, written in every format the
// volume readers take (NRRD, MetaImage .mha raw / compressed, .mhd + .raw, VTK
// ImageData ascii / base64 / zlib / appended raw / appended base64, a DICOM series and a
// multi-frame DICOM file through GDCM's own writer), in four geometries (axis-aligned,
// flipped, rotated, sagittal).
// Values and world positions are known analytically, so each reader is checked against
// what was written, not against another reader. No OpenVDB. Built into the test
// library fieldvol_test_volumes (tests/CMakeLists.txt), also used by the CLI checks
// through fieldvol_write_volumes.
#pragma once
#include <array>
#include <string>
#include <vector>

namespace testsupport {

// 7 x 5 x 4 samples; value(i, j, k) = 2 (i + 7 j + 35 k) - 1000 (all different, as
// Hounsfield units), except the markers: 3000 at (1, 1, 1), -1024 at (5, 3, 2).
constexpr int kMx = 7, kMy = 5, kMz = 4;
double markerValue(int i, int j, int k);

struct MarkerGeometry {
  std::string name;  // "plain", "flipped", "rotated", "sagittal"
  std::array<double, 3> origin{10, -20, 30};
  // axis[k]: the world step of index k (spacing times direction), in LPS.
  std::array<std::array<double, 3>, 3> axis{};
  std::array<double, 3> world(double i, double j, double k) const;
  // The world box of the index box [-pad, n - 1 + pad] per axis (pad 0.5: the extent
  // of the voxels, as `vdbtools info` reports it and nearest reconstruction supports).
  void worldBox(double pad, double lo[3], double hi[3]) const;
  double spacing(int k) const;                    // |axis[k]|
  std::array<double, 3> direction(int k) const;   // axis[k] / |axis[k]|
};
// "plain": spacing (0.5, 0.75, 1.25) along +x, +y, +z; "flipped": the x axis reversed
// (left-handed index axes); "rotated": the plain axes turned 30 degrees about
// (1, 2, 2) / 3; "sagittal": rows along +y, columns down -z, slices along +x (the DICOM
// slice normal is -x, and every slice has the same z).
MarkerGeometry markerGeometry(const std::string& name);
const std::vector<std::string>& markerGeometries();

// Writers: each writes into dir and returns the path to read (a file, or the folder
// of a DICOM series). `name` is the file's stem.
std::string writeMarkerNrrd(const std::string& dir, const std::string& name, const MarkerGeometry& g,
                            bool ras = false);
enum class MetaKind { Mha, MhaCompressed, MhdRaw };
std::string writeMarkerMeta(const std::string& dir, const std::string& name, const MarkerGeometry& g,
                            MetaKind kind);
enum class VtiKind { Ascii, Base64, Zlib, AppendedRaw, AppendedBase64 };
std::string writeMarkerVti(const std::string& dir, const std::string& name, const MarkerGeometry& g,
                           VtiKind kind);
// The series as one file per slice (file names in reverse slice order, so the reader
// must sort by position), rescale slope 2, intercept -1024, Slice Thickness 99 (not
// the step). Faults, each the index of the slice it applies to (-1: none): `drop`
// leaves it out, `duplicate` writes it twice, `otherSize` with one column fewer,
// `tilt` with its orientation turned 1 degree, `shift` moved 1 along the row direction.
struct DicomFaults {
  int drop = -1, duplicate = -1, otherSize = -1, tilt = -1, shift = -1;
};
bool haveDicomWriter();
// The whole volume as one multi-frame file (Enhanced CT Image Storage: GDCM writes the
// position, orientation and spacing as functional groups; the same rescale), written
// as `name`.dcm in dir.
std::string writeMarkerDicomMultiFrame(const std::string& dir, const std::string& name,
                                       const MarkerGeometry& g);
std::string writeMarkerDicom(const std::string& dir, const std::string& name, const MarkerGeometry& g,
                             const DicomFaults& faults = {});

// Every variant (format x geometry) written into dir: (label, path) pairs.
std::vector<std::pair<std::string, std::string>> writeAllMarkerVolumes(const std::string& dir);

}  // namespace testsupport
