// Affine transforms of spatial objects. Transforming an object by M means evaluating
// every field at M^-1 p; opacity values are not rescaled (they stay defined for the
// scene's global sampling distance).
#pragma once
#include "field/spatial_object.h"
#include "field/vec3.h"

namespace field {

// Row-major 3x4 affine map: p' = L p + t.
struct Affine {
  double m[3][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};
  static Affine translation(const Vec3& t);
  static Affine scaling(const Vec3& s);                      // all components non-zero
  static Affine rotation(double angleDegrees, const Vec3& axis);  // axis non-zero
  Affine inverse() const;  // throws std::domain_error when singular
  Affine operator*(const Affine& o) const;  // (this * o)(p) = this(o(p))
  Vec3 apply(const Vec3& p) const;
};

// Every field f of `o` becomes f(M^-1 p).
SpatialObject transformObject(Dag& dag, const SpatialObject& o, const Affine& M);
// One field, same rule.
NodeId transformField(Dag& dag, NodeId f, const Affine& M);

}  // namespace field
