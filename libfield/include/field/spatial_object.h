// A spatial object o = (O, A1, ..., Ak): an opacity field plus named attribute fields,
// each a node of one shared Dag.
//
// Only attributes the scene sets are stored. An unset attribute is a constant default
// (attributeDefault), never evaluated per point: "model only what a scene needs".
#pragma once
#include "field/dag.h"
#include "field/ray_class.h"

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace field {

struct AttributeInfo {
  const char* name;
  double defaultValue;
  const char* meaning;
};

// vlib's ten fields (opacity first) plus `geometry`. Users may add any other name.
const std::vector<AttributeInfo>& standardAttributes();
// Default of a standard attribute; 0 for user-named attributes. `geometry` has no
// constant default: when unset, normals come from the opacity field.
double attributeDefault(const std::string& name);
bool isStandardAttribute(const std::string& name);

struct SpatialObject {
  NodeId opacity = kNoNode;  // the matter: what CVG selects attributes by
  std::map<std::string, NodeId> attributes;  // set attributes only, never "opacity"
  // The opacity each class of rays sees (effect flags: an object invisible to primary
  // rays that still casts a shadow has views[Primary] = 0). kNoNode: `opacity`. CVG
  // combines each view with the operator's opacity rule, so a view of a composite is
  // the composite of its parts' views.
  NodeId views[kNumRayClasses] = {kNoNode, kNoNode, kNoNode};
  // Every view is at most `opacity` everywhere: flags only scale opacity down, and
  // every CVG operator but difference is monotone in its operands' opacities.
  bool viewsWithinMatter = true;
  NodeId view(RayClass c) const {
    NodeId v = views[int(c)];
    return v == kNoNode ? opacity : v;
  }
  bool hasViews() const {
    for (NodeId v : views)
      if (v != kNoNode && v != opacity) return true;
    return false;
  }
  // Where any class of rays may see matter: `opacity` when the views stay within it,
  // else the max over the distinct views. Bounds, empty-space skipping and voxelize's
  // `density` grid use it.
  NodeId anyView(Dag& dag) const;
  // The same object with every node (opacity, views, attributes) mapped by f.
  template <class F>
  SpatialObject mapNodes(F&& f) const {
    SpatialObject r;
    r.opacity = f(opacity);
    for (int c = 0; c < kNumRayClasses; ++c)
      if (views[c] != kNoNode) r.views[c] = f(views[c]);
    for (const auto& kv : attributes) r.attributes[kv.first] = f(kv.second);
    r.viewsWithinMatter = viewsWithinMatter;
    return r;
  }

  bool has(const std::string& name) const { return attributes.count(name) != 0; }
  // The attribute's node, or nullopt when unset (use attributeDefault).
  std::optional<NodeId> get(const std::string& name) const;
  // The attribute's node, materialising the constant default when unset. For
  // `geometry`, the opacity node.
  NodeId getOrDefault(Dag& dag, const std::string& name) const;
};

}  // namespace field
