// Reading scalar volumes from files: NRRD (attached or detached header; raw, gzip or
// ascii encoding; space directions and origin or spacings), headerless raw files
// (dimensions, sample type, endianness and spacing given by the caller), MetaImage
// (.mha / .mhd, metaimage.cpp), VTK XML ImageData (.vti, vtk_image_data.cpp) and DICOM
// (a folder holding one series, or one file, through GDCM: dicom_series.cpp), and
// readVolume, which picks the reader by the path.
//
// Every reader gives the same geometry convention (VolumeGeometry, dense_volume.h):
// sample (i, j, k) of the file's own index order is at origin + i*axis0 + j*axis1 +
// k*axis2 in one world frame, LPS (x towards the patient's left, y posterior, z
// superior; millimetres for medical sources). DICOM and MetaImage are LPS already;
// NRRD `space: right-anterior-superior` (RAS) has x and y negated, LAS y; VTK files and
// NRRD files without an anatomical space are taken as they are. Rotated (oblique)
// directions stay rotated axes; negative spacings and flipped directions are flips.
//
// Every error is a VolumeFileError whose message starts with the file name and says
// what was expected ("tooth.nrrd: 1559 bytes of data, expected 1558802 (103x94x161
// uint8)"). Sizes are checked before anything is allocated: at most 2^20 samples per
// axis and 2^32 in all, and never more than the file's data can hold.
#pragma once
#include "field/dense_volume.h"

#include <stdexcept>
#include <string>

namespace field {

struct VolumeFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Sample types: "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64",
// "uint64", "float", "double" (NRRD's spellings such as "unsigned char" or "short" are accepted too).
struct RawLayout {
  std::array<int, 3> dims{0, 0, 0};
  std::string type = "uint8";
  bool bigEndian = false;
  std::array<double, 3> spacing{1, 1, 1};
  std::array<double, 3> origin{0, 0, 0};
  size_t headerBytes = 0;  // bytes to skip at the start of the file
};

VolumeData readNrrd(const std::string& path);
VolumeData readRaw(const std::string& path, const RawLayout& layout);
// MetaImage: .mha (data in the file) or .mhd (+ the ElementDataFile it names).
VolumeData readMetaImage(const std::string& path);
// VTK XML ImageData (.vti): the PointData array named `array`, else the active one
// (Scalars=), else the first.
VolumeData readVtkImageData(const std::string& path, const std::string& array = "");
// DICOM: a directory holding one series of slices, or one (multi-frame) file. Values
// in the modality's units (Hounsfield for CT: rescale slope and intercept applied).
// Throws VolumeFileError "built without DICOM support" when GDCM was not found.
VolumeData readDicom(const std::string& path);
bool dicomSupported();

// By extension: .nrrd / .nhdr; anything else needs a RawLayout (readRaw).
bool isNrrdPath(const std::string& path);
// A path readVolume reads: .nrrd, .nhdr, .mha, .mhd, .vti, .dcm, .dicom, or a directory.
bool isVolumePath(const std::string& path);
// The reader for the path (above); throws for any other.
VolumeData readVolume(const std::string& path);
// "NRRD (.nrrd, .nhdr), MetaImage (.mha, .mhd), VTK ImageData (.vti), DICOM (a folder
// of slices, .dcm)", for messages and --help.
std::string volumeFormatsText();

// Canonical name of a sample type ("unsigned short" -> "uint16"); empty when unknown.
std::string canonicalSampleType(const std::string& type);

}  // namespace field
