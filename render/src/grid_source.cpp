// GridSource (grid_source.h): reads the file (fileio), interprets its grids
// (grid_metadata.cpp), builds the block tables and the empty-space skipping over them
// concurrently, and hands out samplers (grid_sampler.cpp) and span walkers.
#include "render/grid_source.h"

#include "fileio/vdb_checks.h"
#include "fileio/vdb_read.h"
#include "fileio/scene_axes.h"
#include "grid_source_impl.h"

#include <tbb/task_group.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace render {

GridSource::GridSource(const std::string& path, const GridSourceOptions& opt)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.path = path;
  m.fallback = opt.fallback;
  m.fallbackGeometry = opt.fallback && opt.fallbackSetsGeometry;
  m.strict = opt.strict;
  fileio::VdbContents contents = fileio::readVdbFile(path);
  openvdb::GridPtrVecPtr grids = contents.grids;
  openvdb::MetaMap::Ptr fileMeta = contents.metadata;
  if (!grids || grids->empty()) throw std::runtime_error("'" + path + "': the file holds no grids");
  // Our files are turned so Blender shows them upright (fileio/scene_axes.h): back to
  // the scene's axes, which the scene's camera and lights are given in.
  fileio::SceneAxes axes;
  m.axesRecorded = fileio::undoSceneAxes(*grids, fileMeta.get(), path, &axes);
  m.sceneUp = {axes.sceneUp().x(), axes.sceneUp().y(), axes.sceneUp().z()};
  m.infos = describeGrids(*grids);
  m.density = chooseDensityGrid(*grids, opt.gridName, path);
  m.levelSet = m.density->getGridClass() == openvdb::GRID_LEVEL_SET;
  // Who wrote it (the file's "creator", else the grid's): a hint at its up axis.
  if (fileMeta)
    if (auto c = fileMeta->getMetadata<openvdb::StringMetadata>(fileio::kMetaCreator))
      m.creator = c->value();
  if (m.creator.empty()) m.creator = m.density->getCreator();
  admitFinite(m, *m.density);
  openvdb::Vec3d vs = m.density->transform().voxelSize();
  m.voxel = std::min(vs[0], std::min(vs[1], vs[2]));
  interpretGrids(m, *grids, fileMeta, opt);
  // World bounds of the active voxels, plus one voxel for trilinear support.
  openvdb::CoordBBox bb = m.density->evalActiveVoxelBoundingBox();
  if (!bb.empty()) {
    const openvdb::math::Transform& xf = m.density->transform();
    for (int c = 0; c < 8; ++c) {
      openvdb::Vec3d ip((c & 1) ? bb.max().x() + 1.5 : bb.min().x() - 1.5,
                        (c & 2) ? bb.max().y() + 1.5 : bb.min().y() - 1.5,
                        (c & 4) ? bb.max().z() + 1.5 : bb.min().z() - 1.5);
      openvdb::Vec3d w = xf.indexToWorld(ip);
      m.box.extend({w.x(), w.y(), w.z()});
    }
  }
  // Dense block tables for the samplers (after admitFinite: the leaves are loaded) and
  // the empty-space skipping (the space where a sample may read a visible voxel: any
  // non-zero opacity; for level sets the whole band; or a visible tile), built
  // concurrently.
  tbb::task_group build;
  build.run([&m] { m.densityTable = std::make_unique<FloatTable>(m.density->tree()); });
  if (m.geometry) build.run([&m] { m.geometryTable = std::make_unique<FloatTable>(m.geometry->tree()); });
  for (int a = 0; a < kNumAttr; ++a)
    if (m.attr[a]) build.run([&m, a] { m.attrTable[a] = std::make_unique<FloatTable>(m.attr[a]->tree()); });
  for (int v = 0; v < field::kNumRayClasses; ++v)
    if (m.views[v]) build.run([&m, v] { m.viewTable[v] = std::make_unique<FloatTable>(m.views[v]->tree()); });
  if (m.color)
    build.run([&m] { m.colorTable = std::make_unique<BlockTable<openvdb::Vec3STree>>(m.color->tree()); });
  const bool lattice = m.density->transform().isLinear() && !m.levelSet;
  if (lattice) {
    build.run([&m] { m.densityRanges = std::make_unique<BlockRanges>(m.density->tree()); });
    for (int v = 0; v < field::kNumRayClasses; ++v)
      if (m.views[v])
        build.run([&m, v] { m.viewRanges[v] = std::make_unique<BlockRanges>(m.views[v]->tree()); });
  }
  if (m.density->transform().isLinear())
    build.run([&m] {
      m.dda = std::make_unique<TreeDda>(*m.density, [&m](float v) { return m.visible(v); });
    });
  build.run([&m, grids] {
    for (size_t i = 0; i < grids->size(); ++i) m.infos[i].activeVoxels = (*grids)[i]->activeVoxelCount();
  });
  build.wait();
  // One local frame with the fallback (their samples are taken at the same points).
  m.origin = m.fallback ? m.fallback->origin() : localFrameOrigin(m.box);
}

GridSource::~GridSource() = default;

std::unique_ptr<FieldSampler> GridSource::makeSampler() const {
  return makeGridSampler(*impl_, RayClass::Primary);
}
std::unique_ptr<FieldSampler> GridSource::makeSampler(RayClass c) const {
  return makeGridSampler(*impl_, c);
}
bool GridSource::hasViews() const {
  for (const auto& v : impl_->views)
    if (v) return true;
  return false;
}
Aabb GridSource::bounds() const { return impl_->box; }
dvec3 GridSource::origin() const { return impl_->origin; }
RayTreeLimits GridSource::rayTree() const {
  return impl_->fallback ? impl_->fallback->rayTree() : RayTreeLimits();
}
double GridSource::samplingDistance() const { return impl_->delta; }
double GridSource::defaultStep() const { return impl_->voxel; }
double GridSource::minCellSize() const { return impl_->voxel * 8; }
std::unique_ptr<SpanWalker> GridSource::makeSpanWalker() const {
  return impl_->dda ? impl_->dda->makeWalker() : nullptr;
}
double GridSource::occupiedFraction() const {
  return impl_->dda ? impl_->dda->occupiedFraction() : 1.0;
}
bool GridSource::cellLattice(CellLattice& out) const {
  const Impl& m = *impl_;
  if (!m.densityRanges) return false;
  const openvdb::math::Transform& xf = m.density->transform();
  // index = worldToIndex(origin + local): affine, read off at the origin and unit steps.
  const openvdb::Vec3d o(m.origin.x, m.origin.y, m.origin.z);
  const openvdb::Vec3d i0 = xf.worldToIndex(o);
  for (int c = 0; c < 3; ++c) {
    openvdb::Vec3d e(0.0);
    e[c] = 1.0;
    const openvdb::Vec3d ic = xf.worldToIndex(o + e) - i0;
    for (int r = 0; r < 3; ++r) out.A[r][c] = ic[r];
  }
  for (int r = 0; r < 3; ++r) out.b[r] = i0[r];
  return true;
}

bool GridSource::isLevelSet() const { return impl_->levelSet; }
bool GridSource::writtenByFieldvol() const { return impl_->ours; }
double GridSource::voxelSize() const { return impl_->voxel; }
const std::vector<GridInfo>& GridSource::grids() const { return impl_->infos; }
const std::vector<std::string>& GridSource::warnings() const { return impl_->warnings; }
const GridProvenance& GridSource::provenance() const { return impl_->provenance; }
FileAxesFacts GridSource::axesFacts() const {
  return {impl_->axesRecorded, impl_->sceneUp, impl_->creator};
}

bool GridSource::fillOccupancy(const dvec3& origin, const dvec3& cell, const int* n,
                               unsigned char* occ) const {
  const Impl& m = *impl_;
  const openvdb::math::Transform& xf = m.density->transform();
  auto mark = [&](const openvdb::CoordBBox& ib) {
    // World box of the index box, dilated by one voxel (trilinear support).
    Aabb w;
    for (int c = 0; c < 8; ++c) {
      openvdb::Vec3d ip((c & 1) ? ib.max().x() + 1.5 : ib.min().x() - 1.5,
                        (c & 2) ? ib.max().y() + 1.5 : ib.min().y() - 1.5,
                        (c & 4) ? ib.max().z() + 1.5 : ib.min().z() - 1.5);
      openvdb::Vec3d p = xf.indexToWorld(ip);
      w.extend({p.x(), p.y(), p.z()});
    }
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max(0, int(std::floor((w.lo[a] - origin[a]) / cell[a])));
      hi[a] = std::min(n[a] - 1, int(std::floor((w.hi[a] - origin[a]) / cell[a])));
    }
    for (int k = lo[2]; k <= hi[2]; ++k)
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (int i = lo[0]; i <= hi[0]; ++i) occ[(size_t(k) * n[1] + j) * n[0] + i] = 1;
  };
  // Leaves with a visible voxel (any non-zero opacity; for level sets the band).
  for (auto it = m.density->tree().cbeginLeaf(); it; ++it) {
    bool any = false;
    for (auto v = it->cbeginValueOn(); v && !any; ++v) any = m.visible(*v);
    if (any) mark(it->getNodeBoundingBox());
  }
  // Active tiles above the leaf level (the iterator stops above the leaves).
  auto it = m.density->tree().cbeginValueOn();
  it.setMaxDepth(openvdb::FloatTree::ValueOnCIter::LEAF_DEPTH - 1);
  for (; it; ++it) {
    if (!m.visible(*it)) continue;
    openvdb::CoordBBox bb;
    it.getBoundingBox(bb);
    mark(bb);
  }
  return true;
}

std::string GridSource::describe() const {
  std::ostringstream s;
  s << "grid '" << impl_->density->getName() << "' of " << impl_->path;
  return s.str();
}

}  // namespace render

