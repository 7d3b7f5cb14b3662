// The opacity <-> density (extinction) mapping shared by voxelize, render and tests.
//
// A scene's opacity O is defined for the global sampling distance Delta (design.md,
// "Conventions"): a step of length Delta through the field absorbs a fraction O of the
// light. The equivalent extinction coefficient per world unit (what Blender's Principled
// Volume reads from a `density` grid, and what our renderer integrates) is
//
//     sigma = -ln(1 - O) / Delta,        and back:   O = 1 - exp(-sigma * Delta).
//
// O is clamped to [0, kMaxOpacity] first. O = 1 (or more) would give an infinite sigma,
// so it is capped: kMaxOpacity = 1 - 1e-6, i.e. one Delta step transmits at least 1e-6
// of the light, sigma_max = -ln(1e-6) / Delta = 13.8155 / Delta. Visually that is fully
// opaque; the cap is recorded in the grid metadata. O <= 0 and NaN map to 0.
#pragma once

namespace voxel {

// 1 - 1e-6: the largest opacity the mapping represents exactly.
constexpr double kMaxOpacity = 1.0 - 1e-6;

// sigma for opacity O at sampling distance delta (> 0). Monotone, finite, >= 0.
double opacityToDensity(double opacity, double delta);
// The inverse: O = -expm1(-sigma * delta), clamped to [0, kMaxOpacity].
double densityToOpacity(double density, double delta);
// The largest density the mapping produces: -log(1 - kMaxOpacity) / delta.
double maxDensity(double delta);

// A one-line description of the mapping, as stored in the grid metadata.
const char* opacityMappingDescription();

}  // namespace voxel
