#include "field/transform.h"

#include <cmath>
#include <stdexcept>

namespace field {

Affine Affine::translation(const Vec3& t) {
  Affine a;
  a.m[0][3] = t.x;
  a.m[1][3] = t.y;
  a.m[2][3] = t.z;
  return a;
}

Affine Affine::scaling(const Vec3& s) {
  Affine a;
  a.m[0][0] = s.x;
  a.m[1][1] = s.y;
  a.m[2][2] = s.z;
  return a;
}

Affine Affine::rotation(double angleDegrees, const Vec3& axis) {
  double len = axis.length();
  if (!(len > 0)) throw std::domain_error("rotation axis has zero length");
  double x = axis.x / len, y = axis.y / len, z = axis.z / len;
  double t = angleDegrees * M_PI / 180.0;
  double c = std::cos(t), s = std::sin(t), k = 1 - c;
  Affine a;
  a.m[0][0] = c + x * x * k;     a.m[0][1] = x * y * k - z * s; a.m[0][2] = x * z * k + y * s;
  a.m[1][0] = y * x * k + z * s; a.m[1][1] = c + y * y * k;     a.m[1][2] = y * z * k - x * s;
  a.m[2][0] = z * x * k - y * s; a.m[2][1] = z * y * k + x * s; a.m[2][2] = c + z * z * k;
  return a;
}

Affine Affine::operator*(const Affine& o) const {
  Affine r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) {
      double v = j == 3 ? m[i][3] : 0.0;
      for (int k = 0; k < 3; ++k) v += m[i][k] * o.m[k][j];
      r.m[i][j] = v;
    }
  }
  return r;
}

Vec3 Affine::apply(const Vec3& p) const {
  return {m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3],
          m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3],
          m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3]};
}

Affine Affine::inverse() const {
  const double(*a)[4] = m;
  double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
               a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
               a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  if (!(std::fabs(det) > 1e-300)) throw std::domain_error("transform is singular");
  Affine r;
  double id = 1.0 / det;
  r.m[0][0] = (a[1][1] * a[2][2] - a[1][2] * a[2][1]) * id;
  r.m[0][1] = (a[0][2] * a[2][1] - a[0][1] * a[2][2]) * id;
  r.m[0][2] = (a[0][1] * a[1][2] - a[0][2] * a[1][1]) * id;
  r.m[1][0] = (a[1][2] * a[2][0] - a[1][0] * a[2][2]) * id;
  r.m[1][1] = (a[0][0] * a[2][2] - a[0][2] * a[2][0]) * id;
  r.m[1][2] = (a[0][2] * a[1][0] - a[0][0] * a[1][2]) * id;
  r.m[2][0] = (a[1][0] * a[2][1] - a[1][1] * a[2][0]) * id;
  r.m[2][1] = (a[0][1] * a[2][0] - a[0][0] * a[2][1]) * id;
  r.m[2][2] = (a[0][0] * a[1][1] - a[0][1] * a[1][0]) * id;
  for (int i = 0; i < 3; ++i)
    r.m[i][3] = -(r.m[i][0] * a[0][3] + r.m[i][1] * a[1][3] + r.m[i][2] * a[2][3]);
  return r;
}

namespace {
struct PointMap {
  NodeId x, y, z;
};
PointMap inversePoint(Dag& d, const Affine& M) {
  Affine inv = M.inverse();
  NodeId c[3];
  for (int i = 0; i < 3; ++i) {
    NodeId v = d.constant(inv.m[i][3]);
    v = d.add(v, d.mul(d.constant(inv.m[i][0]), d.x()));
    v = d.add(v, d.mul(d.constant(inv.m[i][1]), d.y()));
    v = d.add(v, d.mul(d.constant(inv.m[i][2]), d.z()));
    c[i] = v;
  }
  return {c[0], c[1], c[2]};
}
}  // namespace

NodeId transformField(Dag& dag, NodeId f, const Affine& M) {
  PointMap q = inversePoint(dag, M);
  std::unordered_map<NodeId, NodeId> memo;
  return dag.substitute(f, q.x, q.y, q.z, memo);
}

SpatialObject transformObject(Dag& dag, const SpatialObject& o, const Affine& M) {
  PointMap q = inversePoint(dag, M);
  std::unordered_map<NodeId, NodeId> memo;  // shared: common subfields map once
  return o.mapNodes([&](NodeId n) { return dag.substitute(n, q.x, q.y, q.z, memo); });
}

}  // namespace field
