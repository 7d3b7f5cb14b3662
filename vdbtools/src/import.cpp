// vdbtools import (import.h): a volume file read by libfield, written as a float grid
// whose affine transform is the volume's index-to-world map.
#include "vdbtools/import.h"

#include "fileio/output_path.h"
#include "fileio/vdb_write.h"

#include <openvdb/openvdb.h>

#include <algorithm>
#include <cmath>

namespace vdbtools {

ImportResult importVolume(const std::string& inPath, const std::string& outPath,
                          const ImportOptions& o) {
  fileio::checkVdbWritable(outPath);  // before reading a large file
  fileio::checkNotAnInput(outPath, {inPath});
  field::VolumeData v = o.raw ? field::readRaw(inPath, *o.raw)
                       : !o.array.empty() ? field::readVtkImageData(inPath, o.array)
                                          : field::readVolume(inPath);
  if (!std::isfinite(o.scale) || !std::isfinite(o.offset) || !std::isfinite(o.background) ||
      !(o.tolerance >= 0))
    throw field::VolumeFileError(inPath + ": --scale, --offset and --background must be finite "
                                 "and --tolerance non-negative");
  openvdb::initialize();
  const auto& g = v.geometry;
  // index -> world as a row-vector affine matrix: p = [i j k 1] M.
  openvdb::math::Mat4d m = openvdb::math::Mat4d::identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = g.axis[r][c];
  for (int c = 0; c < 3; ++c) m(3, c) = g.origin[c];
  if (std::fabs(m.det()) < 1e-300)
    throw field::VolumeFileError(inPath + ": the sample axes are singular (zero spacing?)");
  auto grid = openvdb::FloatGrid::create(static_cast<float>(o.background));
  grid->setName(o.gridName);
  grid->setTransform(openvdb::math::Transform::createLinearTransform(m));
  ImportResult res;
  res.dims = g.dims;
  res.sampleType = v.sampleType;
  res.minValue = INFINITY;
  res.maxValue = -INFINITY;
  {
    auto acc = grid->getAccessor();
    size_t n = 0;
    for (int k = 0; k < g.dims[2]; ++k)
      for (int j = 0; j < g.dims[1]; ++j)
        for (int i = 0; i < g.dims[0]; ++i, ++n) {
          double val = double(v.values[n]) * o.scale + o.offset;
          res.minValue = std::min(res.minValue, val);
          res.maxValue = std::max(res.maxValue, val);
          if (std::fabs(val - o.background) <= o.tolerance) continue;
          acc.setValue(openvdb::Coord(i, j, k), static_cast<float>(val));
        }
  }
  grid->pruneGrid(0.0f);  // constant leaves become tiles
  res.activeVoxels = grid->activeVoxelCount();
  openvdb::Vec3d vs = grid->voxelSize();
  res.voxelSize = {vs[0], vs[1], vs[2]};
  grid->setGridClass(o.fog ? openvdb::GRID_FOG_VOLUME : openvdb::GRID_UNKNOWN);
  grid->setSaveFloatAsHalf(o.half);
  grid->insertMeta("source_file", openvdb::StringMetadata(inPath));
  grid->insertMeta("source_sample_type", openvdb::StringMetadata(v.sampleType));
  if (!v.orientation.empty())  // as the file said it; the transform is in LPS already
    grid->insertMeta("source_orientation", openvdb::StringMetadata(v.orientation));
  if (o.scale != 1.0 || o.offset != 0.0) {
    grid->insertMeta("value_scale", openvdb::DoubleMetadata(o.scale));
    grid->insertMeta("value_offset", openvdb::DoubleMetadata(o.offset));
  }
  openvdb::MetaMap meta;
  meta.insertMeta("creator", openvdb::StringMetadata("fieldvol vdbtools import"));
  fileio::writeVdbAtomically(openvdb::GridPtrVec{grid}, meta, outPath);
  return res;
}

}  // namespace vdbtools
