// The spatial builtins' entries in the builtin table: the spatial transfer functions
// (warp, twist, bend, taper, open_up: E3 -> E3 maps applied to a field, a vec3 or a
// whole object, so the value at p becomes the value at q(p); see docs/scene-language.md,
// "Spatial transfer functions"), the CVG operators (union, intersection, ...) and the
// object transforms translate, scale and rotate.
#include "elaborate.h"

#include "field/cvg.h"
#include "field/transform.h"

#include <cmath>
#include <unordered_map>

namespace field::lang {

namespace {

// ---------------------------------------------------------------- spatial transfer functions

Value applyMap(Dag& d, const Value& v, NodeId qx, NodeId qy, NodeId qz) {
  std::unordered_map<NodeId, NodeId> memo;
  auto f = [&](NodeId n) { return d.substitute(n, qx, qy, qz, memo); };
  switch (v.type) {
    case Type::Scalar: return Value::scalar(f(v.s));
    case Type::Vec3: return Value::vec(f(v.v[0]), f(v.v[1]), f(v.v[2]));
    case Type::Object: return Value::object(v.obj.mapNodes(f));
    case Type::List: break;
  }
  return v;
}

// Index of the axis named by an `axis = "x"|"y"|"z"` option (default `def`).
int axisOption(const Call& c, int def) {
  const Expr* x = c.option("axis");
  if (!x) return def;
  std::string s = stringArg(*x, "'axis'");
  if (s == "x") return 0;
  if (s == "y") return 1;
  if (s == "z") return 2;
  throw SceneError(x->loc, "axis must be \"x\", \"y\" or \"z\"");
}

// The object, field or vec3 a map applies to: the first positional argument.
Value mapTarget(const Call& c) {
  Value v = c.arg(0);
  if (v.type == Type::List)
    throw SceneError(c.at(0).loc, "'" + c.fn.name + "' maps an object, a field or a vec3");
  return v;
}

Value warp(Call& c) {
  Value v = mapTarget(c);
  Value q = c.arg(1);
  if (q.type != Type::Vec3)
    throw SceneError(c.at(1).loc, std::string("the point map of 'warp' must be a vec3, found ") + typeName(q.type));
  return applyMap(c.dag(), v, q.v[0], q.v[1], q.v[2]);
}

// A rotation about the axis by `rate` degrees per unit of height along it.
Value twist(Call& c) {
  Dag& d = c.dag();
  NodeId P[3] = {d.x(), d.y(), d.z()};
  Value v = mapTarget(c);
  double rate = c.el.constScalar(c.at(1), c.sc, "the twist rate");
  int ax = axisOption(c, 1), u = (ax + 1) % 3, w = (ax + 2) % 3;
  NodeId theta = d.mul(P[ax], c.K(-rate * M_PI / 180.0));
  NodeId cs = d.make(Op::Cos, theta), s = d.make(Op::Sin, theta);
  NodeId q[3];
  q[ax] = P[ax];
  q[u] = d.sub(d.mul(P[u], cs), d.mul(P[w], s));
  q[w] = d.add(d.mul(P[u], s), d.mul(P[w], cs));
  return applyMap(d, v, q[0], q[1], q[2]);
}

// Bends the x axis into a circle of curvature k in the x-y plane (centre (0, 1/k)):
// the point at arc length s along x, height h, comes from (s, h).
Value bend(Call& c) {
  Dag& d = c.dag();
  NodeId P[3] = {d.x(), d.y(), d.z()};
  Value v = mapTarget(c);
  double k = c.el.constScalar(c.at(1), c.sc, "the curvature");
  if (k == 0) return v;
  double r = 1.0 / k;
  NodeId dy = d.sub(c.K(r), P[1]);  // r - y
  NodeId ang = k > 0 ? d.make(Op::Atan2, P[0], dy) : d.make(Op::Atan2, d.neg(P[0]), d.neg(dy));
  NodeId rad = d.make(Op::Sqrt, d.add(d.mul(P[0], P[0]), d.mul(dy, dy)));
  NodeId qx = d.mul(ang, c.K(std::fabs(r)));
  NodeId qy = k > 0 ? d.sub(c.K(r), rad) : d.add(c.K(r), rad);
  return applyMap(d, v, qx, qy, P[2]);
}

// The cross-section at height h along the axis is scaled by 1 + k h.
Value taper(Call& c) {
  Dag& d = c.dag();
  NodeId P[3] = {d.x(), d.y(), d.z()};
  Value v = mapTarget(c);
  double k = c.el.constScalar(c.at(1), c.sc, "the taper rate");
  int ax = axisOption(c, 1);
  NodeId s = d.add(c.K(1.0), d.mul(P[ax], c.K(k)));
  NodeId q[3];
  for (int i = 0; i < 3; ++i) q[i] = i == ax ? P[i] : d.div(P[i], s);
  return applyMap(d, v, q[0], q[1], q[2]);
}

// open_up: the paper's section 3.5 map. In the box [lo, hi] with local coordinates
// u in [0, 1]^3 the two halves u.x <= 1/2 and u.x > 1/2 are sheared apart in x in
// proportion to u.z: the point u shows the content at u.x + amount*u.z (left half)
// or u.x - amount*u.z (right half), so each half moves outwards and a wedge opens
// towards +z. Where that content would come from the other half (inside the wedge)
// the point is sent far outside the box, so the wedge is empty instead of repeating
// the other half (the paper's pure shear would). Identity outside the box, so the
// box must leave room for the halves to move.
Value openUp(Call& c) {
  Dag& d = c.dag();
  auto K = [&](double v) { return d.constant(v); };
  NodeId P[3] = {d.x(), d.y(), d.z()};
  Value v = mapTarget(c);
  Vec3 lo(0, 0, 0), hi(1, 1, 1);
  double amount = 0.5;
  if (const Expr* x = c.option("lo")) lo = c.el.constVec(*x, c.sc, "'lo'");
  if (const Expr* x = c.option("hi")) hi = c.el.constVec(*x, c.sc, "'hi'");
  if (const Expr* x = c.option("amount")) amount = c.el.constScalar(*x, c.sc, "'amount'");
  if (!(hi.x > lo.x && hi.y > lo.y && hi.z > lo.z))
    throw SceneError(c.e.loc, "open_up needs lo < hi in every component");
  const double W = hi.x - lo.x;
  NodeId ux = d.div(d.sub(P[0], K(lo.x)), K(W));
  NodeId uz = d.div(d.sub(P[2], K(lo.z)), K(hi.z - lo.z));
  NodeId inside = d.make(Op::And,
                         d.make(Op::And, d.make(Op::And, d.make(Op::Ge, P[0], K(lo.x)), d.make(Op::Le, P[0], K(hi.x))),
                                d.make(Op::And, d.make(Op::Ge, P[1], K(lo.y)), d.make(Op::Le, P[1], K(hi.y)))),
                         d.make(Op::And, d.make(Op::Ge, P[2], K(lo.z)), d.make(Op::Le, P[2], K(hi.z))));
  NodeId left = d.make(Op::Le, ux, K(0.5));
  NodeId shift = d.mul(uz, K(amount));
  NodeId qu = d.select(left, d.add(ux, shift), d.sub(ux, shift));
  NodeId valid = d.select(left, d.make(Op::Le, qu, K(0.5)), d.make(Op::Gt, qu, K(0.5)));
  NodeId qx = d.select(valid, d.add(K(lo.x), d.mul(qu, K(W))), K(lo.x - 1e3 * W));
  return applyMap(d, v, d.select(inside, qx, P[0]), P[1], P[2]);
}

// ---------------------------------------------------------------- transforms

// A transform's vec3 argument, or three scalars.
Vec3 vecOrScalars(const Call& c, size_t first, const char* what) {
  if (c.argc() == first + 1)
    return c.el.constVec(c.at(first), c.sc, std::string(what) + " of '" + c.fn.name + "'");
  double a = c.constArg(first), b = c.constArg(first + 1), z = c.constArg(first + 2);
  return {a, b, z};
}

Value translate(Call& c) {
  SpatialObject o = c.object(0);
  return Value::object(transformObject(c.dag(), o, Affine::translation(vecOrScalars(c, 1, "the offset"))));
}

Value scale(Call& c) {
  SpatialObject o = c.object(0);
  Vec3 s;
  if (c.argc() == 2) {
    Value v = c.arg(1);
    if (v.type == Type::Scalar) {
      double k = c.constArg(1);
      s = {k, k, k};
    } else {
      s = vecOrScalars(c, 1, "the scale");
    }
  } else {
    s = vecOrScalars(c, 1, "the scale");
  }
  if (s.x == 0 || s.y == 0 || s.z == 0)
    throw SceneError(c.at(1).loc, "scale factors must be non-zero");
  return Value::object(transformObject(c.dag(), o, Affine::scaling(s)));
}

Value rotate(Call& c) {
  SpatialObject o = c.object(0);
  double angle = c.constArg(1);
  Vec3 axis = c.el.constVec(c.at(2), c.sc, "the axis of 'rotate'");
  if (!(axis.length() > 0)) throw SceneError(c.at(2).loc, "the rotation axis must be non-zero");
  return Value::object(transformObject(c.dag(), o, Affine::rotation(angle, axis)));
}

}  // namespace

std::vector<Builtin> spatialBuiltins() {
  std::vector<Builtin> t;
  t.push_back(entryWithOptions("warp", {}, Arity::exactly(2),
                               "(object or field, q) with q a vec3 expression of p", warp));
  t.push_back(entryWithOptions("twist", {"axis"}, Arity::exactly(2),
                               "(object or field, degrees per unit) [, axis = \"y\"]", twist));
  t.push_back(entryWithOptions("bend", {}, Arity::exactly(2), "(object or field, curvature)", bend));
  t.push_back(entryWithOptions("taper", {"axis"}, Arity::exactly(2),
                               "(object or field, k) [, axis = \"y\"]", taper));
  t.push_back(entryWithOptions("open_up", {"lo", "hi", "amount"}, Arity::exactly(1),
                               "(object or field) [, lo = (0, 0, 0), hi = (1, 1, 1), amount = 0.5]",
                               openUp));

  // CVG: union, intersection and blend, fog_union take two or more objects.
  for (const char* name : {"union", "intersection", "intersect", "difference", "blend",
                           "fog_union", "trim", "cap"}) {
    CvgOp op = CvgOp::Union;
    cvgOpFromName(name, op);
    bool variadic = op == CvgOp::Union || op == CvgOp::Intersection || op == CvgOp::Blend ||
                    op == CvgOp::FogUnion;
    t.push_back(entry(name, variadic ? Arity::atLeast(2) : Arity::exactly(2), [op](Call& c) {
      SpatialObject r = c.object(0);
      for (size_t i = 1; i < c.argc(); ++i) r = cvgCombine(c.dag(), op, r, c.object(i));
      return Value::object(r);
    }));
  }

  t.push_back(entry("translate", Arity::either(2, 4), translate,
                    "2 or 4 arguments (object, vec3) or (object, dx, dy, dz)"));
  t.push_back(entry("scale", Arity::either(2, 4), scale,
                    "2 or 4 arguments (object, s), (object, vec3) or (object, sx, sy, sz)"));
  t.push_back(entry("rotate", Arity::exactly(3), rotate,
                    "3 arguments (object, angle in degrees, axis vec3)"));
  return t;
}

}  // namespace field::lang
