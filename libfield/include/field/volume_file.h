// Reading scalar volumes from files: NRRD (attached or detached header; raw, gzip or
// ascii encoding; space directions and origin or spacings) and headerless raw files
// (dimensions, sample type, endianness and spacing given by the caller).
//
// Every error is a VolumeFileError whose message starts with the file name and says
// what was expected ("tooth.nrrd: 1559 bytes of data, expected 1558802 (103x94x161
// uint8)").
#pragma once
#include "field/dense_volume.h"

#include <stdexcept>
#include <string>

namespace field {

struct VolumeFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Sample types: "int8", "uint8", "int16", "uint16", "int32", "uint32", "float",
// "double" (NRRD's spellings such as "unsigned char" or "short" are accepted too).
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
// By extension: .nrrd / .nhdr; anything else needs a RawLayout (readRaw).
bool isNrrdPath(const std::string& path);

// Canonical name of a sample type ("unsigned short" -> "uint16"); empty when unknown.
std::string canonicalSampleType(const std::string& type);

}  // namespace field
