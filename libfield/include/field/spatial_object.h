// A spatial object o = (O, A1, ..., Ak): an opacity field plus named attribute fields,
// each a node of one shared Dag.
//
// Only attributes the scene sets are stored. An unset attribute is a constant default
// (attributeDefault), never evaluated per point: "model only what a scene needs".
#pragma once
#include "field/dag.h"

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
  NodeId opacity = kNoNode;
  std::map<std::string, NodeId> attributes;  // set attributes only, never "opacity"

  bool has(const std::string& name) const { return attributes.count(name) != 0; }
  // The attribute's node, or nullopt when unset (use attributeDefault).
  std::optional<NodeId> get(const std::string& name) const;
  // The attribute's node, materialising the constant default when unset. For
  // `geometry`, the opacity node.
  NodeId getOrDefault(Dag& dag, const std::string& name) const;
};

}  // namespace field
