// The metadata of voxelize's files (file_metadata.h).
#include "file_metadata.h"

#include "fileio/grid_contract.h"
#include "reporting.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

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

namespace {

std::string num(double v) {
  if (!std::isfinite(v)) v = 0;  // JSON has no inf or NaN (scenes refuse them anyway)
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string vec(const openvdb::Vec3d& v) {
  return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]";
}

openvdb::Vec3d v3(const field::Vec3& v) { return {v.x, v.y, v.z}; }

}  // namespace

std::string viewDescription(const field::Scene& scene, const fileio::SceneAxes& axes) {
  const field::Camera& c = scene.camera;
  std::string s = "{\"camera\": {\"eye\": " + vec(axes.toFile(v3(c.eye))) +
                  ", \"look_at\": " + vec(axes.toFile(v3(c.lookAt))) +
                  ", \"up\": " + vec(axes.toFile(v3(c.up))) + ", \"fov\": " + num(c.fov) +
                  "}, \"lights\": [";
  // The renderer's default light when the scene has none (render/scene_setup.h).
  std::vector<field::Light> lights = scene.lights;
  if (lights.empty()) lights.push_back(field::Light());
  for (size_t i = 0; i < lights.size(); ++i) {
    const field::Light& l = lights[i];
    const bool point = l.kind == field::Light::Kind::Point;
    s += std::string(i ? ", " : "") + "{\"kind\": \"" + (point ? "point" : "directional") +
         "\", \"" + (point ? "position" : "direction") +
         "\": " + vec(axes.toFile(v3(point ? l.position : l.direction))) +
         ", \"color\": " + vec(v3(l.color)) + ", \"intensity\": " + num(l.intensity) + "}";
  }
  const field::RenderSettings& r = scene.render;
  s += "], \"background\": " + vec(v3(r.background)) + ", \"width\": " + std::to_string(r.width) +
       ", \"height\": " + std::to_string(r.height) + "}";
  return s;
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
