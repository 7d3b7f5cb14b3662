// The grids of the field plan (grid_assembly.h): step 4 of the voxeliser.
#include "grid_assembly.h"

#include "attribute_apron.h"
#include "attributes.h"
#include "brick_copy.h"
#include "stored_field.h"

#include "fileio/grid_contract.h"

#include <openvdb/tools/Morphology.h>

#include <algorithm>
#include <memory>

namespace voxel {

void countGrid(const openvdb::GridBase& grid, GridStats& gs) {
  gs.activeVoxels = grid.activeVoxelCount();
  gs.memoryBytes = grid.memUsage();
  grid.apply<openvdb::GridTypes>([&](const auto& g) {
    gs.activeTiles = g.tree().activeTileCount();
    gs.leaves = g.tree().leafCount();
  });
}

AssembledGrids assembleGrids(const std::vector<Plan>& plans, const FloatTree::Ptr& density,
                             uint64_t densityEvals, const Geometry& geo, NanTracker& nans,
                             const Options& opt, const PartPlan& part, uint64_t maxLeaves) {
  AssembledGrids out;
  auto xform = openvdb::math::Transform::createLinearTransform(geo.h);
  MaskTree::Ptr support;
  const auto own = [&](const Coord& brick) { return part.ownsBrick(brick); };
  if (part.active()) out.density = copyOfBricks(*density, own);
  const FloatTree::Ptr& ownDensity = part.active() ? out.density : density;
  std::vector<Plan> all = plans;
  if (part.active() &&
      std::none_of(plans.begin(), plans.end(), [](const Plan& p) { return p.kind == Plan::Density; })) {
    Plan hidden;
    hidden.kind = Plan::Density;
    hidden.name = fileio::kPartDensityGrid;
    all.push_back(hidden);
  }
  for (const auto& p : all) {
    GridStats gs;
    gs.name = p.name;
    openvdb::GridBase::Ptr grid;
    if (p.kind == Plan::Density) {
      auto g = openvdb::FloatGrid::create(ownDensity);
      g->setGridClass(openvdb::GRID_FOG_VOLUME);
      gs.type = "float";
      gs.evaluations = densityEvals;
      grid = g;
    } else if (p.stored) {
      StoredFieldGrid r = buildStoredField(p.name, p.spec.progs[0], geo, maxLeaves, nans, opt, &part);
      // A part keeps its bricks' nodes (it evaluated them and their halo only).
      auto g = openvdb::FloatGrid::create(part.active() ? copyOfBricks(*r.tree, own) : r.tree);
      gs.type = "float";
      gs.evaluations = r.evaluations;
      out.intervals += r.intervals;
      if (!r.edgeWarning.empty()) out.warnings.push_back(r.edgeWarning);
      g->insertMeta(fileio::kMetaStoredField, openvdb::StringMetadata(p.name));
      grid = g;
    } else {
      if (!support) {
        support = std::make_shared<MaskTree>(false);
        support->topologyUnion(*density);
        openvdb::tools::dilateActiveValues(*support, 1, openvdb::tools::NN_FACE_EDGE_VERTEX,
                                           openvdb::tools::PRESERVE_TILES);
        if (part.active()) support = copyOfBricks(*support, own);
      }
      const bool extrapolate = fileio::apronExtrapolated(p.name);
      const bool apronHere = extrapolate && !part.active();  // a part's: at the merge
      if (p.kind == Plan::Color) {
        auto r = buildColorAttribute(p.spec, *support, geo, opt.tileTolerance, nans, opt,
                                     extrapolate ? density.get() : nullptr);
        if (apronHere) extrapolateApron(*r.tree, *density);
        auto g = openvdb::Vec3SGrid::create(r.tree);
        g->setVectorType(openvdb::VEC_INVARIANT);
        gs.type = "vec3s";
        gs.evaluations = r.evaluations;
        out.intervals += r.intervals;
        grid = g;
      } else {
        auto r = buildFloatAttribute(p.spec, *support, geo, opt.tileTolerance, nans, opt,
                                     extrapolate ? density.get() : nullptr);
        if (apronHere) extrapolateApron(*r.tree, *density);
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
    countGrid(*grid, gs);
    out.grids.push_back(grid);
    out.stats.push_back(gs);
  }
  return out;
}

}  // namespace voxel
