// A parsed and elaborated .cvg scene: the root spatial object, the named fields and
// objects, parameters, camera, lights and render settings.
#pragma once
#include "field/dag.h"
#include "field/diagnostics.h"
#include "field/spatial_object.h"
#include "field/vec3.h"

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace field {

struct Camera {
  Vec3 eye{0, 0, 3};
  Vec3 lookAt{0, 0, 0};
  Vec3 up{0, 1, 0};
  double fov = 40.0;  // vertical, degrees
  bool specified = false;
};

struct Light {
  enum class Kind { Directional, Point };
  Kind kind = Kind::Directional;
  Vec3 direction{-1, -1, -1};  // directional: direction the light travels
  Vec3 position{0, 0, 0};      // point
  Vec3 color{1, 1, 1};
  double intensity = 1.0;
};

struct RenderSettings {
  double samplingDistance = 0.01;  // the global Delta of section 4.2, world units
  double step = 0.0;               // renderer step; 0: use samplingDistance
  int width = 512, height = 512;
  int spp = 1;
  Vec3 background{0, 0, 0};
  bool hasBounds = false;          // explicit scene bounds (voxelize, framing)
  Vec3 boundsMin, boundsMax;
  // Ray-tree depth control (reflection and refraction, section 4.3).
  int maxDepth = 3;               // reflections / refractions along one path
  double minContribution = 0.01;  // no secondary ray below this colour weight
  double terminationOpacity = 0.995;  // a ray ends at this accumulated opacity
};

// A procedural tuple transfer function (o, r, g, b) = npr(p, O, R, G, B, L) applied to
// the scene's tuple at render time, after lighting (the paper's non-photorealistic
// texture, Figure 2(d)). Each output is a node over p and the tape inputs (Op::Var)
// kL, kO, kR, kG, kB: L is the illumination at the point, O, R, G, B the scene's
// opacity and colour there. Outputs the scene does not set are the identity.
struct NprFunction {
  static constexpr uint32_t kL = 0, kO = 1, kR = 2, kG = 3, kB = 4;
  bool enabled = false;
  NodeId opacity = kNoNode, red = kNoNode, green = kNoNode, blue = kNoNode;
};

struct Scene {
  std::shared_ptr<Dag> dag;
  SpatialObject root;  // the `scene = ...` term (or the union of all objects)
  std::map<std::string, NodeId> fields;
  std::map<std::string, SpatialObject> objects;
  std::map<std::string, double> params;  // final values after --set overrides
  Camera camera;
  std::vector<Light> lights;
  RenderSettings render;
  NprFunction npr;
  std::string path;  // the top-level file
  std::vector<std::string> files;  // every file read (top-level first, then includes)
  std::vector<DatasetPtr> datasets;  // every dataset the scene loaded (volume(...))
  // Every data file a builtin read: volume(), image(), images() frames, lut tables (the
  // tools refuse to write over any of them, or over `files`).
  std::vector<std::string> dataFiles;
  // What loading repaired, for the tools to print ("'x.vdb': grid 'density' holds 3
  // non-finite values (...), read as 0").
  std::vector<std::string> warnings;
};

// name=value overrides from the command line (--set). An override naming no `param`
// of the scene is an error. A key kFieldOverridePrefix + NAME (--field NAME=FILE.vdb,
// parseFieldOverride) replaces the definition of `field NAME` with the float grid NAME
// of the file, reconstructed trilinearly where the field was defined (objects'
// transforms apply to it as to the expression): post-classification, a field stored by
// `voxelize --store-fields NAME` with the transfer functions that use it still live.
// One naming no `field` of the scene is an error too.
using ParamOverrides = std::map<std::string, std::string>;
inline constexpr const char* kFieldOverridePrefix = "field:";

// Parse, resolve and elaborate a scene file. Throws SceneError (with file:line:column
// and a caret) on every lexical, syntax, name, arity, cycle and type error.
Scene loadScene(const std::string& path, const ParamOverrides& overrides = {});
// Same, from text in memory (`path` is used for messages and relative includes).
Scene parseScene(const std::string& path, const std::string& text,
                 const ParamOverrides& overrides = {});

// Parse "name=value" (as given to --set) into `out`; throws SceneError on bad syntax.
void parseOverride(const std::string& arg, ParamOverrides& out);
// Parse "NAME=FILE" (as given to --field) into `out` (the file made absolute, so it is
// read from where the command runs); throws SceneError on bad syntax.
void parseFieldOverride(const std::string& arg, ParamOverrides& out);

}  // namespace field
