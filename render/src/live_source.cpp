#include "render/live_source.h"

#include "field/batch_eval.h"
#include "field/gradient_eval.h"
#include "field/interval_eval.h"
#include "field/program.h"
#include "field/region_programs.h"
#include "field/tape.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <stdexcept>
#include <vector>

namespace render {

namespace {

// One compiled field: a constant, or a program and its tape, and (for programs worth
// it) the same shortened per region of the bounds.
struct CompiledField {
  bool constant = true;
  float value = 0.f;
  field::Program program;
  field::Tape tape;  // (compiled where there are no regions)
  std::shared_ptr<const field::RegionPrograms> regions;
  static constexpr size_t kMinRegionProgram = 16;  // instructions
  // Deeper octrees for longer programs (many small objects): 16, 32, 64 cells a side.
  // A shading field's (`pointsOnly`) stops at 32: it is sampled at shaded samples only,
  // the opacity at every sample of every shadow ray too (100 000 blobs at 256^2: depth 5
  // instead of 6 cut the set-up 13.3 -> 10.7 s and the peak 4.2 -> 3.4 GB, the rendering
  // 16.2 -> 16.0 s; depth 4: set-up 8.6 s, rendering 17.1 s).
  static int regionDepth(const field::Program& p, bool pointsOnly = false) {
    return p.size() < 1000 ? 4 : p.size() < 50000 || pointsOnly ? 5 : 6;
  }
  // `box`: the bounds in the local frame (null: no regions); `support`: the opacity's
  // regions, for a field asked for only where there is matter, and only at points (its
  // octree keeps tapes, not programs).
  // `budget`: instructions the scene's octrees may still store (this one's are taken).
  static CompiledField make(const field::Dag& dag, field::NodeId node, const field::Box* box,
                            const field::RegionPrograms* support, size_t& budget) {
    CompiledField f;
    f.program = field::Program::compile(dag, node);
    if (f.program.isConstant()) {
      f.value = static_cast<float>(f.program.constantValue());
      return f;
    }
    f.constant = false;
    if (box && f.program.size() >= kMinRegionProgram)
      f.regions = std::make_shared<field::RegionPrograms>(
          f.program, *box, regionDepth(f.program, support != nullptr), support,
          support ? field::RegionPrograms::Queries::Points   // shading: sampled, not bounded
                  : field::RegionPrograms::Queries::PointsAndBoxes, budget);
    else  // (with regions every point is evaluated by a region's tape: the root's outside)
      f.tape = field::Tape::compile(f.program);
    if (f.regions) budget -= std::min(budget, f.regions->instructionsStored());
    return f;
  }
  static CompiledField fixed(double v) {
    CompiledField f;
    f.value = static_cast<float>(v);
    return f;
  }
};

// The runs [i, j) of consecutive points in one region of `rp`: f(region's tape, i, j).
template <class F>
void forEachRun(const field::RegionPrograms& rp, const float* x, const float* y, const float* z,
                size_t n, F&& f) {
  for (size_t i = 0; i < n;) {
    const auto& r = rp.at(x[i], y[i], z[i]);
    size_t j = i + 1;
    while (j < n && &rp.at(x[j], y[j], z[j]) == &r) ++j;
    f(*r.tape, i, j);
    i = j;
  }
}

constexpr int kNumShading = 11;
// The instructions a scene's region octrees may store together (4 GiB of programs):
// twice one octree's own cap, which 100 000 blobs' opacity takes 58 M of.
constexpr size_t kOctreeBudget = 2 * field::RegionPrograms::kBudgetMax;
const char* kShadingNames[kNumShading] = {"red",      "green",     "blue",       "ambient",
                                          "diffuse",  "specular",  "shininess",  "reflection",
                                          "refraction", "ior",     "receives_shadows"};

}  // namespace

struct LiveSource::Compiled {
  dvec3 origin{0, 0, 0};  // of the local frame the fields are compiled in
  // The opacity each class of rays sees (the same tape for every class unless the
  // scene has effect flags), and where any class sees matter (for maxOpacity).
  CompiledField opacity[field::kNumRayClasses];
  field::Program anyOpacity;
  std::shared_ptr<const field::RegionPrograms> anyRegions;  // anyOpacity's
  bool hasViews = false;
  CompiledField shading[kNumShading];
  CompiledField geometry;  // its gradient gives the normal; its value is the iso scalar
};

namespace {

class LiveSampler : public FieldSampler {
 public:
  LiveSampler(std::shared_ptr<const LiveSource::Compiled> c, RayClass cls)
      : c_(std::move(c)), op_(c_->opacity[int(cls)]) {
    // Evaluators of a field with regions are bound per run of points to the regions'
    // tapes: unbound until then (the whole tape's register file can take megabytes).
    auto batch = [](const CompiledField& f) {
      return f.regions ? std::make_unique<field::BatchEvaluator>()
                       : std::make_unique<field::BatchEvaluator>(f.tape);
    };
    if (!op_.constant) opacity_ = batch(op_);
    for (int i = 0; i < kNumShading; ++i)
      if (!c_->shading[i].constant) shadingEval_[i] = batch(c_->shading[i]);
    if (!c_->geometry.constant) {
      gradient_ = c_->geometry.regions ? std::make_unique<field::GradientEvaluator>()
                                       : std::make_unique<field::GradientEvaluator>(c_->geometry.tape);
      geometryValue_ = batch(c_->geometry);
    }
    // (Bound per box to a region's program where there are regions: sized for those.)
    interval_ = c_->anyRegions ? std::make_unique<field::IntervalEvaluator>()
                               : std::make_unique<field::IntervalEvaluator>(c_->anyOpacity);
    if (!op_.constant)
      ownInterval_ = op_.regions ? std::make_unique<field::IntervalEvaluator>()
                                 : std::make_unique<field::IntervalEvaluator>(op_.program);
    scratch_.resize(field::BatchEvaluator::kLanes);
  }

  void opacity(const float* x, const float* y, const float* z, float* out, size_t n) override {
    if (op_.constant) {
      std::fill(out, out + n, std::clamp(op_.value, 0.f, 1.f));
      return;
    }
    eval(op_, *opacity_, x, y, z, out, n);
    for (size_t i = 0; i < n; ++i) out[i] = std::clamp(out[i], 0.f, 1.f);
  }

  void scalar(const float* x, const float* y, const float* z, float* out, size_t n) override {
    if (c_->geometry.constant) std::fill(out, out + n, c_->geometry.value);
    else eval(c_->geometry, *geometryValue_, x, y, z, out, n);
  }

  void shading(const float* x, const float* y, const float* z, size_t n,
               ShadingBlock& o) override {
    float* dst[kNumShading] = {o.r,    o.g,    o.b,    o.ka,  o.kd,  o.ks,
                               o.shin, o.refl, o.refr, o.ior, o.recv};
    for (int i = 0; i < kNumShading; ++i) {
      if (c_->shading[i].constant) std::fill(dst[i], dst[i] + n, c_->shading[i].value);
      else eval(c_->shading[i], *shadingEval_[i], x, y, z, dst[i], n);
    }
    if (gradient_) {
      if (scratch_.size() < n) scratch_.resize(n);
      const CompiledField& g = c_->geometry;
      if (!g.regions) {
        gradient_->eval(x, y, z, scratch_.data(), o.gx, o.gy, o.gz, n);
      } else {
        forEachRun(*g.regions, x, y, z, n, [&](const field::Tape& t, size_t i, size_t j) {
          gradient_->bind(t);
          gradient_->eval(x + i, y + i, z + i, scratch_.data() + i, o.gx + i, o.gy + i,
                          o.gz + i, j - i);
        });
      }
    } else {
      std::fill(o.gx, o.gx + n, 0.f);
      std::fill(o.gy, o.gy + n, 0.f);
      std::fill(o.gz, o.gz + n, 0.f);
    }
  }

  bool tauRange(const Aabb& b, float& lo, float& hi) override {
    field::Interval r(op_.value);
    if (!op_.constant) {
      const field::Box box{{b.lo.x, b.lo.y, b.lo.z}, {b.hi.x, b.hi.y, b.hi.z}};
      if (op_.regions) ownInterval_->bind(op_.regions->find(box).program);
      r = ownInterval_->enclose(box);
    }
    const double olo = std::clamp(r.lo, 0.0, 1.0), ohi = std::clamp(r.hi, 0.0, 1.0);
    if (!(olo <= ohi)) return false;  // (NaN bounds: unknown)
    lo = float(-std::log1p(-olo));     // tau = -ln(1 - O), monotone; O = 1 gives inf
    hi = float(-std::log1p(-ohi));
    return true;
  }

  // Bounds every class's opacity: one occupancy grid serves every class of rays.
  double maxOpacity(const Aabb& b) override {
    if (c_->anyOpacity.isConstant()) return std::clamp<double>(c_->anyOpacity.constantValue(), 0, 1);
    const dvec3 o = c_->origin;  // world box -> local frame
    const field::Box box{{b.lo.x - o.x, b.lo.y - o.y, b.lo.z - o.z},
                         {b.hi.x - o.x, b.hi.y - o.y, b.hi.z - o.z}};
    if (c_->anyRegions) interval_->bind(c_->anyRegions->find(box).program);
    field::Interval r = interval_->enclose(box);
    return std::clamp(r.hi, 0.0, 1.0);
  }

 private:
  // A field's values at n points, by region where it has regions.
  static void eval(const CompiledField& f, field::BatchEvaluator& be, const float* x,
                   const float* y, const float* z, float* out, size_t n) {
    if (!f.regions) {
      be.eval(x, y, z, out, n);
      return;
    }
    forEachRun(*f.regions, x, y, z, n, [&](const field::Tape& t, size_t i, size_t j) {
      be.bind(t);
      be.eval(x + i, y + i, z + i, out + i, j - i);
    });
  }

  std::shared_ptr<const LiveSource::Compiled> c_;
  const CompiledField& op_;  // this sampler's class of rays
  std::unique_ptr<field::BatchEvaluator> opacity_;
  std::unique_ptr<field::BatchEvaluator> shadingEval_[kNumShading];
  std::unique_ptr<field::GradientEvaluator> gradient_;
  std::unique_ptr<field::BatchEvaluator> geometryValue_;
  std::unique_ptr<field::IntervalEvaluator> interval_;
  std::unique_ptr<field::IntervalEvaluator> ownInterval_;  // this class's opacity
  std::vector<float> scratch_;
};

}  // namespace

LiveSource::LiveSource(const field::Scene& scene, const Aabb& bounds)
    : delta_(scene.render.samplingDistance) {
  rayTree_.maxDepth = scene.render.maxDepth;
  rayTree_.minContribution = scene.render.minContribution;
  rayTree_.terminationAlpha = scene.render.terminationOpacity;
  if (!bounds.empty()) {
    bounds_ = bounds;
  } else if (scene.render.hasBounds) {
    bounds_.lo = {scene.render.boundsMin.x, scene.render.boundsMin.y, scene.render.boundsMin.z};
    bounds_.hi = {scene.render.boundsMax.x, scene.render.boundsMax.y, scene.render.boundsMax.z};
  } else {
    const double R = 1e3;
    Aabb search;
    search.lo = dvec3(-R);
    search.hi = dvec3(R);
    bounds_ = opacityBounds(scene, search, 12);
    if (!bounds_.empty()) {
      bool touches = false;
      for (int k = 0; k < 3; ++k)
        touches |= bounds_.lo[k] <= -R || bounds_.hi[k] >= R;
      if (touches)
        throw std::runtime_error(
            "the scene's opacity is not provably zero outside a finite box (searched "
            "[-1000, 1000]^3); give the scene render { bounds = (x0,y0,z0, x1,y1,z1) }");
    }
  }
  // Compile every field in the local frame centred on the bounds when the object sits
  // far from the world origin (where float coordinates would lose its detail).
  origin_ = localFrameOrigin(bounds_);
  field::Dag& dag = *scene.dag;
  std::unordered_map<field::NodeId, field::NodeId> memo;
  auto local = [&](field::NodeId n) {
    if (origin_ == dvec3(0)) return n;
    return dag.substitute(n, dag.add(dag.x(), dag.constant(origin_.x)),
                          dag.add(dag.y(), dag.constant(origin_.y)),
                          dag.add(dag.z(), dag.constant(origin_.z)), memo);
  };
  auto c = std::make_shared<Compiled>();
  const field::Box localBounds{
      {bounds_.lo.x - origin_.x, bounds_.lo.y - origin_.y, bounds_.lo.z - origin_.z},
      {bounds_.hi.x - origin_.x, bounds_.hi.y - origin_.y, bounds_.hi.z - origin_.z}};
  const field::Box* box = bounds_.empty() ? nullptr : &localBounds;
  const field::SpatialObject& o = scene.root;
  // One budget for every octree of the scene (each also capped alone): a scene whose
  // classes of rays see different opacities, each of millions of instructions, cannot
  // take gigabytes per class.
  size_t budget = kOctreeBudget;
  for (int k = 0; k < field::kNumRayClasses; ++k) {
    const field::NodeId v = o.view(RayClass(k));
    const field::NodeId first = o.view(RayClass::Primary);
    c->opacity[k] = k > 0 && v == first ? c->opacity[0] : CompiledField::make(dag, local(v), box, nullptr, budget);
  }
  c->hasViews = o.hasViews();
  const field::NodeId any = o.anyView(dag);
  if (any == o.view(RayClass::Primary)) {
    c->anyOpacity = c->opacity[0].program;
    c->anyRegions = c->opacity[0].regions;
  } else {
    c->anyOpacity = field::Program::compile(dag, local(any));
    if (box) {
      c->anyRegions = std::make_shared<field::RegionPrograms>(
          c->anyOpacity, *box, CompiledField::regionDepth(c->anyOpacity), nullptr,
          field::RegionPrograms::Queries::PointsAndBoxes, budget);
      budget -= std::min(budget, c->anyRegions->instructionsStored());
    }
  }
  // Shading is asked for only where some class sees matter.
  const field::RegionPrograms* support = c->anyRegions.get();
  for (int i = 0; i < kNumShading; ++i) {
    auto n = o.get(kShadingNames[i]);
    c->shading[i] = n ? CompiledField::make(dag, local(*n), box, support, budget)
                      : CompiledField::fixed(field::attributeDefault(kShadingNames[i]));
  }
  auto g = o.get("geometry");
  const field::NodeId geo = g ? *g : o.opacity;
  if (geo == o.view(RayClass::Primary) && c->opacity[0].regions) {
    // The opacity's own octree: its regions' tapes are all the sampler evaluates (a
    // whole tape of its own would go unused; 100 000 blobs: a second of set-up).
    c->geometry.constant = false;
    c->geometry.regions = c->opacity[0].regions;
  } else {
    c->geometry = CompiledField::make(dag, local(geo), geo == o.view(RayClass::Primary) ? nullptr : box,
                                      support, budget);
  }
  c->origin = origin_;
  compiled_ = c;
}

LiveSource::~LiveSource() = default;

std::unique_ptr<FieldSampler> LiveSource::makeSampler() const {
  return std::make_unique<LiveSampler>(compiled_, RayClass::Primary);
}

std::unique_ptr<FieldSampler> LiveSource::makeSampler(RayClass c) const {
  return std::make_unique<LiveSampler>(compiled_, c);
}

bool LiveSource::hasViews() const { return compiled_->hasViews; }

Aabb opacityBounds(const field::Scene& scene, const Aabb& search, int depth) {
  field::Program prog = field::Program::compile(*scene.dag, scene.root.anyView(*scene.dag));
  field::IntervalEvaluator ie(prog);
  std::vector<Aabb> level{search}, next;
  Aabb result;
  for (int d = 0; d <= depth && !level.empty(); ++d) {
    next.clear();
    for (const Aabb& b : level) {
      field::Interval r = ie.eval({b.lo.x, b.hi.x}, {b.lo.y, b.hi.y}, {b.lo.z, b.hi.z});
      if (!(r.hi > 0)) continue;
      if (d == depth || level.size() > 20000) {
        result.extend(b.lo);
        result.extend(b.hi);
        continue;
      }
      dvec3 c = b.center();
      for (int k = 0; k < 8; ++k) {
        Aabb s;
        for (int a = 0; a < 3; ++a) {
          bool hi = (k >> a) & 1;
          s.lo[a] = hi ? c[a] : b.lo[a];
          s.hi[a] = hi ? b.hi[a] : c[a];
        }
        next.push_back(s);
      }
    }
    level.swap(next);
  }
  return result;
}

}  // namespace render
