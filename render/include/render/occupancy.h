// Empty-space skipping: a uniform grid of cells over the source's bounds, each marked
// occupied when the source cannot prove the opacity zero inside it (interval bounds for
// live fields, node bounds for grids). Rays walk it to jump over empty cells: an
// OccupancyWalker reports the runs of occupied cells along a ray (3D DDA).
#pragma once
#include "render/field_source.h"

#include <cstdint>
#include <vector>

namespace render {

class OccupancyGrid {
 public:
  // Cells of about `cellSize` (at most maxCells per axis); built in parallel.
  OccupancyGrid(const FieldSource& source, int maxCells = 64);
  // Bounds only, no cells (for sources that skip empty space themselves).
  struct BoundsOnly {};
  OccupancyGrid(const FieldSource& source, BoundsOnly);

  const Aabb& bounds() const { return bounds_; }
  bool occupied(const dvec3& p) const;
  // Parameter at which the ray leaves the cell containing r(t) (> t).
  double cellExit(const Ray& r, double t) const;
  double fractionOccupied() const;
  int dim(int axis) const { return n_[axis]; }

 private:
  friend class OccupancyWalker;
  bool cell(int i, int j, int k) const { return occ_[(size_t(k) * n_[1] + j) * n_[0] + i] != 0; }
  Aabb bounds_;
  int n_[3];
  dvec3 cellSize_;
  std::vector<uint8_t> occ_;
};

// The default SpanWalker: runs of occupied cells of an OccupancyGrid.
class OccupancyWalker : public SpanWalker {
 public:
  explicit OccupancyWalker(const OccupancyGrid& grid) : g_(grid) {}
  void begin(const Ray& ray, double t0, double t1) override;
  bool next(double& a, double& b) override;

 private:
  void advance();  // to the next cell along the ray
  const OccupancyGrid& g_;
  int c_[3] = {0, 0, 0}, step_[3] = {0, 0, 0};
  double tMax_[3] = {0, 0, 0}, tDelta_[3] = {0, 0, 0};
  double t_ = 0, t1_ = 0;
  bool done_ = true;
};

}  // namespace render
