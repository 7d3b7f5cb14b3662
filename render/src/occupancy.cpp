#include "render/occupancy.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace render {

dvec3 localFrameOrigin(const Aabb& b) {
  if (b.empty()) return dvec3(0);
  dvec3 c = b.center(), e = b.size();
  double longest = std::max(e.x, std::max(e.y, e.z));
  double far = std::max(std::fabs(c.x), std::max(std::fabs(c.y), std::fabs(c.z)));
  return far > 16 * longest ? c : dvec3(0);
}

OccupancyGrid::OccupancyGrid(const FieldSource& source, int maxCells) {
  bounds_ = source.bounds();
  if (bounds_.empty()) {
    n_[0] = n_[1] = n_[2] = 0;
    return;
  }
  dvec3 ext = bounds_.size();
  double longest = std::max(ext.x, std::max(ext.y, ext.z));
  double cs = std::max(longest / maxCells, source.minCellSize());
  if (!(cs > 0)) cs = 1;
  for (int a = 0; a < 3; ++a) {
    n_[a] = std::max(1, std::min(maxCells, int(std::ceil(ext[a] / cs - 1e-9))));
    cellSize_[a] = ext[a] > 0 ? ext[a] / n_[a] : 1.0;
  }
  occ_.assign(size_t(n_[0]) * n_[1] * n_[2], 0);
  if (source.fillOccupancy(bounds_.lo, cellSize_, n_, occ_.data())) return;
  tbb::enumerable_thread_specific<std::unique_ptr<FieldSampler>> samplers(
      [&] { return source.makeSampler(); });
  // Coarse blocks of 4^3 cells first: an empty block needs no per-cell evaluation.
  const int B = 4;
  int nb[3] = {(n_[0] + B - 1) / B, (n_[1] + B - 1) / B, (n_[2] + B - 1) / B};
  tbb::parallel_for(0, nb[0] * nb[1] * nb[2], [&](int idx) {
    FieldSampler& s = *samplers.local();
    int bi = idx % nb[0], bj = (idx / nb[0]) % nb[1], bk = idx / (nb[0] * nb[1]);
    int i0 = bi * B, j0 = bj * B, k0 = bk * B;
    int i1 = std::min(n_[0], i0 + B), j1 = std::min(n_[1], j0 + B), k1 = std::min(n_[2], k0 + B);
    auto box = [&](int a0, int b0, int c0, int a1, int b1, int c1) {
      Aabb b;
      b.lo = bounds_.lo + dvec3(a0, b0, c0) * cellSize_;
      b.hi = bounds_.lo + dvec3(a1, b1, c1) * cellSize_;
      return b;
    };
    if (!(s.maxOpacity(box(i0, j0, k0, i1, j1, k1)) > 0)) return;
    for (int k = k0; k < k1; ++k)
      for (int j = j0; j < j1; ++j)
        for (int i = i0; i < i1; ++i)
          if (s.maxOpacity(box(i, j, k, i + 1, j + 1, k + 1)) > 0)
            occ_[(size_t(k) * n_[1] + j) * n_[0] + i] = 1;
  });
}

OccupancyGrid::OccupancyGrid(const FieldSource& source, BoundsOnly) {
  bounds_ = source.bounds();
  n_[0] = n_[1] = n_[2] = 0;
}

void OccupancyWalker::begin(const Ray& r, double t0, double t1) {
  t_ = t0;
  t1_ = t1;
  done_ = g_.occ_.empty() || !(t0 < t1);
  if (done_) return;
  dvec3 p = r.origin + t0 * r.dir;
  for (int a = 0; a < 3; ++a) {
    double cs = g_.cellSize_[a], d = r.dir[a];
    double u = (p[a] - g_.bounds_.lo[a]) / cs;
    c_[a] = std::min(g_.n_[a] - 1, std::max(0, int(std::floor(u))));
    if (d == 0) {
      step_[a] = 0;
      tMax_[a] = tDelta_[a] = std::numeric_limits<double>::infinity();
      continue;
    }
    step_[a] = d > 0 ? 1 : -1;
    double face = g_.bounds_.lo[a] + (d > 0 ? c_[a] + 1 : c_[a]) * cs;
    tMax_[a] = std::max(t0, (face - r.origin[a]) / d);
    tDelta_[a] = cs / std::fabs(d);
  }
}

void OccupancyWalker::advance() {
  int a = tMax_[0] < tMax_[1] ? (tMax_[0] < tMax_[2] ? 0 : 2) : (tMax_[1] < tMax_[2] ? 1 : 2);
  t_ = tMax_[a];
  c_[a] += step_[a];
  tMax_[a] += tDelta_[a];
  if (c_[a] < 0 || c_[a] >= g_.n_[a] || !(t_ < t1_)) done_ = true;
}

bool OccupancyWalker::next(double& a, double& b) {
  while (!done_ && !g_.cell(c_[0], c_[1], c_[2])) advance();
  if (done_) return false;
  a = t_;
  while (!done_ && g_.cell(c_[0], c_[1], c_[2])) advance();
  b = std::min(t_, t1_);
  return true;
}

bool OccupancyGrid::occupied(const dvec3& p) const {
  if (occ_.empty()) return false;
  int c[3];
  for (int a = 0; a < 3; ++a) {
    double u = (p[a] - bounds_.lo[a]) / cellSize_[a];
    if (u < 0 || u > n_[a]) return false;
    c[a] = std::min(n_[a] - 1, int(u));
  }
  return cell(c[0], c[1], c[2]);
}

double OccupancyGrid::cellExit(const Ray& r, double t) const {
  dvec3 p = r.origin + t * r.dir;
  double exit = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    double d = r.dir[a];
    if (d == 0) continue;
    double u = (p[a] - bounds_.lo[a]) / cellSize_[a];
    double c = std::floor(u);
    double boundary = bounds_.lo[a] + (d > 0 ? c + 1 : c) * cellSize_[a];
    if (d < 0 && boundary >= p[a]) boundary -= cellSize_[a];  // exactly on a face
    double te = t + (boundary - p[a]) / d;
    exit = std::min(exit, te);
  }
  // Never stall: move at least a tiny amount past t.
  return std::max(exit, t + 1e-9 * (1 + std::fabs(t)));
}

double OccupancyGrid::fractionOccupied() const {
  if (occ_.empty()) return 0;
  size_t n = 0;
  for (uint8_t v : occ_) n += v;
  return double(n) / occ_.size();
}

}  // namespace render
