// The metadata of voxelize's files (file_metadata.h).
#include "file_metadata.h"

#include "fileio/grid_contract.h"
#include "reporting.h"

#include <string>

#ifndef FIELDVOL_VERSION
#define FIELDVOL_VERSION "unknown"
#endif

namespace voxel {

openvdb::MetaMap fileMetadata(const field::Scene& scene, double delta, int resolution,
                              double voxelSize, const double lo[3], const double hi[3]) {
  using namespace fileio;
  openvdb::MetaMap meta;
  std::string creator = std::string("fieldvol voxelize ") + FIELDVOL_VERSION;
  std::string params;
  for (auto& kv : scene.params) params += (params.empty() ? "" : " ") + kv.first + "=" + fmtDouble(kv.second);
  meta.insertMeta(kMetaCreator, openvdb::StringMetadata(creator));
  meta.insertMeta(kMetaScene, openvdb::StringMetadata(scene.path));
  meta.insertMeta(kMetaParams, openvdb::StringMetadata(params));
  for (auto& kv : scene.params)
    meta.insertMeta(kMetaParamPrefix + kv.first, openvdb::DoubleMetadata(kv.second));
  meta.insertMeta(kMetaSamplingDistance, openvdb::DoubleMetadata(delta));
  meta.insertMeta(kMetaOpacityMapping, openvdb::StringMetadata(opacityMappingDescription()));
  meta.insertMeta(kMetaMaxOpacity, openvdb::DoubleMetadata(kMaxOpacity));
  meta.insertMeta(kMetaMaxDensity, openvdb::DoubleMetadata(maxDensity(delta)));
  meta.insertMeta(kMetaResolution, openvdb::Int32Metadata(resolution));
  meta.insertMeta(kMetaVoxelSize, openvdb::DoubleMetadata(voxelSize));
  meta.insertMeta(kMetaBoundsMin, openvdb::Vec3DMetadata(openvdb::Vec3d(lo[0], lo[1], lo[2])));
  meta.insertMeta(kMetaBoundsMax, openvdb::Vec3DMetadata(openvdb::Vec3d(hi[0], hi[1], hi[2])));
  meta.insertMeta(kMetaVoxelCentres, openvdb::StringMetadata(kVoxelCentresDescription));
  return meta;
}

void stampGrids(openvdb::GridPtrVec& grids, const openvdb::MetaMap& meta) {
  const std::string creator = meta.metaValue<std::string>(fileio::kMetaCreator);
  for (auto& g : grids) {
    g->setCreator(creator);
    for (auto it = meta.beginMeta(); it != meta.endMeta(); ++it)
      if (it->first != fileio::kMetaCreator) g->insertMeta(it->first, *it->second);
  }
}

}  // namespace voxel
