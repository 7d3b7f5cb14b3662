#include "field/spatial_object.h"

namespace field {

const std::vector<AttributeInfo>& standardAttributes() {
  static const std::vector<AttributeInfo> kAttrs = {
      {"opacity", 0.0, "opacity for the global sampling distance, in [0, 1]"},
      {"red", 1.0, "red reflectance, [0, 1]"},
      {"green", 1.0, "green reflectance, [0, 1]"},
      {"blue", 1.0, "blue reflectance, [0, 1]"},
      {"ambient", 0.2, "ambient coefficient ka"},
      {"diffuse", 0.8, "diffuse coefficient kd"},
      {"specular", 0.2, "specular coefficient ks"},
      {"shininess", 20.0, "specular (Phong) exponent"},
      {"reflection", 0.0, "proportion of light reflected, [0, 1]"},
      {"refraction", 0.0, "proportion of light refracted, [0, 1]"},
      {"ior", 1.0, "relative refractive index (1: no bending)"},
      {"geometry", 0.0, "field whose gradient gives normals (default: opacity)"},
      {"receives_shadows", 1.0,
       "1: lights reach the object through shadow rays; 0: unoccluded (no shadows on it)"},
  };
  return kAttrs;
}

bool isStandardAttribute(const std::string& name) {
  for (const auto& a : standardAttributes())
    if (name == a.name) return true;
  return false;
}

double attributeDefault(const std::string& name) {
  for (const auto& a : standardAttributes())
    if (name == a.name) return a.defaultValue;
  return 0.0;
}

std::optional<NodeId> SpatialObject::get(const std::string& name) const {
  if (name == "opacity") return opacity;
  auto it = attributes.find(name);
  if (it == attributes.end()) return std::nullopt;
  return it->second;
}

const char* rayClassName(RayClass c) {
  switch (c) {
    case RayClass::Primary: return "primary";
    case RayClass::Secondary: return "secondary";
    case RayClass::Shadow: return "shadow";
  }
  return "?";
}

NodeId SpatialObject::anyView(Dag& dag) const {
  if (!hasViews() || viewsWithinMatter) return opacity;
  NodeId r = view(RayClass::Primary);
  for (int c = 1; c < kNumRayClasses; ++c) {
    NodeId v = view(RayClass(c));
    if (v != r) r = dag.max(r, v);
  }
  return r;
}

NodeId SpatialObject::getOrDefault(Dag& dag, const std::string& name) const {
  if (auto n = get(name)) return *n;
  if (name == "geometry") return opacity;
  return dag.constant(attributeDefault(name));
}

}  // namespace field
