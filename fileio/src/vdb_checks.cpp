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

template <class GridT>
NonFinite zeroNonFiniteT(GridT& grid) {
  using TreeT = typename GridT::TreeType;
  using ValueT = typename GridT::ValueType;
  const ValueT zero = openvdb::zeroVal<ValueT>();
  std::vector<typename TreeT::LeafNodeType*> leaves;
  leaves.reserve(grid.tree().leafCount());
  grid.tree().getNodes(leaves);
  // With a non-finite background, the inactive values that are copies of it are cleared
  // but not counted (they are one value, reported once).
  const bool badBackground = !finiteValue(grid.tree().background());
  std::vector<uint64_t> counts(leaves.size(), 0);
  std::vector<openvdb::Index> firstOffset(leaves.size(), 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, leaves.size(), 64),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t l = r.begin(); l < r.end(); ++l) {
                        auto* buf = leaves[l]->buffer().data();
                        for (openvdb::Index i = 0; i < TreeT::LeafNodeType::SIZE; ++i)
                          if (!finiteValue(buf[i])) {
                            buf[i] = zero;
                            if (badBackground && !leaves[l]->isValueOn(i)) continue;
                            if (counts[l]++ == 0) firstOffset[l] = i;
                          }
                      }
                    });
  NonFinite out;
  for (size_t l = 0; l < leaves.size(); ++l)
    if (counts[l]) {
      if (out.count == 0) out.first = leaves[l]->offsetToGlobalCoord(firstOffset[l]);
      out.count += counts[l];
    }
  // Tiles (above the leaves), active or not; the iterator stops above the leaves.
  auto it = grid.tree().beginValueAll();
  it.setMaxDepth(TreeT::ValueAllIter::LEAF_DEPTH - 1);
  for (; it; ++it) {
    if (!finiteValue(*it)) {
      it.setValue(zero);
      if (badBackground && !it.isValueOn()) continue;
      if (out.count == 0) out.first = it.getCoord();
      ++out.count;
    }
  }
  if (badBackground) {
    grid.tree().root().setBackground(zero, /*updateChildNodes=*/false);  // copies cleared above
    out.background = true;
  }
  return out;
}

}  // namespace

std::string NonFinite::describe(const std::string& path, const std::string& grid) const {
  std::ostringstream s;
  s << "'" << path << "': grid '" << grid << "' holds ";
  if (count)
    s << count << " non-finite value" << (count == 1 ? "" : "s") << " (NaN or inf; the first at voxel ("
      << first.x() << ", " << first.y() << ", " << first.z() << "))" << (background ? " and" : "");
  if (background) s << " a non-finite background";
  s << ", read as 0";
  return s.str();
}

NonFinite zeroNonFinite(openvdb::FloatGrid& grid) { return zeroNonFiniteT(grid); }
NonFinite zeroNonFinite(openvdb::Vec3SGrid& grid) { return zeroNonFiniteT(grid); }

bool isPointsGrid(const openvdb::GridBase& g) {
  return g.valueType().find("ptdata") != std::string::npos ||
         g.isType<openvdb::points::PointDataGrid>();
}

void checkFinite(const openvdb::FloatGrid& grid, const std::string& path, const char* refusal) {
  checkFiniteT(grid, path, refusal);
}
void checkFinite(const openvdb::Vec3SGrid& grid, const std::string& path, const char* refusal) {
  checkFiniteT(grid, path, refusal);
}

}  // namespace fileio
