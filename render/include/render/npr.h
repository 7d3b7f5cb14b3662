// The scene's procedural tuple transfer function (o, r, g, b) = npr(p, O, R, G, B, L),
// evaluated by the integrator at render time on both paths (the paper's
// non-photorealistic texture, Figure 2(d)). At every sample with non-zero opacity the
// integrator takes O (the opacity for the scene's Delta), the shaded colour R, G, B and
// the illumination L (sum over the lights of the light's luminance times its shadow
// transmittance times max(0, N.L); without a normal, the transmittance alone), and
// composites npr's o, r, g, b instead: r, g, b as the sample's final colour, o as its
// opacity for Delta (then corrected for the step like any opacity). Samples whose
// opacity is 0 are skipped before npr is evaluated (empty-space skipping stays valid).
#pragma once
#include "field/scene.h"
#include "field/tape.h"
#include "render/geometry.h"

#include <memory>

namespace render {

struct NprProgram {
  field::Tape tape[4];  // opacity, red, green, blue; inputs x, y, z (local frame) + vars

  // Compiles scene.npr with the point in the frame whose origin is `origin` (the source's
  // local frame: world p = origin + local). Returns nullptr when the scene has none.
  static std::shared_ptr<const NprProgram> compile(field::Scene& scene, const dvec3& origin);
};

}  // namespace render
