// diffVdbFiles (grid_diff.h): the two files read (voxelize's axes undone on each, so a
// file written with --scene-axes compares equal to one without), their grids matched by
// label, and each pair's error over the union of the active regions.
#include "vdbtools/grid_diff.h"

#include "fileio/grid_select.h"
#include "fileio/scene_axes.h"
#include "fileio/vdb_checks.h"
#include "fileio/vdb_read.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/GridTransformer.h>
#include <openvdb/tools/Interpolation.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace vdbtools {

namespace {

// Refuse to expand active tiles beyond this many voxels (a background-sized tile would
// otherwise take all memory).
constexpr openvdb::Index64 kMaxVoxels = 2000000000ull;

double absDiff(float a, float b) { return std::fabs(double(a) - double(b)); }
double absDiff(const openvdb::Vec3s& a, const openvdb::Vec3s& b) {
  double dx = double(a[0]) - b[0], dy = double(a[1]) - b[1], dz = double(a[2]) - b[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

template <class GridT>
void diffTyped(const GridT& a, const GridT& bIn, GridDiff& d) {
  const GridT* b = &bIn;
  typename GridT::Ptr resampledB;
  if (a.transform() != bIn.transform()) {
    // Trilinear resampling of B into A's index space. A copy of B with the class
    // cleared, so OpenVDB does not rebuild level sets instead of interpolating.
    typename GridT::Ptr src = bIn.deepCopy();
    src->setGridClass(openvdb::GRID_UNKNOWN);
    typename GridT::Ptr out = GridT::create(bIn.background());
    out->setTransform(a.transform().copy());
    openvdb::tools::resampleToMatch<openvdb::tools::BoxSampler>(*src, *out);
    resampledB = out;
    b = resampledB.get();
    d.resampled = true;
    d.note = "B resampled (trilinear) into A's transform";
  }
  // The union of the active regions, tiles expanded to voxels.
  openvdb::MaskGrid mask(false);
  mask.tree().topologyUnion(a.tree());
  mask.tree().topologyUnion(b->tree());
  if (mask.activeVoxelCount() > kMaxVoxels)
    throw std::runtime_error("grid '" + a.getName() + "': the union of the active regions has " +
                             std::to_string(mask.activeVoxelCount()) +
                             " voxels, too many to compare");
  mask.tree().voxelizeActiveTiles();
  auto accA = a.getConstAccessor();
  auto accB = b->getConstAccessor();
  double sum = 0, sum2 = 0, mx = 0;
  uint64_t n = 0, bad = 0;
  for (auto leaf = mask.tree().cbeginLeaf(); leaf; ++leaf)
    for (auto it = leaf->cbeginValueOn(); it; ++it) {
      const openvdb::Coord c = it.getCoord();
      double e = absDiff(accA.getValue(c), accB.getValue(c));
      if (!std::isfinite(e)) {
        ++bad;
        continue;
      }
      ++n;
      sum += e;
      sum2 += e * e;
      mx = std::max(mx, e);
    }
  d.compared = true;
  d.voxels = n + bad;
  d.nonFinite = bad;
  d.maxAbs = mx;
  d.mean = n ? sum / double(n) : 0.0;
  d.rms = n ? std::sqrt(sum2 / double(n)) : 0.0;
  if (bad) {
    if (!d.note.empty()) d.note += "; ";
    d.note += std::to_string(bad) + " non-finite differences (NaN/inf values)";
  }
}

std::string typeName(const openvdb::GridBase& g) { return g.valueType(); }

}  // namespace

GridDiffReport diffVdbFiles(const std::string& fileA, const std::string& fileB,
                            const std::string& gridName) {
  fileio::VdbContents ca = fileio::readVdbFile(fileA);
  fileio::VdbContents cb = fileio::readVdbFile(fileB);
  // Compared in the scenes' axes (fileio/scene_axes.h): the same scene voxelised with
  // and without --scene-axes is the same data.
  fileio::undoSceneAxes(*ca.grids, ca.metadata.get(), fileA);
  fileio::undoSceneAxes(*cb.grids, cb.metadata.get(), fileB);
  GridDiffReport r;
  r.fileA = fileA;
  r.fileB = fileB;
  // Grids are matched by label: the name, or NAME#K for the K-th of a repeated name
  // (fileio/grid_select.h); --grid takes any selector, applied to each file.
  struct Pair {
    std::string label;
    openvdb::GridBase::Ptr a, b;
  };
  std::vector<Pair> pairs;
  if (!gridName.empty()) {
    std::size_t ia = fileio::findGrid(*ca.grids, gridName), ib = fileio::findGrid(*cb.grids, gridName);
    if (ia >= ca.grids->size() && ib >= cb.grids->size())
      throw std::runtime_error("no grid '" + gridName + "' in '" + fileA + "' (grids: " +
                               fileio::gridList(*ca.grids) + ") or '" + fileB + "' (grids: " +
                               fileio::gridList(*cb.grids) + ")");
    pairs.push_back({gridName, ia < ca.grids->size() ? (*ca.grids)[ia] : nullptr,
                     ib < cb.grids->size() ? (*cb.grids)[ib] : nullptr});
  } else {
    auto slot = [&](const std::string& label) -> Pair& {
      for (Pair& p : pairs)
        if (p.label == label) return p;
      pairs.push_back({label, nullptr, nullptr});
      return pairs.back();
    };
    for (std::size_t i = 0; i < ca.grids->size(); ++i)
      slot(fileio::gridLabel(*ca.grids, i)).a = (*ca.grids)[i];
    for (std::size_t i = 0; i < cb.grids->size(); ++i)
      slot(fileio::gridLabel(*cb.grids, i)).b = (*cb.grids)[i];
  }
  for (const Pair& pr : pairs) {
    GridDiff d;
    d.name = pr.label;
    const openvdb::GridBase::Ptr& ga = pr.a;
    const openvdb::GridBase::Ptr& gb = pr.b;
    if (ga) d.typeA = typeName(*ga);
    if (gb) d.typeB = typeName(*gb);
    if (!ga || !gb) {
      d.note = std::string("only in ") + (ga ? "A" : "B");
    } else if ((fileio::isPointsGrid(*ga) || fileio::isPointsGrid(*gb))) {
      d.note = "points grid (no voxel data), not compared";
    } else if (d.typeA != d.typeB) {
      d.note = "value types differ (" + d.typeA + " vs " + d.typeB + "), not compared";
    } else if (auto fa = openvdb::GridBase::grid<openvdb::FloatGrid>(ga)) {
      diffTyped(*fa, *openvdb::GridBase::grid<openvdb::FloatGrid>(gb), d);
    } else if (auto va = openvdb::GridBase::grid<openvdb::Vec3SGrid>(ga)) {
      diffTyped(*va, *openvdb::GridBase::grid<openvdb::Vec3SGrid>(gb), d);
    } else {
      d.note = "unsupported value type " + d.typeA + " (float and vec3s only), not compared";
    }
    r.grids.push_back(d);
  }
  bool any = false;
  for (const auto& d : r.grids) any |= d.compared || d.typeA.empty() || d.typeB.empty();
  if (!any)
    throw std::runtime_error("nothing to compare between '" + fileA + "' and '" + fileB +
                             "': no float or vec3s grids (" +
                             (r.grids.empty() ? std::string("no grids at all")
                                              : r.grids.front().note) +
                             ")");
  return r;
}

std::string formatGridDiff(const GridDiffReport& r) {
  std::ostringstream o;
  o << "A: " << r.fileA << "\nB: " << r.fileB << "\n";
  char buf[512];
  std::snprintf(buf, sizeof buf, "%-20s %-8s %12s %12s %12s %12s\n", "grid", "type", "voxels",
                "max", "mean", "rms");
  o << buf;
  for (const GridDiff& d : r.grids) {
    std::string type = d.typeA.empty() ? d.typeB : d.typeA;
    if (d.compared)
      std::snprintf(buf, sizeof buf, "%-20s %-8s %12llu %12.6g %12.6g %12.6g", d.name.c_str(),
                    type.c_str(), (unsigned long long)d.voxels, d.maxAbs, d.mean, d.rms);
    else
      std::snprintf(buf, sizeof buf, "%-20s %-8s %12s %12s %12s %12s", d.name.c_str(),
                    type.c_str(), "-", "-", "-", "-");
    o << buf;
    if (!d.note.empty()) o << "  (" << d.note << ")";
    o << "\n";
  }
  return o.str();
}

std::vector<std::string> gridsOverTolerance(const GridDiffReport& r, double tolerance) {
  std::vector<std::string> out;
  for (const GridDiff& d : r.grids) {
    bool fail;
    if (d.compared) fail = d.rms > tolerance || d.nonFinite > 0;
    else fail = d.typeA.empty() || d.typeB.empty() || d.typeA != d.typeB;
    if (fail) out.push_back(d.name);
  }
  return out;
}

}  // namespace vdbtools
