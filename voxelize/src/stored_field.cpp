// A stored scene field's grid (stored_field.h): step 4 of the voxeliser for
// --store-fields.
#include "stored_field.h"

#include "build.h"
#include "density_topology.h"
#include "density_values.h"

namespace voxel {

StoredFieldGrid buildStoredField(const std::string& name, const ProgPtr& field,
                                 const Geometry& geo, uint64_t maxLeaves, NanTracker& nans,
                                 const Options& opt, const PartPlan* part) {
  StoredFieldGrid out;
  // Tiles where the field is constant within the tile tolerance (in its own units);
  // delta is unused by the raw values.
  DensityBuilder db{geo, 1.0, opt.tileTolerance, maxLeaves};
  db.raw = true;
  DensityCollect dc;
  if (part && part->active()) {
    dc = db.top(field);
    db.runTasks(dc, part);
  } else {
    dc = db.run(field);
  }
  if (db.aborted.load())
    throw MemoryLimitError("--store-fields " + name + ": the field needs more than " +
                           std::to_string(maxLeaves) + " leaves, over the memory limit "
                           "(--max-memory); give a smaller --res");
  DensityValues v = fillDensity(dc, geo, 1.0, nans, opt, name.c_str());
  out.tree = v.tree;
  out.evaluations = v.evaluations;
  out.intervals = dc.intervals + v.intervals;
  openvdb::CoordBBox bb;
  if (out.tree->evalActiveVoxelBoundingBox(bb)) {
    static const char* kAxis[3] = {"x", "y", "z"};
    std::string faces;
    for (int d = 0; d < 3; ++d) {
      if (bb.min()[d] <= geo.imin[d]) faces += std::string(faces.empty() ? "" : ", ") + "low " + kAxis[d];
      if (bb.max()[d] >= geo.imax[d]) faces += std::string(faces.empty() ? "" : ", ") + "high " + kAxis[d];
    }
    if (!faces.empty())
      out.edgeWarning = "stored field '" + name + "' is not 0 on the bounds' faces (" + faces +
                        "): beyond them its grid reads 0, a step where the field goes on; "
                        "give larger --bounds";
  }
  return out;
}

}  // namespace voxel
