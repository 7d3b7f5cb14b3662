// The pixel loop of the ray marcher (marcher.h): the empty-space grid or the source's
// own span walkers, one Context per thread, 8x8 tiles over a TBB arena, stratified
// sub-pixel samples with the jittered first sample along each ray, the background
// composited under the remaining transmittance, and the statistics.
#include "marcher.h"

#include <tbb/blocked_range2d.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <limits>

namespace render {

using detail::Context;
using detail::Marcher;
using detail::uniform;

fileio::Image renderImage(const FieldSource& source, const Camera& camera,
                  const IntegratorSettings& settings, RenderStats* stats) {
  auto start = std::chrono::steady_clock::now();
  fileio::Image img(settings.width, settings.height);
  if (settings.depth)
    img.depth.assign(size_t(settings.width) * settings.height, INFINITY);
  int threads = settings.threads > 0 ? settings.threads : tbb::this_task_arena::max_concurrency();
  tbb::task_arena arena(threads);
  std::unique_ptr<OccupancyGrid> occ;
  // Sources with their own empty-space skipping (grids: a hierarchical DDA over the
  // tree) need the uniform grid only for its bounds.
  const bool ownWalker = source.makeSpanWalker() != nullptr;
  arena.execute([&] {
    occ = ownWalker ? std::make_unique<OccupancyGrid>(source, OccupancyGrid::BoundsOnly())
                    : std::make_unique<OccupancyGrid>(source);
  });
  auto makeWalker = [&]() -> std::unique_ptr<SpanWalker> {
    if (ownWalker) return source.makeSpanWalker();
    return std::make_unique<OccupancyWalker>(*occ);
  };
  Marcher marcher(source, *occ, settings);
  tbb::enumerable_thread_specific<Context> contexts([&] {
    Context c;
    c.sampler = source.makeSampler();
    for (FieldSampler*& v : c.view) v = c.sampler.get();
    if (source.hasViews()) {
      c.ownViews[0] = source.makeSampler(RayClass::Secondary);
      c.ownViews[1] = source.makeSampler(RayClass::Shadow);
      c.view[int(RayClass::Secondary)] = c.ownViews[0].get();
      c.view[int(RayClass::Shadow)] = c.ownViews[1].get();
    }
    c.walk = makeWalker();
    c.shadowWalk = makeWalker();
    c.makeWalker = makeWalker;
    if (settings.npr)
      for (int k = 0; k < 4; ++k) c.npr[k] = std::make_unique<field::BatchEvaluator>(settings.npr->tape[k]);
    return c;
  });
  const bool composite = settings.background != dvec3(0);
  const float bg[3] = {float(settings.background.x), float(settings.background.y),
                       float(settings.background.z)};
  std::atomic<int> rowsDone{0};
  const int spp = std::max(1, settings.spp);
  const int sq = int(std::ceil(std::sqrt(double(spp))));
  int fx0, fy0, fx1, fy1;
  camera.footprint(occ->bounds(), fx0, fy0, fx1, fy1);
  arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range2d<int>(0, settings.height, 8, 0, settings.width, 8),
        [&](const tbb::blocked_range2d<int>& r) {
          Context& c = contexts.local();
          for (int y = r.rows().begin(); y < r.rows().end(); ++y) {
            for (int x = r.cols().begin(); x < r.cols().end(); ++x) {
              float acc[4] = {0, 0, 0, 0};
              float depth = INFINITY;
              uint32_t pix = uint32_t(y) * uint32_t(settings.width) + uint32_t(x);
              // Outside the bounds' footprint no ray meets them.
              const bool inFootprint = x >= fx0 && x < fx1 && y >= fy0 && y < fy1;
              if (!inFootprint) c.n.rays += uint64_t(spp);
              for (int s = 0; inFootprint && s < spp; ++s) {
                // Stratified sub-pixel position, jittered first sample along the ray.
                float jx = 0.5f, jy = 0.5f;
                if (spp > 1) {
                  jx = (float(s % sq) + uniform(pix, s, settings.seed)) / sq;
                  jy = (float((s / sq) % sq) + uniform(pix, s, settings.seed + 7)) / sq;
                }
                float jt = uniform(pix, s, settings.seed + 13);
                Ray ray = camera.ray(x + jx, y + jy);
                float out[4] = {0, 0, 0, 0};
                float d = INFINITY;
                double t0, t1;
                ++c.n.rays;
                if (!occ->bounds().empty() && intersect(ray, occ->bounds(), 0.0, std::numeric_limits<double>::infinity(), t0, t1)) {
                  switch (settings.mode) {
                    case RenderMode::Dvr: marcher.dvr(c, ray, t0, t1, jt, out, d, t0 <= 0.0); break;
                    case RenderMode::Mip: marcher.mip(c, ray, t0, t1, jt, out, d); break;
                    case RenderMode::Iso: marcher.iso(c, ray, t0, t1, jt, out, d); break;
                  }
                }
                for (int k = 0; k < 4; ++k) acc[k] += out[k];
                depth = std::min(depth, d);
              }
              float* p = img.px(x, y);
              for (int k = 0; k < 4; ++k) p[k] = acc[k] / spp;
              if (composite) {  // the background under the remaining transmittance
                const float T = 1.f - p[3];
                p[0] += bg[0] * T;
                p[1] += bg[1] * T;
                p[2] += bg[2] * T;
                p[3] = 1.f;
              }
              if (settings.depth) img.depth[pix] = depth;
            }
            if (r.cols().end() == settings.width) {
              int done = ++rowsDone;
              if (settings.progress) settings.progress(double(done) / settings.height);
            }
          }
        });
  });
  if (stats) {
    *stats = RenderStats();
    for (const Context& c : contexts) {
      stats->rays += c.n.rays;
      stats->opacitySamples += c.n.opacity;
      stats->shadingSamples += c.n.shading;
      stats->shadowSamples += c.n.shadow;
      stats->secondaryRays += c.n.secondary;
      stats->bends += c.n.bends;
      stats->maxLevel = std::max(stats->maxLevel, c.n.maxLevel);
    }
    stats->occupiedFraction = ownWalker ? source.occupiedFraction() : occ->fractionOccupied();
    stats->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return img;
}

}  // namespace render
