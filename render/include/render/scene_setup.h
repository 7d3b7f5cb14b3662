// What a scene's camera, lights and render block mean to the renderer, in one place:
// the render CLI, `vdbtools bench` and the tests set up both paths through these.
#pragma once
#include "field/scene.h"
#include "render/camera.h"
#include "render/grid_source.h"
#include "render/integrator.h"
#include "render/live_source.h"

#include <string>
#include <vector>

namespace render {

inline dvec3 toDvec3(const field::Vec3& v) { return {v.x, v.y, v.z}; }

// The scene's lights (colour times intensity); one default directional light when the
// scene has none.
std::vector<LightDesc> lightsFromScene(const field::Scene& scene);

// The scene's camera for an image of width x height.
Camera cameraFromScene(const field::Scene& scene, int width, int height);

// The scene's ray-tree limits (render block: max_depth, min_contribution) into the
// settings. (Sources carry the same values, which the integrator uses when the
// settings leave them negative.)
void applyRayTree(const field::Scene& scene, IntegratorSettings& settings);

// Options of the indirect path: grids first, the live scene for every field the file
// lacks (its geometry too, when the scene sets one).
GridSourceOptions indirectOptions(const field::Scene& scene, const LiveSource& live);

// What the indirect path should warn about: grids voxelised from another scene (by path)
// or with other param values than this render's, and `--set` (overridesGiven), which
// changes the live parts only: the fields the grids hold keep their voxelised values.
std::vector<std::string> indirectWarnings(const field::Scene& scene, const GridSource& grids,
                                          const std::string& volumePath, bool overridesGiven);

}  // namespace render
