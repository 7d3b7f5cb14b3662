// The light cache of the integrator (private to librender): transmittance towards one
// light on a lattice over the bounds, filled lazily and shared by every thread. Values
// are stored as T + 1 in 32-bit slots (0: not computed yet), written with relaxed
// atomics: two threads that race on a vertex store the same value, and every sample,
// the one that computed a vertex included, reads the stored value, so images do not
// depend on thread timing.
#pragma once
#include "fileio/page_buffer.h"
#include "render/geometry.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>

namespace render {

// Cached transmittance towards one light on a lattice over the bounds, filled lazily:
// a vertex's shadow ray is marched the first time a shaded sample needs it, then the
// transmittance at any point is the trilinear interpolation of its cell's 8 vertices.
// Rays are shared by every sample (and every pixel sample) near a vertex instead of one
// shadow ray per sample.
class LightCache {
 public:
  LightCache(const Aabb& b, double spacing, size_t maxVertices) : origin_(b.lo) {
    dvec3 ext = b.size();
    double h = spacing;
    for (;;) {
      size_t total = 1;
      for (int a = 0; a < 3; ++a) {
        n_[a] = std::max(2, int(std::ceil(ext[a] / h)) + 1);
        total *= size_t(n_[a]);
      }
      if (total <= maxVertices) break;
      h *= 1.25;
    }
    h_ = h;
    invH_ = 1.0 / h;
    sy_ = size_t(n_[0]);
    sz_ = size_t(n_[0]) * size_t(n_[1]);
    for (int k = 0; k < 8; ++k) off_[k] = (k & 1) + ((k >> 1) & 1) * sy_ + (k >> 2) * sz_;
    // Zero-filled pages from the kernel (huge pages where offered: a fog's light cache
    // is touched nearly everywhere, and 4 KiB page faults cost more than the zeroing).
    // A stored 0 means "not computed"; computed values are stored as T + 1.
    size_t total = size_t(n_[0]) * n_[1] * n_[2];
    values_ = std::unique_ptr<uint32_t[], Free>(static_cast<uint32_t*>(fileio::allocatePages(total * sizeof(uint32_t))),
                                                Free(total * sizeof(uint32_t)));
  }
  double spacing() const { return h_; }

  // The transmittance at p: interpolated from the 8 vertices around it, or, where they
  // differ by more than `maxSpread` (a hard shadow edge, or the surface of an opaque
  // object, whose inside vertices are dark), computed exactly at p: interpolation
  // there would blur the edge and darken lit surfaces.
  template <class F>
  float lookup(const dvec3& p, float maxSpread, F&& computeAt) {
    float u[3];
    int c[3];
    for (int a = 0; a < 3; ++a) {
      double v = (p[a] - origin_[a]) * invH_;
      v = std::min(std::max(v, 0.0), double(n_[a] - 1) - 1e-9);
      c[a] = int(v);
      u[a] = float(v - c[a]);
    }
    uint32_t* const base = &values_[size_t(c[2]) * sz_ + size_t(c[1]) * sy_ + size_t(c[0])];
    float v[8];  // v[k]: vertex c + (k & 1, (k >> 1) & 1, k >> 2), at base + off_[k]
    for (int k = 0; k < 8; ++k) {
      uint32_t* slot = base + off_[k];
      uint32_t bits = __atomic_load_n(slot, __ATOMIC_RELAXED);
      if (bits == 0) {
        v[k] = computeAt(origin_ + dvec3(c[0] + (k & 1), c[1] + ((k >> 1) & 1), c[2] + (k >> 2)) * h_);
        float stored = v[k] + 1.f;
        // Use the stored value, as every later reader will: v and (v + 1) - 1 can round
        // apart, and which sample computes a vertex first depends on thread timing.
        v[k] = stored - 1.f;
        std::memcpy(&bits, &stored, sizeof bits);
        __atomic_store_n(slot, bits, __ATOMIC_RELAXED);  // races store equal values
      } else {
        float stored;
        std::memcpy(&stored, &bits, sizeof bits);
        v[k] = stored - 1.f;
      }
    }
    if (maxSpread < 1.f) {
      float lo = v[0], hi = v[0];
      for (int k = 1; k < 8; ++k) {
        lo = std::min(lo, v[k]);
        hi = std::max(hi, v[k]);
      }
      if (hi - lo > maxSpread) return computeAt(p);
    }
    const float x0 = v[0] + (v[1] - v[0]) * u[0], x1 = v[2] + (v[3] - v[2]) * u[0];
    const float x2 = v[4] + (v[5] - v[4]) * u[0], x3 = v[6] + (v[7] - v[6]) * u[0];
    const float y0 = x0 + (x1 - x0) * u[1], y1 = x2 + (x3 - x2) * u[1];
    return y0 + (y1 - y0) * u[2];
  }

 private:
  dvec3 origin_;
  double h_, invH_;
  int n_[3];
  size_t sy_, sz_, off_[8];  // strides, and the 8 vertices of a cell from its first
  struct Free {
    size_t bytes;
    Free() : bytes(0) {}
    explicit Free(size_t b) : bytes(b) {}
    void operator()(uint32_t* p) const { fileio::freePages(p, bytes); }
  };
  std::unique_ptr<uint32_t[], Free> values_;
};

}  // namespace render
