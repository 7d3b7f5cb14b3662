#include "field/dense_volume.h"

#include "field/reconstruction.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace field {

const char* interpolationName(Interpolation i) {
  switch (i) {
    case Interpolation::Nearest: return "nearest";
    case Interpolation::Trilinear: return "trilinear";
    case Interpolation::Tricubic: return "tricubic";
  }
  return "?";
}

bool parseInterpolation(const std::string& s, Interpolation& out) {
  if (s == "nearest" || s == "point") out = Interpolation::Nearest;
  else if (s == "trilinear" || s == "linear") out = Interpolation::Trilinear;
  else if (s == "tricubic" || s == "cubic") out = Interpolation::Tricubic;
  else return false;
  return true;
}

DenseVolume::DenseVolume(VolumeData data, Interpolation interp, double outside)
    : data_(std::move(data)), interp_(interp), outside_(outside) {
  const auto& g = data_.geometry;
  const std::string where = data_.path.empty() ? std::string("volume") : data_.path;
  for (int k = 0; k < 3; ++k)
    if (g.dims[k] <= 0)
      throw std::invalid_argument(where + ": dimensions must be positive");
  size_t n = size_t(g.dims[0]) * g.dims[1] * g.dims[2];
  if (data_.values.size() != n) {
    std::ostringstream m;
    m << where << ": " << data_.values.size() << " samples for " << g.dims[0] << "x"
      << g.dims[1] << "x" << g.dims[2] << " = " << n;
    throw std::invalid_argument(m.str());
  }
  if (!std::isfinite(outside_)) throw std::invalid_argument(where + ": the outside value must be finite");
  // Invert the 3x3 matrix whose columns are the axes.
  const auto& A = g.axis;
  double m[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m[r][c] = A[c][r];
  double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
               m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
               m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  if (!std::isfinite(det) || std::fabs(det) < 1e-300)
    throw std::invalid_argument(where + ": the sample axes are singular (zero spacing?)");
  inv_[0][0] = (m[1][1] * m[2][2] - m[1][2] * m[2][1]) / det;
  inv_[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) / det;
  inv_[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) / det;
  inv_[1][0] = (m[1][2] * m[2][0] - m[1][0] * m[2][2]) / det;
  inv_[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) / det;
  inv_[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) / det;
  inv_[2][0] = (m[1][0] * m[2][1] - m[1][1] * m[2][0]) / det;
  inv_[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) / det;
  inv_[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) / det;

  min_ = INFINITY;
  max_ = -INFINITY;
  for (size_t i = 0; i < n; ++i) {
    float v = data_.values[i];
    if (!std::isfinite(v)) {
      long x = long(i % g.dims[0]), y = long((i / g.dims[0]) % g.dims[1]),
           z = long(i / (size_t(g.dims[0]) * g.dims[1]));
      std::ostringstream msg;
      msg << where << ": non-finite sample " << v << " at (" << x << ", " << y << ", " << z << ")";
      throw std::invalid_argument(msg.str());
    }
    min_ = std::min(min_, v);
    max_ = std::max(max_, v);
  }
  // Pyramid: level 0 has cells of 2 voxels per axis, level l of 2^(l+1).
  std::array<long, 3> pd{g.dims[0], g.dims[1], g.dims[2]};
  const std::vector<float>* srcMn = &data_.values;
  const std::vector<float>* srcMx = &data_.values;
  while (pd[0] > 1 || pd[1] > 1 || pd[2] > 1) {
    Level L;
    for (int k = 0; k < 3; ++k) L.dims[k] = (pd[k] + 1) / 2;
    size_t cells = size_t(L.dims[0]) * L.dims[1] * L.dims[2];
    L.mn.assign(cells, INFINITY);
    L.mx.assign(cells, -INFINITY);
    for (long k = 0; k < pd[2]; ++k)
      for (long j = 0; j < pd[1]; ++j)
        for (long i = 0; i < pd[0]; ++i) {
          size_t s = size_t(i) + size_t(pd[0]) * (size_t(j) + size_t(pd[1]) * size_t(k));
          size_t c = size_t(i / 2) + size_t(L.dims[0]) * (size_t(j / 2) + size_t(L.dims[1]) * size_t(k / 2));
          L.mn[c] = std::min(L.mn[c], (*srcMn)[s]);
          L.mx[c] = std::max(L.mx[c], (*srcMx)[s]);
        }
    pyramid_.push_back(std::move(L));
    srcMn = &pyramid_.back().mn;
    srcMx = &pyramid_.back().mx;
    pd = pyramid_.back().dims;
  }
}

std::string DenseVolume::describe() const {
  std::ostringstream s;
  const auto& g = data_.geometry;
  s << (data_.path.empty() ? std::string("volume") : data_.path) << " (" << g.dims[0] << "x"
    << g.dims[1] << "x" << g.dims[2];
  if (!data_.sampleType.empty()) s << " " << data_.sampleType;
  s << ", " << interpolationName(interp_) << ")";
  return s.str();
}

void DenseVolume::toIndex(double x, double y, double z, double idx[3]) const {
  const auto& o = data_.geometry.origin;
  double d[3] = {x - o[0], y - o[1], z - o[2]};
  for (int r = 0; r < 3; ++r) idx[r] = inv_[r][0] * d[0] + inv_[r][1] * d[1] + inv_[r][2] * d[2];
}

inline float DenseVolume::at(long i, long j, long k) const {
  const auto& d = data_.geometry.dims;
  if (i < 0 || j < 0 || k < 0 || i >= d[0] || j >= d[1] || k >= d[2])
    return static_cast<float>(outside_);
  return data_.values[size_t(i) + size_t(d[0]) * (size_t(j) + size_t(d[1]) * size_t(k))];
}

double DenseVolume::sample(double x, double y, double z, double* grad) const {
  if (grad) grad[0] = grad[1] = grad[2] = 0;
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) return outside_;
  double idx[3];
  toIndex(x, y, z, idx);
  const auto& d = data_.geometry.dims;
  // Far outside: the outside value (also keeps the long conversions in range).
  for (int k = 0; k < 3; ++k)
    if (!(idx[k] > -3) || !(idx[k] < d[k] + 2)) return outside_;
  double gi[3] = {0, 0, 0};  // gradient in index space
  auto fetch = [this](long i, long j, long k) { return double(at(i, j, k)); };
  double v = reconstruct(interp_, idx, fetch, grad ? gi : nullptr);
  if (grad) {
    // d/dworld = inv^T d/dindex
    for (int c = 0; c < 3; ++c)
      grad[c] = inv_[0][c] * gi[0] + inv_[1][c] * gi[1] + inv_[2][c] * gi[2];
  }
  return v;
}

void DenseVolume::sample(const float* x, const float* y, const float* z, float* out,
                         size_t n) const {
  for (size_t i = 0; i < n; ++i) out[i] = static_cast<float>(sample(double(x[i]), double(y[i]), double(z[i])));
}

void DenseVolume::minMax(const long lo[3], const long hi[3], float& mn, float& mx) const {
  mn = INFINITY;
  mx = -INFINITY;
  const auto& d = data_.geometry.dims;
  long a[3], b[3];
  for (int k = 0; k < 3; ++k) {
    a[k] = std::max(lo[k], 0L);
    b[k] = std::min(hi[k], long(d[k]) - 1);
    if (a[k] > b[k]) return;  // empty
  }
  // Coarsest useful level: at most 4 cells per axis.
  int level = -1;  // -1: the voxels themselves
  long ext = std::max({b[0] - a[0], b[1] - a[1], b[2] - a[2]}) + 1;
  while (ext > 4 && level + 1 < int(pyramid_.size())) {
    ++level;
    ext = (ext + 1) / 2 + 1;
  }
  if (level < 0) {
    for (long k = a[2]; k <= b[2]; ++k)
      for (long j = a[1]; j <= b[1]; ++j)
        for (long i = a[0]; i <= b[0]; ++i) {
          float v = data_.values[size_t(i) + size_t(d[0]) * (size_t(j) + size_t(d[1]) * size_t(k))];
          mn = std::min(mn, v);
          mx = std::max(mx, v);
        }
    return;
  }
  const Level& L = pyramid_[level];
  int sh = level + 1;
  for (long k = a[2] >> sh; k <= b[2] >> sh; ++k)
    for (long j = a[1] >> sh; j <= b[1] >> sh; ++j)
      for (long i = a[0] >> sh; i <= b[0] >> sh; ++i) {
        size_t c = size_t(i) + size_t(L.dims[0]) * (size_t(j) + size_t(L.dims[1]) * size_t(k));
        mn = std::min(mn, L.mn[c]);
        mx = std::max(mx, L.mx[c]);
      }
}

Interval DenseVolume::range(const Interval& x, const Interval& y, const Interval& z) const {
  if (!std::isfinite(x.lo) || !std::isfinite(x.hi) || !std::isfinite(y.lo) ||
      !std::isfinite(y.hi) || !std::isfinite(z.lo) || !std::isfinite(z.hi)) {
    // Unbounded boxes: anything the reconstruction can produce.
    return reconstructionRange(interp_, std::min<double>(min_, outside_),
                               std::max<double>(max_, outside_));
  }
  // Index-space box of the world box (through its 8 corners).
  double ilo[3], ihi[3];
  indexBoxOf(x, y, z, [this](double a, double b, double c, double* i) { toIndex(a, b, c, i); },
             ilo, ihi);
  const auto& d = data_.geometry.dims;
  long lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  bool touchesOutside = false;
  for (int k = 0; k < 3; ++k) {
    // Clamp first: far boxes must not overflow the conversions.
    double a = std::max(ilo[k], -4.0), b = std::min(ihi[k], double(d[k]) + 3.0);
    if (a > b) return Interval(outside_);  // entirely outside the support
    switch (interp_) {
      case Interpolation::Nearest:
        lo[k] = std::lround(a);  // lround is monotone: the sampler's own rounding
        hi[k] = std::lround(b);
        break;
      case Interpolation::Trilinear:
        lo[k] = long(std::floor(a));
        hi[k] = long(std::floor(b)) + 1;
        break;
      case Interpolation::Tricubic:
        lo[k] = long(std::floor(a)) - 1;
        hi[k] = long(std::floor(b)) + 2;
        break;
    }
    if (lo[k] < 0 || hi[k] > d[k] - 1) touchesOutside = true;
    if (hi[k] < 0 || lo[k] > d[k] - 1) return Interval(outside_);
  }
  float mn, mx;
  minMax(lo, hi, mn, mx);
  double rlo = mn, rhi = mx;
  if (touchesOutside) {
    rlo = std::min(rlo, outside_);
    rhi = std::max(rhi, outside_);
  }
  return reconstructionRange(interp_, rlo, rhi);
}

void DenseVolume::bounds(double lo[3], double hi[3]) const {
  const auto& d = data_.geometry.dims;
  double m = interp_ == Interpolation::Nearest ? 0.5 : (interp_ == Interpolation::Trilinear ? 1.0 : 2.0);
  const auto& g = data_.geometry;
  for (int k = 0; k < 3; ++k) {
    lo[k] = INFINITY;
    hi[k] = -INFINITY;
  }
  for (int c = 0; c < 8; ++c) {
    double idx[3] = {c & 1 ? d[0] - 1 + m : -m, c & 2 ? d[1] - 1 + m : -m, c & 4 ? d[2] - 1 + m : -m};
    for (int r = 0; r < 3; ++r) {
      double w = g.origin[r] + idx[0] * g.axis[0][r] + idx[1] * g.axis[1][r] + idx[2] * g.axis[2][r];
      lo[r] = std::min(lo[r], w);
      hi[r] = std::max(hi[r], w);
    }
  }
}

double DenseVolume::voxelSize() const {
  double best = INFINITY;
  for (const auto& a : data_.geometry.axis)
    best = std::min(best, std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]));
  return best;
}

}  // namespace field
