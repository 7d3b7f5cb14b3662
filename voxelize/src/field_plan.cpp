// The voxeliser's field plan (field_plan.h) and availableFields (voxelizer.h).
#include "field_plan.h"

#include "fileio/grid_contract.h"

#include "field/ray_class.h"

#include <algorithm>
#include <iterator>
#include <set>

namespace voxel {

namespace {

static_assert(fileio::kNumViewGrids == field::kNumRayClasses, "one view grid per class of rays");

bool isColorComponent(const std::string& f) {
  return std::find(std::begin(fileio::kColorComponents), std::end(fileio::kColorComponents), f) !=
         std::end(fileio::kColorComponents);
}

}  // namespace

std::vector<std::string> availableFields(const field::Scene& scene) {
  std::vector<std::string> out{fileio::kDensityGrid};
  if (scene.root.hasViews()) {  // the views that differ from what any class sees
    const field::NodeId any = scene.root.anyView(*scene.dag);
    for (int c = 0; c < field::kNumRayClasses; ++c)
      if (scene.root.view(field::RayClass(c)) != any) out.push_back(fileio::kViewGrids[c]);
  }
  const auto& attrs = scene.root.attributes;
  if (std::any_of(std::begin(fileio::kColorComponents), std::end(fileio::kColorComponents),
                  [&](const char* c) { return attrs.count(c) > 0; }))
    out.push_back(fileio::kColorGrid);
  for (auto& kv : attrs)
    if (!isColorComponent(kv.first)) out.push_back(kv.first);
  return out;
}

std::vector<Plan> planFields(const field::Scene& scene, const Options& opt) {
  const double delta = scene.render.samplingDistance;
  const auto& attrs = scene.root.attributes;
  std::vector<std::string> avail = availableFields(scene);
  std::vector<std::string> wanted = opt.fields.empty() ? avail : opt.fields;
  std::vector<Plan> plans;
  std::set<std::string> seen;
  for (std::string f : wanted) {
    if (f == "opacity") f = fileio::kDensityGrid;
    if (!seen.insert(f).second) continue;
    bool ok = std::find(avail.begin(), avail.end(), f) != avail.end() ||
              (isColorComponent(f) && attrs.count(f));
    if (!ok) {
      std::string list;
      for (auto& a : avail) list += (list.empty() ? "" : ", ") + a;
      std::string why = f == fileio::kColorGrid ? " (the scene sets none of red, green, blue)"
                                                : " (the scene does not set it)";
      throw VoxelizeError("unknown field '" + f + "' in --fields" + why + "; available: " + list);
    }
    Plan p;
    p.name = f;
    if (f == fileio::kDensityGrid) {
      p.kind = Plan::Density;
    } else if (f == fileio::kColorGrid) {
      p.kind = Plan::Color;
      for (const char* c : fileio::kColorComponents) {
        p.spec.fields.push_back(c);
        auto it = attrs.find(c);
        p.spec.nodes.push_back(it == attrs.end() ? field::kNoNode : it->second);
        p.spec.constants.push_back(float(field::attributeDefault(c)));
      }
    } else if (int v = fileio::viewGridIndex(f); v >= 0) {
      // sigma of one class's view, as an expression: -ln(1 - clamp(O, 0, cap)) / Delta
      // (opacityToDensity), sampled on the density support like an attribute.
      field::Dag& d = *scene.dag;
      field::NodeId O = d.clamp(scene.root.view(field::RayClass(v)), d.constant(0),
                                d.constant(fileio::kMaxOpacity));
      p.kind = Plan::Float;
      p.spec.fields.push_back(f);
      p.spec.nodes.push_back(
          d.div(d.neg(d.make(field::Op::Log, d.sub(d.constant(1), O))), d.constant(delta)));
      p.spec.constants.push_back(0.f);
    } else {
      p.kind = Plan::Float;
      p.spec.fields.push_back(f);
      p.spec.nodes.push_back(attrs.at(f));
      p.spec.constants.push_back(float(field::attributeDefault(f)));
    }
    p.spec.name = f;
    plans.push_back(std::move(p));
  }
  for (const std::string& f : opt.storedFields) {
    auto it = scene.fields.find(f);
    if (it == scene.fields.end()) {
      std::string list;
      for (auto& kv : scene.fields) list += (list.empty() ? "" : ", ") + kv.first;
      throw VoxelizeError("unknown field '" + f + "' in --store-fields (the scene declares no `field " +
                          f + "`); its fields: " + (list.empty() ? std::string("none") : list));
    }
    if (!seen.insert(f).second ||
        std::find(avail.begin(), avail.end(), f) != avail.end() || fileio::viewGridIndex(f) >= 0 ||
        f == fileio::kPartDensityGrid)
      throw VoxelizeError("--store-fields " + f + ": a grid of that name is written already "
                          "(a field stored under the name of another grid cannot be told apart)");
    Plan p;
    p.name = f;
    p.kind = Plan::Float;
    p.stored = true;
    p.spec.name = f;
    p.spec.fields.push_back(f);
    p.spec.nodes.push_back(it->second);
    p.spec.constants.push_back(0.f);
    plans.push_back(std::move(p));
  }
  return plans;
}

}  // namespace voxel
