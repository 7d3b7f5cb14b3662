// Constructive volume geometry on whole spatial objects (Chen & Tucker 2000): every
// operator combines the opacity and all attribute fields at once, as DAG nodes, so a
// CVG tree gets batch, interval and gradient evaluation from the same tape.
//
//   union(o1,o2)        O = max(O1,O2); attributes of the more opaque (o1 on ties)
//   intersection(o1,o2) O = min(O1,O2); attributes of the less opaque (o1 on ties)
//   difference(o1,o2)   O = max(0, O1-O2); attributes of o1
//   blend(o1,o2)        O = min(1, O1+O2); A = (O1 A1 + O2 A2) / (O1 + O2)
//                       (A1 where O1 + O2 = 0)
//   fog_union(o1,o2)    O = O1 + (1-O1) O2; A = (O1 A1 + (1-O1) O2 A2) / O
//                       (A1 where O = 0): seam-free, like "over"
//   trim(o1,o2)         o1 kept only where O2 > 0: O = O2 > 0 ? O1 : 0; attributes of o1
//   cap(o1,o2)          O = O1; attributes = O2 > 0 ? A2 : A1
//
// An attribute neither operand sets stays unset. `geometry` falls back to each
// operand's opacity when only one operand sets it.
//
// Effect flags (SpatialObject::views): when an operand has per-ray-class opacities,
// every class's view of the result is the operator's opacity rule applied to the
// operands' views of that class; attributes are still selected by the matter opacity.
#pragma once
#include "field/spatial_object.h"

#include <string>

namespace field {

enum class CvgOp { Union, Intersection, Difference, Blend, FogUnion, Trim, Cap };

SpatialObject cvgCombine(Dag& dag, CvgOp op, const SpatialObject& o1,
                         const SpatialObject& o2);
// The operator's rule on opacity alone (the table above).
NodeId cvgOpacity(Dag& dag, CvgOp op, NodeId O1, NodeId O2);

// "union", "intersection" (also "intersect"), "difference", "blend", "fog_union",
// "trim", "cap". Returns false for other names.
bool cvgOpFromName(const std::string& name, CvgOp& op);

}  // namespace field
