// The grid contract: what a .vdb file written by `voxelize` holds and how the renderer
// (GridSource), volume("x.vdb") datasets, `vdbtools` and the tests read it back. Every
// grid name, metadata key, attribute order and the density mapping is defined here and
// nowhere else; writers and readers use these names, never string literals of their own.
// Plain C++ (no OpenVDB types), so any translation unit may include it.
//
// Grids (one shared linear transform, cubic voxels of size h, voxel (i, j, k) centred at
// scene (i, j, k) h, the scene's up axis turned onto the file's +Z unless written with
// --scene-axes (scene_axes.h); docs in voxel/voxelizer.h):
//  - kDensityGrid: float FOG_VOLUME, sigma = opacityToDensity(O, Delta) below: the
//    extinction per world unit that Blender's Principled Volume reads too. With effect
//    flags it is what any class of rays sees, and kViewGrids[c] what class c sees (only
//    those that differ are written).
//  - kColorGrid: vec3s (red, green, blue) = kColorComponents; other attributes as float
//    grids named for the attribute (field/spatial_object.h's names), among them
//    kGeometryGrid and the kShadingGrids the renderer's shading reads.
//  - The colour and the other attributes are written on the density's support dilated by
//    one voxel (what a trilinear stencil reads). On the apron, the voxels of that support
//    outside matter (density 0), the colour and every attribute but `geometry` hold a
//    value extrapolated from the matter beside them (its density-weighted mean), never
//    the scene's field there, which is another object's on a CVG tie: so a plain
//    trilinear client (Blender, Houdini, vdb_render, NanoVDB) shows no fringe of another
//    object's colour. `geometry` (whose gradient gives the normals) and the view grids
//    (densities) keep their fields there. Each such grid says which under
//    kMetaAttributeApron.
//  - A stored scene field (voxelize --store-fields NAME): a float grid NAME holding the
//    field's own values, active wherever it is not 0 (background 0: its value
//    elsewhere), marked kMetaStoredField; render --field NAME=FILE reads it in place of
//    the field.
//  - Third-party files are read by the same names where they match (a fog `density`).
//
// The density mapping. A scene's opacity O is defined for the global sampling distance
// Delta (design.md, "Conventions"): a step of length Delta through the field absorbs a
// fraction O of the light. The equivalent extinction coefficient per world unit is
//
//     sigma = -ln(1 - O) / Delta,        and back:   O = 1 - exp(-sigma * Delta).
//
// O is clamped to [0, kMaxOpacity] first. O = 1 (or more) would give an infinite sigma,
// so it is capped: kMaxOpacity = 1 - 1e-6, i.e. one Delta step transmits at least 1e-6
// of the light, sigma_max = -ln(1e-6) / Delta = 13.8155 / Delta. Visually that is fully
// opaque; the cap is recorded in the metadata (kMetaMaxOpacity, kMetaMaxDensity).
// O <= 0 and NaN map to 0.
#pragma once
#include <cmath>
#include <string>

namespace fileio {

// --- grid names -------------------------------------------------------------------------
inline constexpr const char* kDensityGrid = "density";
inline constexpr const char* kColorGrid = "color";
inline constexpr const char* kColorComponents[3] = {"red", "green", "blue"};
inline constexpr const char* kGeometryGrid = "geometry";
// What each class of rays sees, in ray-class order (field/ray_class.h: primary,
// secondary, shadow; the users static_assert the count).
inline constexpr int kNumViewGrids = 3;
inline constexpr const char* kViewGrids[kNumViewGrids] = {"density_primary", "density_secondary",
                                                          "density_shadow"};
// The float attribute grids the renderer's shading reads, in the order of its arrays.
inline constexpr int kNumShadingGrids = 8;
inline constexpr const char* kShadingGrids[kNumShadingGrids] = {
    "ambient", "diffuse", "specular", "shininess", "reflection", "refraction", "ior",
    "receives_shadows"};

// The smallest voxel size a file can have: OpenVDB's linear transform (ScaleMap) refuses
// a determinant below 3e-15 ("Non-zero scale values required"), i.e. cubic voxels
// smaller than cbrt(3e-15) = 1.4422e-5; rounded up.
inline constexpr double kMinVoxelSize = 1.5e-5;

// The index of `name` in kViewGrids, or -1.
int viewGridIndex(const std::string& name);
// Whether voxelize extrapolates the apron of the grid `name` written on the attribute
// support: the colour and every attribute but kGeometryGrid; not the view grids.
bool apronExtrapolated(const std::string& name);

// --- metadata keys (on the file and on every grid) ---------------------------------------
inline constexpr const char* kMetaCreator = "creator";  // OpenVDB's own key
inline constexpr const char* kMetaScene = "fieldvol_scene";            // string: scene path
inline constexpr const char* kMetaParams = "fieldvol_params";          // string "k=v k=v"
inline constexpr const char* kMetaParamPrefix = "fieldvol_param_";     // double, per param
inline constexpr const char* kMetaSamplingDistance = "fieldvol_sampling_distance";  // Delta
inline constexpr const char* kMetaOpacityMapping = "fieldvol_opacity_mapping";  // string
inline constexpr const char* kMetaMaxOpacity = "fieldvol_max_opacity";          // double
inline constexpr const char* kMetaMaxDensity = "fieldvol_max_density";          // double
inline constexpr const char* kMetaResolution = "fieldvol_resolution";           // int32
inline constexpr const char* kMetaVoxelSize = "fieldvol_voxel_size";            // double
inline constexpr const char* kMetaBoundsMin = "fieldvol_bounds_min";            // vec3d
inline constexpr const char* kMetaBoundsMax = "fieldvol_bounds_max";            // vec3d
inline constexpr const char* kMetaVoxelCentres = "fieldvol_voxel_centres";      // string
// The file's axes against the scene's (scene_axes.h): the rotation composed into every
// grid's transform (row vectors, file = scene * M), the scene's up axis, and a sentence.
// Files without the key are in the scene's axes.
inline constexpr const char* kMetaSceneToFile = "fieldvol_scene_to_file";       // mat4d
inline constexpr const char* kMetaSceneUp = "fieldvol_scene_up";                // vec3d
inline constexpr const char* kMetaAxes = "fieldvol_axes";                       // string
// What a client needs to show the file as `render SCENE --volume` does (the Blender
// add-on reads it through `vdbtools info --json`): a JSON object, every vector in the
// file's axes: {"camera": {"eye", "look_at", "up": [x, y, z], "fov": degrees
// (vertical)}, "lights": [{"kind": "directional" | "point", "direction" | "position":
// [x, y, z], "color": [r, g, b], "intensity": I}] (the renderer's default light when the
// scene has none), "background": [r, g, b], "width", "height": pixels}.
inline constexpr const char* kMetaView = "fieldvol_view";                       // string
// On each grid written on the attribute support (not `density`), per grid: what its
// apron voxels hold, kApronExtrapolated or kApronField (files before this key: the field).
inline constexpr const char* kMetaAttributeApron = "fieldvol_attribute_apron";  // string
inline constexpr const char* kApronExtrapolated = "extrapolated from matter";
inline constexpr const char* kApronField = "field";
// On a stored scene field's grid: the field's name (a string; the grid is named for it).
inline constexpr const char* kMetaStoredField = "fieldvol_stored_field";       // string
// A part of a voxelisation in parts (voxelize --brick i/N; voxel/voxelize_parts.h),
// removed by the merge: which voxelisation (a hash of the scene's text, params and
// options), part i of N, the voxelisation's bricks and the part's, and --half (parts
// store full floats; the merge applies it); on each grid, its place in the file (OpenVDB's
// reader returns the grids by name). kPartDensityGrid: the density of a part
// whose --fields leave it out (the merge's apron reads it; not in the merged file).
inline constexpr const char* kMetaPartKey = "fieldvol_part_key";                // string
inline constexpr const char* kMetaPartIndex = "fieldvol_part_index";            // int32
inline constexpr const char* kMetaPartCount = "fieldvol_part_count";            // int32
inline constexpr const char* kMetaPartBricks = "fieldvol_part_bricks";          // int64
inline constexpr const char* kMetaPartOwnBricks = "fieldvol_part_own_bricks";   // int64
inline constexpr const char* kMetaPartHalf = "fieldvol_part_half";              // bool
inline constexpr const char* kMetaPartGridIndex = "fieldvol_part_grid_index";   // int32
inline constexpr const char* kPartDensityGrid = "fieldvol_part_density";
// Written by `voxelize --tolerance E` only (voxel/voxelizer.h, "voxelising to an error"):
inline constexpr const char* kMetaTolerance = "fieldvol_tolerance";            // double: E
inline constexpr const char* kMetaToleranceCriterion = "fieldvol_tolerance_criterion";  // string
inline constexpr const char* kMetaToleranceMet = "fieldvol_tolerance_met";     // bool
// The achieved error of the grids written: the largest RMS over the measured quantities
// (what the criterion compares with E), the largest p99, the largest max, and every
// quantity's statistics as text ("opacity rms R, p99 P, max M (N samples); color ...").
inline constexpr const char* kMetaAchievedError = "fieldvol_achieved_error";         // double
inline constexpr const char* kMetaAchievedErrorP99 = "fieldvol_achieved_error_p99";  // double
inline constexpr const char* kMetaAchievedErrorMax = "fieldvol_achieved_error_max";  // double
inline constexpr const char* kMetaAchievedErrors = "fieldvol_achieved_errors";       // string
// The value of kMetaToleranceCriterion.
inline constexpr const char* kToleranceCriterionDescription =
    "RMS over sample points in matter of |live - trilinear reconstruction| <= tolerance for "
    "the opacity and every attribute grid";
// The value of kMetaVoxelCentres.
inline constexpr const char* kVoxelCentresDescription =
    "voxel (i,j,k) is centred at world (i,j,k)*voxel_size";

// --- the density mapping ---------------------------------------------------------------
// 1 - 1e-6: the largest opacity the mapping represents exactly.
constexpr double kMaxOpacity = 1.0 - 1e-6;

// sigma for opacity O at sampling distance delta (> 0). Monotone, finite, >= 0.
double opacityToDensity(double opacity, double delta);
// The inverse: O = -expm1(-sigma * delta), clamped to [0, kMaxOpacity].
double densityToOpacity(double density, double delta);
// The largest density the mapping produces: -log(1 - kMaxOpacity) / delta.
double maxDensity(double delta);
// The renderer's form of the inverse, in float per sample: the optical depth of one
// Delta step, tau = sigma * Delta (0 for sigma <= 0 or NaN), and O = 1 - exp(-tau).
inline float densityToTau(float density, float delta) {
  return density > 0.f ? density * delta : 0.f;
}
inline float densityToOpacityF(float density, float delta) {
  return density > 0.f ? -std::expm1(-density * delta) : 0.f;
}

// A one-line description of the mapping, as stored under kMetaOpacityMapping.
const char* opacityMappingDescription();

}  // namespace fileio
