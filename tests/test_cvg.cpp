// CVG laws on whole spatial objects: associativity, Boolean CSG with 0/1 opacities,
// and the attribute selection rules of cvg.h.
#include "field/cvg.h"
#include "field/dag.h"
#include "field/transform.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace field;

namespace {

// A soft ball: opacity max(0, 1 - |p - c| / r) and a constant red.
SpatialObject ball(Dag& d, double cx, double cy, double cz, double r, double red) {
  NodeId dx = d.sub(d.x(), d.constant(cx)), dy = d.sub(d.y(), d.constant(cy)),
         dz = d.sub(d.z(), d.constant(cz));
  NodeId len = d.make(Op::Sqrt, d.add(d.add(d.make(Op::Square, dx), d.make(Op::Square, dy)),
                                      d.make(Op::Square, dz)));
  SpatialObject o;
  o.opacity = d.max(d.constant(0), d.sub(d.constant(1), d.div(len, d.constant(r))));
  o.attributes["red"] = d.constant(red);
  return o;
}

// A solid (0/1) ball as a binary opacity field.
SpatialObject solid(Dag& d, double cx, double cy, double cz, double r, double red) {
  NodeId dx = d.sub(d.x(), d.constant(cx)), dy = d.sub(d.y(), d.constant(cy)),
         dz = d.sub(d.z(), d.constant(cz));
  NodeId r2 = d.add(d.add(d.make(Op::Square, dx), d.make(Op::Square, dy)), d.make(Op::Square, dz));
  SpatialObject o;
  o.opacity = d.make(Op::Le, r2, d.constant(r * r));
  o.attributes["red"] = d.constant(red);
  return o;
}

bool insideBall(double x, double y, double z, double cx, double cy, double cz, double r) {
  return (x - cx) * (x - cx) + (y - cy) * (y - cy) + (z - cz) * (z - cz) <= r * r;
}

struct Sample {
  double x, y, z;
};
std::vector<Sample> samples(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  std::vector<Sample> s(n);
  for (auto& p : s) p = {u(rng), u(rng), u(rng)};
  return s;
}

}  // namespace

TEST(Cvg, UnionAndIntersectionAreAssociativeOnOpacity) {
  Dag d;
  SpatialObject a = ball(d, -0.3, 0, 0, 0.8, 0.1), b = ball(d, 0.3, 0.1, 0, 0.7, 0.5),
                c = ball(d, 0, -0.3, 0.2, 0.9, 0.9);
  for (CvgOp op : {CvgOp::Union, CvgOp::Intersection}) {
    SpatialObject l = cvgCombine(d, op, cvgCombine(d, op, a, b), c);
    SpatialObject r = cvgCombine(d, op, a, cvgCombine(d, op, b, c));
    for (const Sample& s : samples(500, 3)) {
      EXPECT_DOUBLE_EQ(d.evalReference(l.opacity, s.x, s.y, s.z),
                       d.evalReference(r.opacity, s.x, s.y, s.z));
    }
  }
}

TEST(Cvg, BinaryOpacityReproducesBooleanCsg) {
  Dag d;
  SpatialObject a = solid(d, -0.3, 0, 0, 0.8, 0.2), b = solid(d, 0.4, 0, 0, 0.7, 0.8);
  SpatialObject u = cvgCombine(d, CvgOp::Union, a, b);
  SpatialObject in = cvgCombine(d, CvgOp::Intersection, a, b);
  SpatialObject df = cvgCombine(d, CvgOp::Difference, a, b);
  int inA = 0, inB = 0;
  for (const Sample& s : samples(4000, 11)) {
    bool A = insideBall(s.x, s.y, s.z, -0.3, 0, 0, 0.8);
    bool B = insideBall(s.x, s.y, s.z, 0.4, 0, 0, 0.7);
    inA += A;
    inB += B;
    EXPECT_EQ(d.evalReference(u.opacity, s.x, s.y, s.z), (A || B) ? 1.0 : 0.0);
    EXPECT_EQ(d.evalReference(in.opacity, s.x, s.y, s.z), (A && B) ? 1.0 : 0.0);
    EXPECT_EQ(d.evalReference(df.opacity, s.x, s.y, s.z), (A && !B) ? 1.0 : 0.0);
  }
  EXPECT_GT(inA, 100);  // the samples really cover both solids
  EXPECT_GT(inB, 100);
}

TEST(Cvg, UnionTakesAttributesOfTheMoreOpaque) {
  Dag d;
  SpatialObject a = ball(d, -0.3, 0, 0, 0.8, 0.1), b = ball(d, 0.3, 0, 0, 0.8, 0.9);
  SpatialObject u = cvgCombine(d, CvgOp::Union, a, b);
  SpatialObject in = cvgCombine(d, CvgOp::Intersection, a, b);
  NodeId ur = u.attributes.at("red"), ir = in.attributes.at("red");
  for (const Sample& s : samples(2000, 5)) {
    double oa = d.evalReference(a.opacity, s.x, s.y, s.z);
    double ob = d.evalReference(b.opacity, s.x, s.y, s.z);
    EXPECT_EQ(d.evalReference(ur, s.x, s.y, s.z), oa >= ob ? 0.1 : 0.9);  // o1 on ties
    EXPECT_EQ(d.evalReference(ir, s.x, s.y, s.z), oa <= ob ? 0.1 : 0.9);
  }
  // Exactly on the bisecting plane the opacities tie: o1 wins in both.
  EXPECT_EQ(d.evalReference(ur, 0, 0.1, 0), 0.1);
  EXPECT_EQ(d.evalReference(ir, 0, 0.1, 0), 0.1);
}

TEST(Cvg, DifferenceBlendFogTrimCap) {
  Dag d;
  SpatialObject a = ball(d, -0.2, 0, 0, 0.8, 0.2), b = ball(d, 0.2, 0, 0, 0.8, 0.6);
  SpatialObject df = cvgCombine(d, CvgOp::Difference, a, b);
  SpatialObject bl = cvgCombine(d, CvgOp::Blend, a, b);
  SpatialObject fg = cvgCombine(d, CvgOp::FogUnion, a, b);
  SpatialObject tr = cvgCombine(d, CvgOp::Trim, a, b);
  SpatialObject cp = cvgCombine(d, CvgOp::Cap, a, b);
  for (const Sample& s : samples(2000, 9)) {
    double oa = d.evalReference(a.opacity, s.x, s.y, s.z);
    double ob = d.evalReference(b.opacity, s.x, s.y, s.z);
    auto ev = [&](NodeId n) { return d.evalReference(n, s.x, s.y, s.z); };
    EXPECT_DOUBLE_EQ(ev(df.opacity), std::max(0.0, oa - ob));
    EXPECT_DOUBLE_EQ(ev(df.attributes.at("red")), 0.2);
    EXPECT_DOUBLE_EQ(ev(bl.opacity), std::min(1.0, oa + ob));
    double mix = oa + ob > 0 ? (oa * 0.2 + ob * 0.6) / (oa + ob) : 0.2;
    EXPECT_NEAR(ev(bl.attributes.at("red")), mix, 1e-12);
    EXPECT_NEAR(ev(fg.opacity), oa + (1 - oa) * ob, 1e-12);
    double w2 = (1 - oa) * ob;
    double fmix = oa + w2 > 0 ? (oa * 0.2 + w2 * 0.6) / (oa + w2) : 0.2;
    EXPECT_NEAR(ev(fg.attributes.at("red")), fmix, 1e-12);
    EXPECT_DOUBLE_EQ(ev(tr.opacity), ob > 0 ? oa : 0.0);
    EXPECT_DOUBLE_EQ(ev(cp.opacity), oa);
    EXPECT_DOUBLE_EQ(ev(cp.attributes.at("red")), ob > 0 ? 0.6 : 0.2);
  }
}

TEST(Cvg, UnsetAttributesStayUnsetAndCostNothing) {
  Dag d;
  SpatialObject a = ball(d, 0, 0, 0, 1, 0.5), b = ball(d, 0.5, 0, 0, 1, 0.5);
  a.attributes.erase("red");
  b.attributes.erase("red");
  SpatialObject u = cvgCombine(d, CvgOp::Union, a, b);
  EXPECT_TRUE(u.attributes.empty());
  EXPECT_FALSE(u.get("red").has_value());
  EXPECT_TRUE(d.isConst(u.getOrDefault(d, "red"), attributeDefault("red")));
  // One operand sets it: the other's default takes part in the selection.
  a.attributes["green"] = d.constant(0.25);
  SpatialObject v = cvgCombine(d, CvgOp::Union, a, b);
  ASSERT_TRUE(v.has("green"));
  EXPECT_DOUBLE_EQ(d.evalReference(v.attributes.at("green"), -0.9, 0, 0), 0.25);
  EXPECT_DOUBLE_EQ(d.evalReference(v.attributes.at("green"), 1.4, 0, 0), attributeDefault("green"));
}

TEST(Transform, TranslateRotateScaleMoveTheField) {
  Dag d;
  SpatialObject a = ball(d, 0, 0, 0, 0.5, 0.3);
  SpatialObject t = transformObject(d, a, Affine::translation({1, 2, 3}));
  EXPECT_DOUBLE_EQ(d.evalReference(t.opacity, 1, 2, 3), 1.0);
  EXPECT_DOUBLE_EQ(d.evalReference(t.opacity, 0, 0, 0), 0.0);
  SpatialObject off = ball(d, 1, 0, 0, 0.5, 0.3);
  SpatialObject r = transformObject(d, off, Affine::rotation(90, {0, 0, 1}));
  EXPECT_NEAR(d.evalReference(r.opacity, 0, 1, 0), 1.0, 1e-12);  // x axis -> y axis
  SpatialObject s = transformObject(d, a, Affine::scaling({2, 2, 2}));
  EXPECT_NEAR(d.evalReference(s.opacity, 0.5, 0, 0), 0.5, 1e-12);  // radius doubled
  Affine m = Affine::rotation(30, {1, 2, 3}) * Affine::translation({1, -1, 0.5});
  Vec3 p{0.3, -0.2, 0.9};
  Vec3 q = m.inverse().apply(m.apply(p));
  EXPECT_NEAR(q.x, p.x, 1e-12);
  EXPECT_NEAR(q.y, p.y, 1e-12);
  EXPECT_NEAR(q.z, p.z, 1e-12);
  EXPECT_THROW(Affine::scaling({0, 1, 1}).inverse(), std::domain_error);
}
