#include "field/cvg.h"

#include <set>

namespace field {

namespace {

std::set<std::string> attributeUnion(const SpatialObject& a, const SpatialObject& b) {
  std::set<std::string> names;
  for (const auto& kv : a.attributes) names.insert(kv.first);
  for (const auto& kv : b.attributes) names.insert(kv.first);
  return names;
}

// Opacity-weighted mix (w1 A1 + w2 A2) / (w1 + w2), A1 where w1 + w2 = 0.
NodeId weightedMix(Dag& d, NodeId w1, NodeId a1, NodeId w2, NodeId a2) {
  if (a1 == a2) return a1;
  NodeId sum = d.add(w1, w2);
  NodeId mix = d.div(d.add(d.mul(w1, a1), d.mul(w2, a2)), sum);
  return d.select(d.make(Op::Gt, sum, d.constant(0)), mix, a1);
}

}  // namespace

bool cvgOpFromName(const std::string& name, CvgOp& op) {
  if (name == "union") op = CvgOp::Union;
  else if (name == "intersection" || name == "intersect") op = CvgOp::Intersection;
  else if (name == "difference") op = CvgOp::Difference;
  else if (name == "blend") op = CvgOp::Blend;
  else if (name == "fog_union") op = CvgOp::FogUnion;
  else if (name == "trim") op = CvgOp::Trim;
  else if (name == "cap") op = CvgOp::Cap;
  else return false;
  return true;
}

// The opacity of the combination (the operator's rule on opacity alone).
NodeId cvgOpacity(Dag& d, CvgOp op, NodeId O1, NodeId O2) {
  const NodeId zero = d.constant(0), one = d.constant(1);
  switch (op) {
    case CvgOp::Union: return d.max(O1, O2);
    case CvgOp::Intersection: return d.min(O1, O2);
    case CvgOp::Difference: return d.max(zero, d.sub(O1, O2));
    case CvgOp::Blend: return d.min(one, d.add(O1, O2));
    case CvgOp::FogUnion: return d.add(O1, d.mul(d.sub(one, O1), O2));
    case CvgOp::Trim: return d.select(d.make(Op::Gt, O2, zero), O1, zero);
    case CvgOp::Cap: return O1;
  }
  return O1;
}

SpatialObject cvgCombine(Dag& d, CvgOp op, const SpatialObject& o1,
                         const SpatialObject& o2) {
  const NodeId O1 = o1.opacity, O2 = o2.opacity;
  const NodeId zero = d.constant(0), one = d.constant(1);
  SpatialObject r;
  r.opacity = cvgOpacity(d, op, O1, O2);
  // Each ray class sees the combination of what it sees of the parts.
  if (o1.hasViews() || o2.hasViews()) {
    for (int c = 0; c < kNumRayClasses; ++c)
      r.views[c] = cvgOpacity(d, op, o1.view(RayClass(c)), o2.view(RayClass(c)));
    // Difference decreases in O2, so a view of the cutter below its opacity can make
    // the result's view exceed the result's opacity; every other rule is monotone.
    r.viewsWithinMatter =
        o1.viewsWithinMatter && o2.viewsWithinMatter && op != CvgOp::Difference;
  }
  NodeId takeFirst = kNoNode;  // condition: attributes of o1 where non-zero
  NodeId fogWeight2 = kNoNode;
  switch (op) {
    case CvgOp::Union: takeFirst = d.make(Op::Ge, O1, O2); break;
    case CvgOp::Intersection: takeFirst = d.make(Op::Le, O1, O2); break;
    case CvgOp::Difference:
    case CvgOp::Trim: takeFirst = one; break;
    case CvgOp::Blend: break;
    case CvgOp::FogUnion: fogWeight2 = d.mul(d.sub(one, O1), O2); break;
    case CvgOp::Cap: takeFirst = d.make(Op::Le, O2, zero); break;
  }
  for (const std::string& name : attributeUnion(o1, o2)) {
    NodeId a1 = o1.getOrDefault(d, name), a2 = o2.getOrDefault(d, name);
    NodeId v;
    if (op == CvgOp::Blend) v = weightedMix(d, O1, a1, O2, a2);
    else if (op == CvgOp::FogUnion) v = weightedMix(d, O1, a1, fogWeight2, a2);
    else v = d.select(takeFirst, a1, a2);
    r.attributes[name] = v;
  }
  return r;
}

}  // namespace field
