// Empty-space skipping: a uniform grid of cells over the source's bounds, each marked
// occupied when the source cannot prove the opacity zero inside it (interval bounds for
// live fields, node bounds for grids). Rays walk it to jump over empty cells.
#pragma once
#include "render/field_source.h"

#include <cstdint>
#include <vector>

namespace render {

class OccupancyGrid {
 public:
  // Cells of about `cellSize` (at most maxCells per axis); built in parallel.
  OccupancyGrid(const FieldSource& source, int maxCells = 64);

  const Aabb& bounds() const { return bounds_; }
  bool occupied(const dvec3& p) const;
  // Parameter at which the ray leaves the cell containing r(t) (> t).
  double cellExit(const Ray& r, double t) const;
  double fractionOccupied() const;
  int dim(int axis) const { return n_[axis]; }

 private:
  bool cell(int i, int j, int k) const { return occ_[(size_t(k) * n_[1] + j) * n_[0] + i] != 0; }
  Aabb bounds_;
  int n_[3];
  dvec3 cellSize_;
  std::vector<uint8_t> occ_;
};

}  // namespace render
