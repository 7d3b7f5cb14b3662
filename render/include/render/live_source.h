// The direct path: a FieldSource over the live fields of a parsed scene. Each field the
// integrator needs is compiled to a tape once; unset attributes are constants and are
// never evaluated; normals come from the exact gradient (forward-mode AD) of the
// geometry field (the opacity field when unset). Fields are compiled in a local frame
// centred on the bounds (x -> x' + origin, folded in double by the DAG). Every field of
// 16 instructions or more is also shortened per region of the bounds (a loose octree
// 16 to 64 cells a side, deeper for longer programs, field::RegionPrograms; shading fields only where the opacity is not
// provably 0): interval bounds over a box and samples at points run the program of the
// region holding them, so a scene of many small objects costs, at each sample, the
// objects near it.
#pragma once
#include "field/scene.h"
#include "render/field_source.h"

namespace render {

class LiveSource : public FieldSource {
 public:
  // `bounds`: where to look for the object; empty means "from the scene" (its render
  // bounds, else an interval-analysis search, else an error).
  explicit LiveSource(const field::Scene& scene, const Aabb& bounds = Aabb());
  ~LiveSource() override;
  std::unique_ptr<FieldSampler> makeSampler() const override;
  std::unique_ptr<FieldSampler> makeSampler(RayClass c) const override;
  bool hasViews() const override;
  Aabb bounds() const override { return bounds_; }
  dvec3 origin() const override { return origin_; }
  double samplingDistance() const override { return delta_; }
  double defaultStep() const override { return delta_; }
  std::string describe() const override { return "live fields"; }
  RayTreeLimits rayTree() const override { return rayTree_; }

  struct Compiled;  // tapes, shared read-only by all samplers

 private:
  std::shared_ptr<const Compiled> compiled_;
  Aabb bounds_;
  dvec3 origin_{0, 0, 0};
  double delta_;
  RayTreeLimits rayTree_;
};

// Bounds of the region where the object's opacity (as any class of rays sees it) may be
// non-zero, found by interval
// analysis inside `search` (subdividing to `depth` levels). Empty when provably empty.
Aabb opacityBounds(const field::Scene& scene, const Aabb& search, int depth = 6);

}  // namespace render
