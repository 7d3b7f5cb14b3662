// `vdbtools import`: a scalar volume (NRRD, MetaImage, VTK ImageData, DICOM, or a
// headerless raw file described on the command line) written as an OpenVDB float grid.
//
// The grid keeps the volume's geometry: its transform maps voxel (i, j, k) to the
// sample's world position (origin + i*axis0 + j*axis1 + k*axis2, in the LPS world frame
// of volume_file.h: non-cubic, rotated, oblique and flipped axes included), so `render` and Blender place it where the header says. Samples
// equal to the background (within `tolerance`) stay inactive: the grid is sparse where
// the scan is empty. Values are stored as read (Hounsfield units for CT), optionally
// mapped linearly (`scale`, `offset`) first. Written with fileio::writeVdbAtomically.
#pragma once
#include "field/volume_file.h"
#include "fileio/grid_contract.h"

#include <cstdint>
#include <optional>
#include <string>

namespace vdbtools {

struct ImportOptions {
  std::string gridName = fileio::kDensityGrid;
  std::optional<field::RawLayout> raw;  // set: a raw file with this layout
  std::string array;                    // .vti: the PointData array ("" = active or first)
  double background = 0.0;              // value of inactive voxels
  double tolerance = 0.0;               // |v - background| <= tolerance: inactive
  double scale = 1.0, offset = 0.0;     // v' = v * scale + offset, before the above
  bool half = false;                    // store as 16-bit floats
  bool fog = false;                     // mark the grid class FOG_VOLUME
};

struct ImportResult {
  std::array<int, 3> dims{0, 0, 0};
  std::string sampleType;
  uint64_t activeVoxels = 0;
  double minValue = 0, maxValue = 0;    // after the linear map
  std::array<double, 3> voxelSize{0, 0, 0};
};

// Throws field::VolumeFileError (bad input, naming the file) or std::runtime_error
// (cannot write the output).
ImportResult importVolume(const std::string& inPath, const std::string& outPath,
                          const ImportOptions& options);

}  // namespace vdbtools
