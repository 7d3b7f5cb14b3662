// What a file's grids and metadata mean to GridSource (grid_source_impl.h): the grid
// list, the choice of the grid to render, and the grid contract (fileio/grid_contract.h)
// read back: our files carry Delta and their attribute, geometry and view grids under
// the contract's names; anything else is a third-party file rendered with vdb_render's
// absorb/scatter model.
#include "grid_source_impl.h"

#include "fileio/grid_select.h"
#include "fileio/vdb_checks.h"

#include <algorithm>
#include <stdexcept>

namespace render {

std::vector<GridInfo> describeGrids(const openvdb::GridPtrVec& grids) {
  std::vector<GridInfo> infos;
  for (const auto& g : grids) {
    GridInfo gi;
    gi.name = g->getName();
    gi.type = g->valueType();
    gi.gridClass = openvdb::GridBase::gridClassToString(g->getGridClass());
    // activeVoxels: counted by the caller, concurrently with the tables
    openvdb::Vec3d vs = g->transform().voxelSize();
    for (int k = 0; k < 3; ++k) gi.voxelSize[k] = vs[k];
    gi.cubic = g->transform().hasUniformScale();
    infos.push_back(gi);
  }
  return infos;
}

openvdb::FloatGrid::Ptr chooseDensityGrid(const openvdb::GridPtrVec& grids,
                                          const std::string& gridName, const std::string& path) {
  openvdb::GridBase::Ptr chosen;
  if (!gridName.empty()) {
    chosen = fileio::selectGrid(grids, gridName, path);
  } else {
    for (const auto& g : grids)
      if (g->getName() == fileio::kDensityGrid && g->isType<openvdb::FloatGrid>()) {
        chosen = g;
        break;
      }
    if (!chosen)
      for (const auto& g : grids)
        if (g->isType<openvdb::FloatGrid>()) {
          chosen = g;
          break;
        }
    if (!chosen) {
      bool allPoints = std::all_of(grids.begin(), grids.end(), [](const openvdb::GridBase::Ptr& g) {
        return fileio::isPointsGrid(*g);
      });
      throw std::runtime_error("'" + path + "': " +
                               (allPoints ? std::string("holds only points grids, no volume to render")
                                          : "no float grid to render; the file has " +
                                                fileio::gridList(grids)));
    }
  }
  if (fileio::isPointsGrid(*chosen))
    throw std::runtime_error("'" + path + "': grid '" + chosen->getName() +
                             "' is a points grid, not a volume");
  if (!chosen->isType<openvdb::FloatGrid>())
    throw std::runtime_error("'" + path + "': grid '" + chosen->getName() + "' holds " +
                             chosen->valueType() + " values; a density must be a float grid");
  return openvdb::gridPtrCast<openvdb::FloatGrid>(chosen);
}

void interpretGrids(GridSource::Impl& m, const openvdb::GridPtrVec& grids,
                    const openvdb::MetaMap::Ptr& fileMeta, const GridSourceOptions& opt) {
  // Our own files carry Delta.
  auto deltaMeta = m.density->getMetadata<openvdb::DoubleMetadata>(fileio::kMetaSamplingDistance);
  if (!deltaMeta && fileMeta)
    deltaMeta = fileMeta->getMetadata<openvdb::DoubleMetadata>(fileio::kMetaSamplingDistance);
  if (deltaMeta && deltaMeta->value() > 0 && !m.levelSet) {
    m.ours = true;
    m.delta = deltaMeta->value();
    // Which scene, with which params, the grids were voxelised from.
    const openvdb::MetaMap& prov = fileMeta ? *fileMeta : static_cast<const openvdb::MetaMap&>(*m.density);
    if (auto sc = prov.getMetadata<openvdb::StringMetadata>(fileio::kMetaScene)) {
      m.provenance.known = true;
      m.provenance.scene = sc->value();
      const std::string prefix = fileio::kMetaParamPrefix;
      for (auto it = prov.beginMeta(); it != prov.endMeta(); ++it)
        if (it->first.rfind(prefix, 0) == 0)
          if (auto d = std::dynamic_pointer_cast<openvdb::DoubleMetadata>(it->second))
            m.provenance.params[it->first.substr(prefix.size())] = d->value();
    }
    for (const auto& g : grids) {
      if (g->getName() == fileio::kColorGrid && g->isType<openvdb::Vec3SGrid>())
        m.color = openvdb::gridPtrCast<openvdb::Vec3SGrid>(g);
      if (g->getName() == fileio::kGeometryGrid && g->isType<openvdb::FloatGrid>())
        m.geometry = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
      for (int a = 0; a < kNumAttr; ++a)
        if (g->getName() == fileio::kShadingGrids[a] && g->isType<openvdb::FloatGrid>())
          m.attr[a] = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
      const int c = fileio::viewGridIndex(g->getName());
      if (c >= 0 && g->isType<openvdb::FloatGrid>())
        m.views[c] = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
    }
    for (const auto& v : m.views)
      if (v) admitFinite(m, *v);
    // Attribute grids feed the image too: the same treatment as the density.
    if (m.color) admitFinite(m, *m.color);
    if (m.geometry) admitFinite(m, *m.geometry);
    for (const auto& a : m.attr)
      if (a) admitFinite(m, *a);
  } else {
    m.delta = m.voxel;
    m.extinction = std::max(0.0, opt.absorb + opt.scatter);
    m.albedo = m.extinction > 0 ? float(opt.scatter / m.extinction) : 0.f;
  }
}

}  // namespace render
