// The grids of the field plan (grid_assembly.h): step 4 of the voxeliser.
#include "grid_assembly.h"

#include "attribute_apron.h"
#include "attributes.h"

#include "fileio/grid_contract.h"

#include <openvdb/tools/Morphology.h>

#include <memory>

namespace voxel {

AssembledGrids assembleGrids(const std::vector<Plan>& plans, const FloatTree::Ptr& density,
                             uint64_t densityEvals, const Geometry& geo, NanTracker& nans,
                             const Options& opt) {
  AssembledGrids out;
  auto xform = openvdb::math::Transform::createLinearTransform(geo.h);
  std::unique_ptr<MaskTree> support;
  for (const auto& p : plans) {
    GridStats gs;
    gs.name = p.name;
    openvdb::GridBase::Ptr grid;
    if (p.kind == Plan::Density) {
      auto g = openvdb::FloatGrid::create(density);
      g->setGridClass(openvdb::GRID_FOG_VOLUME);
      gs.type = "float";
      gs.evaluations = densityEvals;
      grid = g;
    } else {
      if (!support) {
        support = std::make_unique<MaskTree>(false);
        support->topologyUnion(*density);
        openvdb::tools::dilateActiveValues(*support, 1, openvdb::tools::NN_FACE_EDGE_VERTEX,
                                           openvdb::tools::PRESERVE_TILES);
      }
      const bool extrapolate = fileio::apronExtrapolated(p.name);
      if (p.kind == Plan::Color) {
        auto r = buildColorAttribute(p.spec, *support, geo, opt.tileTolerance, nans, opt);
        if (extrapolate) extrapolateApron(*r.tree, *density);
        auto g = openvdb::Vec3SGrid::create(r.tree);
        g->setVectorType(openvdb::VEC_INVARIANT);
        gs.type = "vec3s";
        gs.evaluations = r.evaluations;
        out.intervals += r.intervals;
        grid = g;
      } else {
        auto r = buildFloatAttribute(p.spec, *support, geo, opt.tileTolerance, nans, opt);
        if (extrapolate) extrapolateApron(*r.tree, *density);
        auto g = openvdb::FloatGrid::create(r.tree);
        gs.type = "float";
        gs.evaluations = r.evaluations;
        out.intervals += r.intervals;
        grid = g;
      }
      grid->insertMeta(fileio::kMetaAttributeApron,
                       openvdb::StringMetadata(extrapolate ? fileio::kApronExtrapolated
                                                           : fileio::kApronField));
    }
    grid->setName(p.name);
    grid->setTransform(xform);
    grid->setSaveFloatAsHalf(opt.half);
    gs.activeVoxels = grid->activeVoxelCount();
    gs.memoryBytes = grid->memUsage();
    grid->apply<openvdb::GridTypes>([&](auto& g) {
      gs.activeTiles = g.tree().activeTileCount();
      gs.leaves = g.tree().leafCount();
    });
    out.grids.push_back(grid);
    out.stats.push_back(gs);
  }
  return out;
}

}  // namespace voxel
