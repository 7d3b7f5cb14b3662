// Small float vector and box types for the renderer (GLM underneath).
#pragma once
#include <glm/glm.hpp>

#include <algorithm>
#include <limits>

namespace render {

using vec3 = glm::vec3;
using dvec3 = glm::dvec3;

struct Aabb {
  dvec3 lo{std::numeric_limits<double>::infinity()};
  dvec3 hi{-std::numeric_limits<double>::infinity()};
  bool empty() const { return !(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z); }
  dvec3 size() const { return hi - lo; }
  dvec3 center() const { return (lo + hi) * 0.5; }
  void extend(const dvec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
};

struct Ray {
  dvec3 origin;
  dvec3 dir;  // unit length
};

// Slab test: the parameter interval [t0, t1] of the ray inside the box, clipped to
// [tmin, tmax]. Rays parallel to a slab (dir component 0) are handled exactly: inside
// the slab they never leave it, outside they never enter.
inline bool intersect(const Ray& r, const Aabb& b, double tmin, double tmax, double& t0,
                      double& t1) {
  t0 = tmin;
  t1 = tmax;
  for (int k = 0; k < 3; ++k) {
    double o = r.origin[k], d = r.dir[k];
    if (d == 0.0) {
      if (o < b.lo[k] || o > b.hi[k]) return false;
      continue;
    }
    double inv = 1.0 / d;
    double ta = (b.lo[k] - o) * inv, tb = (b.hi[k] - o) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace render
