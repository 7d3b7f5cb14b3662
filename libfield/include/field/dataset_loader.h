// Loading datasets named in a scene (`volume("file", ...)`): the volume files of
// volume_file.h (NRRD, MetaImage, VTK ImageData, DICOM: a directory is a DICOM series)
// and raw volumes are built in; other formats (OpenVDB grids, images) register a loader for their file
// extension at start-up, so libfield itself stays free of OpenVDB and image libraries.
#pragma once
#include "field/dataset.h"
#include "field/volume_file.h"

#include <functional>
#include <string>
#include <vector>

namespace field {

struct DatasetOptions {
  Interpolation interp = Interpolation::Trilinear;
  double outside = 0.0;
  std::string grid;         // OpenVDB: the grid name ("" = density, else the first float grid);
                            // .vti: the PointData array ("" = the active, else the first)
  bool raw = false;         // a headerless raw file described by `layout`
  RawLayout layout;
  // Where a loader reports what it repaired, one line each (a .vdb grid's NaN or inf
  // voxels read as 0); nullptr: nowhere.
  std::vector<std::string>* warnings = nullptr;
};

// One dataset per component: 1 for a scalar volume, 3 for a vec3 grid.
using DatasetLoader =
    std::function<std::vector<DatasetPtr>(const std::string& path, const DatasetOptions&)>;

// `extension` in lower case with the dot (".vdb"). A later registration replaces an
// earlier one.
void registerDatasetLoader(const std::string& extension, DatasetLoader loader);
// Throws VolumeFileError naming the file and what was expected.
std::vector<DatasetPtr> loadDataset(const std::string& path, const DatasetOptions& options);

}  // namespace field
