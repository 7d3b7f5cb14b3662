// The scene's effect flags and blocks: the effect flags of objects (the flag
// attributes of an object block and the toggle(...) builtin, the one entry this file
// adds to the builtin table) and the camera, light, render and npr blocks, whose keys
// must be constants (npr: fields of O, R, G, B and L).
#include "elaborate.h"

#include <cmath>
#include <functional>

namespace field::lang {

// ---------------------------------------------------------------- effect flags
// vlib's vlToggle: which rays see an object. `visible` (primary rays), `in_reflections`
// (reflected and refracted rays), `casts_shadows` (shadow rays) scale the opacity that
// class of rays sees; `refracts` scales the refraction field; `receives_shadows` is an
// attribute (1: lit through shadow rays, 0: unoccluded) and is scaled too. Values are
// fields, clamped to [0, 1]; usually the constants 0 and 1.
bool Elaborator::isEffectFlag(const std::string& k) {
  return k == "visible" || k == "in_reflections" || k == "casts_shadows" || k == "refracts";
}

SpatialObject Elaborator::applyFlags(SpatialObject o, const std::map<std::string, NodeId>& flags) {
  Dag& d = *dag_;
  auto isOne = [&](NodeId f) { return d.isConst(f) && d.constValue(f) >= 1.0; };
  static const std::pair<const char*, RayClass> kViews[] = {
      {"visible", RayClass::Primary},
      {"in_reflections", RayClass::Secondary},
      {"casts_shadows", RayClass::Shadow}};
  for (const auto& [name, cls] : kViews) {
    auto it = flags.find(name);
    if (it == flags.end() || isOne(it->second)) continue;
    o.views[int(cls)] = d.mul(o.view(cls), clamp01(d, it->second));
  }
  for (const char* name : {"refracts", "receives_shadows"}) {
    auto it = flags.find(name);
    if (it == flags.end() || isOne(it->second)) continue;
    const std::string attr = std::string(name) == "refracts" ? "refraction" : name;
    if (attr == "refraction" && !o.has(attr)) continue;  // refracts nothing anyway
    o.attributes[attr] = d.mul(o.getOrDefault(d, attr), clamp01(d, it->second));
  }
  return o;
}

namespace {

const std::vector<std::string>& toggleOptions() {
  static const std::vector<std::string> k = {"visible", "in_reflections", "casts_shadows",
                                             "receives_shadows", "refracts"};
  return k;
}

// toggle(object, visible = 0, casts_shadows = 1, ...): the object with effect flags.
Value toggle(Call& c) {
  SpatialObject o = c.object(0);
  if (c.a.named.empty()) {
    std::string list;
    for (const std::string& k : toggleOptions()) list += (list.empty() ? "" : ", ") + k;
    throw SceneError(c.e.loc, "'toggle' without flags does nothing (flags: " + list + ")");
  }
  std::map<std::string, NodeId> flags;
  for (const auto& [key, x] : c.a.named) {
    Value f = c.el.eval(*x, c.sc);
    if (f.type != Type::Scalar)
      throw SceneError(x->loc, "flag '" + key + "' must be a scalar, found " + typeName(f.type));
    flags[key] = f.s;
  }
  return Value::object(c.el.applyFlags(o, flags));
}

}  // namespace

std::vector<Builtin> sceneBuiltins() {
  return {entryWithOptions("toggle", toggleOptions(), Arity::exactly(1),
                           "one object and flags, e.g. toggle(tank, visible = 0)", toggle)};
}

// ---------------------------------------------------------------- blocks

namespace {

using Handler = std::function<void(const BlockEntry&)>;

// Runs each entry's key handler; unknown and repeated keys are errors.
void runBlock(const Stmt& st, const std::string& blockName,
              const std::vector<std::pair<std::string, Handler>>& keys) {
  std::map<std::string, const BlockEntry*> seen;
  for (const BlockEntry& e : st.entries) {
    const Handler* h = nullptr;
    std::string list;
    for (const auto& k : keys) {
      list += (list.empty() ? "" : ", ") + k.first;
      if (k.first == e.key) h = &k.second;
    }
    if (!h) throw SceneError(e.keyLoc, "unknown key '" + e.key + "' in " + blockName + " (keys: " + list + ")");
    auto it = seen.find(e.key);
    if (it != seen.end())
      throw SceneError(e.keyLoc, "key '" + e.key + "' set twice in " + blockName + " (first at " +
                                     locString(it->second->keyLoc) + ")");
    seen[e.key] = &e;
    (*h)(e);
  }
}

// A block entry's constant value, named by its key in messages.
double num(Elaborator& el, const BlockEntry& e) {
  return el.constScalar(*e.value, nullptr, "'" + e.key + "'");
}
Vec3 vec3(Elaborator& el, const BlockEntry& e) {
  return el.constVec(*e.value, nullptr, "'" + e.key + "'");
}
double positive(Elaborator& el, const BlockEntry& e) {
  return el.constPositive(*e.value, nullptr, "'" + e.key + "'");
}
int positiveInt(Elaborator& el, const BlockEntry& e) {
  double v = num(el, e);
  if (!(v >= 1) || v != std::floor(v) || v > 1e6)
    throw SceneError(e.value->loc, "'" + e.key + "' must be a positive integer");
  return static_cast<int>(v);
}
Vec3 nonZero(Elaborator& el, const BlockEntry& e) {
  Vec3 v = vec3(el, e);
  if (!(v.length() > 0)) throw SceneError(e.value->loc, "'" + e.key + "' must be non-zero");
  return v;
}

}  // namespace

// npr { opacity = ...  red = ...  green = ...  blue = ... }: the names O, R, G, B (the
// scene's opacity and colour at p) and L (the illumination at p) are in scope.
void Elaborator::buildNpr(const Stmt& st) {
  Scope sc;
  Dag& d = *dag_;
  NprFunction& f = scene_.npr;
  sc.vars["L"] = Value::scalar(d.var(NprFunction::kL));
  sc.vars["O"] = Value::scalar(d.var(NprFunction::kO));
  sc.vars["R"] = Value::scalar(d.var(NprFunction::kR));
  sc.vars["G"] = Value::scalar(d.var(NprFunction::kG));
  sc.vars["B"] = Value::scalar(d.var(NprFunction::kB));
  f.enabled = true;
  f.opacity = sc.vars["O"].s;
  f.red = sc.vars["R"].s;
  f.green = sc.vars["G"].s;
  f.blue = sc.vars["B"].s;
  std::set<std::string> seen;
  for (const BlockEntry& e : st.entries) {
    NodeId* slot = e.key == "opacity" ? &f.opacity
                   : e.key == "red"   ? &f.red
                   : e.key == "green" ? &f.green
                   : e.key == "blue"  ? &f.blue
                                      : nullptr;
    if (!slot)
      throw SceneError(e.keyLoc, "unknown npr key '" + e.key + "'" +
                                     suggestion(e.key, {"opacity", "red", "green", "blue"}) +
                                     " (keys: opacity, red, green, blue)");
    if (!seen.insert(e.key).second) throw SceneError(e.keyLoc, "npr key '" + e.key + "' set twice");
    Value v = eval(*e.value, &sc);
    if (v.type != Type::Scalar)
      throw SceneError(e.value->loc, "npr " + e.key + " must be a scalar, found " + typeName(v.type));
    *slot = v.s;
  }
}

void Elaborator::buildCamera(const Stmt& st) {
  Camera& c = scene_.camera;
  c.specified = true;
  runBlock(st, "the camera block",
           {{"eye", [&](const BlockEntry& e) { c.eye = vec3(*this, e); }},
            {"look_at", [&](const BlockEntry& e) { c.lookAt = vec3(*this, e); }},
            {"up", [&](const BlockEntry& e) { c.up = nonZero(*this, e); }},
            {"fov", [&](const BlockEntry& e) {
               c.fov = num(*this, e);
               if (!(c.fov > 0 && c.fov < 180))
                 throw SceneError(e.value->loc, "'fov' must be between 0 and 180 degrees");
             }}});
  if ((c.eye - c.lookAt).length() == 0)
    throw SceneError(st.loc, "the camera's eye and look_at coincide");
}

void Elaborator::buildLight(const Stmt& st) {
  Light l;
  std::vector<std::pair<std::string, Handler>> keys;
  if (st.name == "directional") {
    l.kind = Light::Kind::Directional;
    keys.push_back({"direction", [&](const BlockEntry& e) { l.direction = nonZero(*this, e); }});
  } else {
    l.kind = Light::Kind::Point;
    keys.push_back({"position", [&](const BlockEntry& e) { l.position = vec3(*this, e); }});
  }
  keys.push_back({"color", [&](const BlockEntry& e) { l.color = vec3(*this, e); }});
  keys.push_back({"intensity", [&](const BlockEntry& e) { l.intensity = num(*this, e); }});
  runBlock(st, "the " + st.name + " light block", keys);
  scene_.lights.push_back(l);
}

void Elaborator::buildRender(const Stmt& st) {
  RenderSettings& r = scene_.render;
  runBlock(st, "the render block",
           {{"sampling_distance", [&](const BlockEntry& e) { r.samplingDistance = positive(*this, e); }},
            {"step", [&](const BlockEntry& e) {
               r.step = num(*this, e);
               if (!(r.step >= 0)) throw SceneError(e.value->loc, "'step' must not be negative");
             }},
            {"width", [&](const BlockEntry& e) { r.width = positiveInt(*this, e); }},
            {"height", [&](const BlockEntry& e) { r.height = positiveInt(*this, e); }},
            {"spp", [&](const BlockEntry& e) { r.spp = positiveInt(*this, e); }},
            {"background", [&](const BlockEntry& e) { r.background = vec3(*this, e); }},
            {"max_depth", [&](const BlockEntry& e) {
               double v = num(*this, e);
               if (!(v >= 0 && v <= 64 && v == std::floor(v)))
                 throw SceneError(e.value->loc, "'max_depth' must be an integer in [0, 64]");
               r.maxDepth = int(v);
             }},
            {"min_contribution", [&](const BlockEntry& e) {
               r.minContribution = num(*this, e);
               if (!(r.minContribution >= 0 && r.minContribution <= 1))
                 throw SceneError(e.value->loc, "'min_contribution' must be in [0, 1]");
             }},
            {"termination_opacity", [&](const BlockEntry& e) {
               r.terminationOpacity = num(*this, e);
               if (!(r.terminationOpacity > 0 && r.terminationOpacity <= 1))
                 throw SceneError(e.value->loc, "'termination_opacity' must be in (0, 1]");
             }},
            {"bounds", [&](const BlockEntry& e) {
               const Expr& t = *e.value;
               if (t.kind != Expr::Kind::Tuple || t.args.size() != 6)
                 throw SceneError(t.loc, "'bounds' must be 6 numbers (xmin, ymin, zmin, xmax, ymax, zmax)");
               double b[6];
               for (int i = 0; i < 6; ++i) b[i] = constScalar(*t.args[i], nullptr, "a 'bounds' value");
               if (!(b[0] < b[3] && b[1] < b[4] && b[2] < b[5]))
                 throw SceneError(t.loc, "'bounds' minimum must be below its maximum on every axis");
               r.hasBounds = true;
               r.boundsMin = {b[0], b[1], b[2]};
               r.boundsMax = {b[3], b[4], b[5]};
             }}});
}

}  // namespace field::lang
