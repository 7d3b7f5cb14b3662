// Checks on grids read from a file (vdb_checks.h).
#include "fileio/vdb_checks.h"

#include <openvdb/points/PointDataGrid.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace fileio {

namespace {

bool finiteValue(float v) { return std::isfinite(v); }
bool finiteValue(const openvdb::Vec3s& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

template <class GridT>
void checkFiniteT(const GridT& grid, const std::string& path, const char* refusal) {
  using TreeT = typename GridT::TreeType;
  auto fail = [&](const openvdb::Coord& c, const typename GridT::ValueType& v) {
    std::ostringstream s;
    s << "'" << path << "': grid '" << grid.getName() << "' holds a non-finite value (" << v
      << ") at voxel (" << c.x() << ", " << c.y() << ", " << c.z() << "); " << refusal;
    throw std::runtime_error(s.str());
  };
  // In parallel: touching every buffer also loads a delay-loaded file's leaves.
  std::vector<const typename TreeT::LeafNodeType*> leaves;
  leaves.reserve(grid.tree().leafCount());
  grid.tree().getNodes(leaves);
  std::atomic<size_t> firstBad{leaves.size()};
  tbb::parallel_for(tbb::blocked_range<size_t>(0, leaves.size(), 64),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t l = r.begin(); l < r.end(); ++l) {
                        const auto* buf = leaves[l]->buffer().data();
                        bool ok = true;
                        for (openvdb::Index i = 0; i < TreeT::LeafNodeType::SIZE; ++i)
                          ok &= finiteValue(buf[i]);
                        if (ok) continue;
                        for (auto v = leaves[l]->cbeginValueOn(); v; ++v)
                          if (!finiteValue(*v)) {
                            size_t cur = firstBad.load();
                            while (l < cur && !firstBad.compare_exchange_weak(cur, l)) {
                            }
                            break;
                          }
                      }
                    });
  if (firstBad.load() < leaves.size())
    for (auto v = leaves[firstBad.load()]->cbeginValueOn(); v; ++v)
      if (!finiteValue(*v)) fail(v.getCoord(), *v);
  auto it = grid.tree().cbeginValueOn();
  it.setMaxDepth(TreeT::ValueOnCIter::LEAF_DEPTH - 1);
  for (; it; ++it)
    if (!finiteValue(*it)) fail(it.getCoord(), *it);
}

}  // namespace

bool isPointsGrid(const openvdb::GridBase& g) {
  return g.valueType().find("ptdata") != std::string::npos ||
         g.isType<openvdb::points::PointDataGrid>();
}

std::string gridList(const openvdb::GridPtrVec& grids) {
  std::ostringstream s;
  for (size_t i = 0; i < grids.size(); ++i) {
    if (i) s << ", ";
    s << "'" << grids[i]->getName() << "' (" << grids[i]->valueType() << ")";
  }
  return grids.empty() ? std::string("none") : s.str();
}

void checkFinite(const openvdb::FloatGrid& grid, const std::string& path, const char* refusal) {
  checkFiniteT(grid, path, refusal);
}
void checkFinite(const openvdb::Vec3SGrid& grid, const std::string& path, const char* refusal) {
  checkFiniteT(grid, path, refusal);
}

}  // namespace fileio
