// The ray marcher of integrator.h, set up from the settings (the Marcher's constructor:
// steps, ray-tree limits, the lights' caches), plus the helpers the header declares:
// mirror and Snell directions and the straight-segment transmittance for tests. The
// marcher itself is one concern per file (marcher.h lists them).
#include "render/integrator.h"

#include "field/sampling.h"
#include "marcher.h"

#include <algorithm>
#include <cmath>

namespace render {

void FieldSampler::opticalDepth(const float* x, const float* y, const float* z, float* out,
                                size_t n) {
  opacity(x, y, z, out, n);
  for (size_t i = 0; i < n; ++i) out[i] = -std::log1p(-std::min(std::max(out[i], 0.f), 1.f));
}

namespace detail {

Marcher::Marcher(const FieldSource& src, const OccupancyGrid& occ, const IntegratorSettings& s)
    : src_(src), occ_(occ), s_(s) {
  step_ = s.step > 0 ? s.step : src.defaultStep();
  delta_ = src.samplingDistance();
  origin_ = src.origin();
  ratio_ = float(step_ / delta_);
  shadowStep_ = step_ * std::max(1.0, s.shadowStepFactor);
  shadowRatio_ = float(shadowStep_ / delta_);
  const RayTreeLimits lim = src.rayTree();
  maxDepth_ = std::min(64, std::max(0, s.maxDepth >= 0 ? s.maxDepth : lim.maxDepth));
  minContribution_ = float(s.minContribution >= 0 ? s.minContribution : lim.minContribution);
  termAlpha_ = float(s.terminationAlpha >= 0 ? s.terminationAlpha : lim.terminationAlpha);
  // Reflected rays start this far out: two steps, or two of the source's own
  // resolution (a grid's voxel), whichever is larger.
  reflectOffset_ = 2 * std::max(step_, src.defaultStep());
  cacheSpread_ = float(s.shadowCacheSpread);
  // Adaptive renders keep the light cache inside the tolerance (half of it; the fixed
  // lattice and the stochastic sampler stay as they were).
  if (s.stepping == Stepping::Adaptive) cacheBudget_ = float(0.5 * (s.tolerance > 0 ? s.tolerance : 1.0 / 255));
  for (const LightDesc& L : s.lights) toLight_.push_back(-glm::normalize(vec3(L.direction)));
  const bool adaptive = s.stepping == Stepping::Adaptive && s.mode == RenderMode::Dvr;
  cells_ = adaptive && src.cellLattice(lattice_);
  if (adaptive && !cells_ && !occ.bounds().empty()) {
    float lo, hi;
    intervals_ = src.makeSampler()->tauRange(occ.bounds(), lo, hi);
    tolTau_ = s.tolerance > 0 ? s.tolerance : 1.0 / 255;
  }
  if (s.shadows && s.shadowCache && !occ.bounds().empty()) {
    double spacing = s.shadowCacheSpacing > 0 ? s.shadowCacheSpacing : shadowStep_;
    for (size_t l = 0; l < s.lights.size(); ++l)
      caches_.push_back(std::make_unique<LightCache>(occ.bounds(), spacing, size_t(1) << 24));
  }
}

}  // namespace detail

dvec3 reflectDirection(const dvec3& d, const dvec3& n) { return d - 2.0 * glm::dot(d, n) * n; }

bool refractDirection(const dvec3& d, const dvec3& n, double n1, double n2, dvec3& out) {
  dvec3 N = glm::dot(n, d) > 0 ? -n : n;  // against the ray
  double cosi = -glm::dot(N, d);
  double eta = n1 / n2;
  double k = 1.0 - eta * eta * (1.0 - cosi * cosi);
  if (k < 0) {
    out = reflectDirection(d, N);
    return false;
  }
  out = glm::normalize(eta * d + (eta * cosi - std::sqrt(k)) * N);
  return true;
}

namespace detail {

bool hasOwnWalker(const FieldSource& source) { return source.makeSpanWalker() != nullptr; }

std::unique_ptr<OccupancyGrid> makeOccupancy(const FieldSource& source, int maxCells) {
  return hasOwnWalker(source) ? std::make_unique<OccupancyGrid>(source, OccupancyGrid::BoundsOnly())
                              : std::make_unique<OccupancyGrid>(source, maxCells);
}

std::unique_ptr<SpanWalker> makeSpanWalker(const FieldSource& source, const OccupancyGrid& occ) {
  if (std::unique_ptr<SpanWalker> own = source.makeSpanWalker()) return own;
  return std::make_unique<OccupancyWalker>(occ);
}

}  // namespace detail

double adaptiveOpticalDepth(const FieldSource& source, const dvec3& from, const dvec3& to,
                            double step, double tolerance, bool primary, uint64_t* samples) {
  const std::unique_ptr<OccupancyGrid> grid = detail::makeOccupancy(source);
  const OccupancyGrid& occ = *grid;
  IntegratorSettings s;
  s.step = step;
  s.tolerance = tolerance;
  s.shadows = false;
  const detail::Marcher marcher(source, occ, s);
  if (!marcher.adaptive()) return NAN;
  std::unique_ptr<SpanWalker> walker = detail::makeSpanWalker(source, occ);
  std::unique_ptr<FieldSampler> S = source.makeSampler(primary ? RayClass::Primary : RayClass::Shadow);
  const double len = glm::length(to - from);
  if (!(len > 0)) return 0;
  const Ray ray{from, (to - from) / len};
  double t0, t1;
  if (!intersect(ray, occ.bounds(), 0.0, len, t0, t1)) return 0;
  detail::SampleSchedule q;
  const double h = primary ? marcher.step() : marcher.step() * std::max(1.0, s.shadowStepFactor);
  marcher.beginSamples(q, walker.get(), S.get(), ray, t0, t0, t1, primary, h, 0.f);
  float x[detail::K], y[detail::K], z[detail::K], t[detail::K], r[detail::K], tau[detail::K];
  int seq[detail::K];
  double depth = 0;
  uint64_t n = 0;
  for (int m; (m = q.next(detail::K, x, y, z, t, r, seq)) > 0;) {
    S->opticalDepth(x, y, z, tau, size_t(m));
    for (int i = 0; i < m; ++i) depth += double(tau[i]) * r[i];
    n += uint64_t(m);
  }
  if (samples) *samples = n;
  return depth;
}

double transmittance(const FieldSource& source, const dvec3& from, const dvec3& to,
                     double step) {
  auto s = source.makeSampler();
  dvec3 d = to - from;
  double len = glm::length(d);
  if (!(len > 0)) return 1.0;
  double T = 1.0;
  int n = int(std::ceil(len / step));
  for (int i = 0; i < n; ++i) {
    double seg = std::min(step, len - i * step);
    dvec3 p = from + d * ((i * step + 0.5 * seg) / len) - source.origin();
    float x = float(p.x), y = float(p.y), z = float(p.z), o;
    s->opacity(&x, &y, &z, &o, 1);
    T *= 1.0 - field::correctOpacity(o, seg, source.samplingDistance());
  }
  return T;
}

}  // namespace render
