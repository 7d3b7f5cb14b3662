// The pixel loop of the ray marcher (marcher.h): the empty-space grid or the source's
// own span walkers, one Context per thread, 8x8 tiles over a TBB arena: pass 1 gives
// every pixel its samples (the centre, or stratified sub-pixel positions; the first
// sample along each ray jittered only with --jitter), pass 2 the adaptive
// anti-aliasing (pixels at edges refined until two levels of stratified samples agree
// within the tolerance), then the background composited under the remaining
// transmittance, and the statistics. Sample positions are hashes of (pixel, sample,
// seed): the image does not depend on the thread count. With settings.deal (a render
// over several processes, render/pixel_deal.h) each pass's tiles are dealt to the
// processes and gathered (tile_bytes.h), and the root's image is the same.
#include "marcher.h"
#include "tile_bytes.h"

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
  const bool ownWalker = detail::hasOwnWalker(source);
  arena.execute([&] { occ = detail::makeOccupancy(source, settings.occupancyCells); });  // (built in parallel)
  auto makeWalker = [&] { return detail::makeSpanWalker(source, *occ); };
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
  std::atomic<uint64_t> pixelsDone{0};
  const int spp = std::max(1, settings.spp);
  const bool adaptive = settings.adaptivePixels && settings.tolerance > 0;
  const int passes = adaptive ? 2 : 1;
  int fx0, fy0, fx1, fy1;
  camera.footprint(occ->bounds(), fx0, fy0, fx1, fy1);
  // Progress after every tile (8x8 pixels), so each thread reports often (the Python
  // module polls Ctrl-C from it on the calling thread).
  auto tileDone = [&](const tbb::blocked_range2d<int>& r) {
    const uint64_t done = pixelsDone += uint64_t(r.rows().size()) * uint64_t(r.cols().size());
    if (settings.progress)
      settings.progress(double(done) / (double(passes) * settings.height * settings.width));
  };
  // The mean of `count` samples of pixel (x, y) in n x n strata, each jittered by a hash
  // of (pixel, sample number, seed), so every run and thread count gives the same image
  // (`centre`: one sample at the centre); `first` numbers the samples (each refinement
  // level its own). With settings.jitter the first sample along each ray (the fixed
  // lattice's) is jittered the same way; else it lies half a step in.
  auto pixelMean = [&](Context& c, int x, int y, int n, int count, int first, bool centre,
                       float* mean, float* depth) {
    const uint32_t pix = uint32_t(y) * uint32_t(settings.width) + uint32_t(x);
    float acc[4] = {0, 0, 0, 0};
    // Refinement levels (first > 0) shift their strata by a random offset (toroidally):
    // successive levels' strata do not line up, so an edge along the pixel grid cannot
    // give two levels the same wrong coverage.
    float ox = 0.f, oy = 0.f;
    if (first > 0) {
      ox = uniform(pix, uint32_t(first), settings.seed + 29);
      oy = uniform(pix, uint32_t(first), settings.seed + 31);
    }
    for (int s = 0; s < count; ++s) {
      const uint32_t id = uint32_t(first + s);
      float jx = 0.5f, jy = 0.5f;
      if (!centre) {
        jx = (float(s % n) + uniform(pix, id, settings.seed)) / n + ox;
        jy = (float((s / n) % n) + uniform(pix, id, settings.seed + 7)) / n + oy;
        jx -= std::floor(jx);
        jy -= std::floor(jy);
      }
      const float jt = settings.jitter ? uniform(pix, id, settings.seed + 13) : 0.5f;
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
      if (depth) *depth = std::min(*depth, d);
    }
    for (int k = 0; k < 4; ++k) mean[k] = acc[k] / count;
  };
  const int sq = int(std::ceil(std::sqrt(double(spp))));
  const tbb::blocked_range2d<int> tiles(0, settings.height, 8, 0, settings.width, 8);
  PixelDeal* const deal = settings.deal;
  // A pass over the image: its 8x8 tiles in parallel, or, in a distributed render, those
  // of the kDealTile^2 tiles dealt to this process (returned).
  auto runTiles = [&](const std::function<void(const tbb::blocked_range2d<int>&)>& body) {
    std::vector<long> mine;
    if (!deal) {
      arena.execute([&] { tbb::parallel_for(tiles, body); });
      return mine;
    }
    const int tw = (settings.width + kDealTile - 1) / kDealTile;
    const int th = (settings.height + kDealTile - 1) / kDealTile;
    deal->deal(long(tw) * th, [&](long t) {
      const int y0 = int(t / tw) * kDealTile, x0 = int(t % tw) * kDealTile;
      const tbb::blocked_range2d<int> r(y0, std::min(settings.height, y0 + kDealTile), 8, x0,
                                        std::min(settings.width, x0 + kDealTile), 8);
      arena.execute([&] { tbb::parallel_for(r, body); });
      mine.push_back(t);
    });
    return mine;
  };
  // Pass 1: every pixel, `spp` samples (one at the centre, or in sq x sq strata).
  {
    const std::vector<long> mine = runTiles([&](const tbb::blocked_range2d<int>& r) {
      Context& c = contexts.local();
      for (int y = r.rows().begin(); y < r.rows().end(); ++y) {
        for (int x = r.cols().begin(); x < r.cols().end(); ++x) {
          float* p = img.px(x, y);
          float depth = INFINITY;
          // Outside the bounds' footprint no ray meets them.
          if (x >= fx0 && x < fx1 && y >= fy0 && y < fy1) {
            pixelMean(c, x, y, sq, spp, 0, spp == 1, p, &depth);
          } else {
            c.n.rays += uint64_t(spp);
            p[0] = p[1] = p[2] = p[3] = 0.f;
          }
          if (settings.depth) img.depth[size_t(y) * settings.width + x] = depth;
        }
      }
      tileDone(r);
    });
    if (deal) {  // the whole first image: everywhere for the edge test, else on the root
      const std::string b = detail::packTiles(img, mine);
      for (const std::string& part : adaptive ? deal->allGather(b) : deal->gather(b))
        detail::unpackTiles(img, part);
    }
  }
  std::vector<long> refinedTiles;
  // Pass 2 (adaptive anti-aliasing): a pixel that differs from the mean of its two
  // neighbours along some direction by more than the tolerance (any channel of
  // premultiplied RGBA: silhouettes, hard shadow edges, checkerboards; not a smooth
  // gradient), and every pixel next to one, gets 2^2, then 4^2, 8^2 ... stratified
  // samples until two successive levels (from 4^2 on) agree within half the tolerance or the
  // level reaches maxSpp; the pixel is the last level's mean. Decided on pass 1's image,
  // written to a copy.
  std::atomic<uint64_t> refined{0}, capped{0};
  std::vector<double> sqErr(size_t(settings.height), 0.0);
  if (adaptive) {
    const std::vector<float> first(img.rgba.begin(), img.rgba.end());
    const float tol = float(settings.tolerance);
    const int W = settings.width, H = settings.height;
    auto at = [&](int x, int y) { return &first[(size_t(y) * W + x) * 4]; };
    const int maxN = std::max(2, int(std::floor(std::sqrt(double(std::max(4, settings.maxSpp))))));
    // The second difference across each pixel along x, y and both diagonals: 0 for a
    // smooth (linear) gradient, large at an edge or a feature below a pixel.
    std::vector<unsigned char> edge(size_t(W) * H, 0), flag(size_t(W) * H, 0);
    arena.execute([&] {
      tbb::parallel_for(0, H, [&](int y) {
        for (int x = 0; x < W; ++x) {
          const float* p0 = at(x, y);
          float contrast = 0.f;
          static const int kDir[4][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -1}};
          for (const auto& dxy : kDir) {
            const float* a = at(std::min(std::max(x - dxy[0], 0), W - 1),
                                std::min(std::max(y - dxy[1], 0), H - 1));
            const float* b = at(std::min(std::max(x + dxy[0], 0), W - 1),
                                std::min(std::max(y + dxy[1], 0), H - 1));
            for (int k = 0; k < 4; ++k)
              contrast = std::max(contrast, std::fabs(p0[k] - 0.5f * (a[k] + b[k])));
          }
          edge[size_t(y) * W + x] = contrast > tol;
        }
      });
      tbb::parallel_for(0, H, [&](int y) {  // dilated by one pixel
        for (int x = 0; x < W; ++x) {
          bool f = false;
          for (int dy = -1; dy <= 1 && !f; ++dy)
            for (int dx = -1; dx <= 1 && !f; ++dx) {
              const int nx = x + dx, ny = y + dy;
              f = nx >= 0 && ny >= 0 && nx < W && ny < H && edge[size_t(ny) * W + nx];
            }
          flag[size_t(y) * W + x] = f;
        }
      });
    });
    refinedTiles = runTiles([&](const tbb::blocked_range2d<int>& r) {
        Context& c = contexts.local();
        for (int y = r.rows().begin(); y < r.rows().end(); ++y) {
          double rowErr = 0;
          for (int x = r.cols().begin(); x < r.cols().end(); ++x) {
            if (!(x >= fx0 && x < fx1 && y >= fy0 && y < fy1)) continue;
            if (!flag[size_t(y) * W + x]) continue;
            const float* p0 = at(x, y);
            c.refining = true;
            float prev[4] = {p0[0], p0[1], p0[2], p0[3]}, cur[4];
            int used = spp;
            float diff = 0.f;
            for (int n = std::max(2, 2 * sq); n <= std::max(maxN, 2 * sq); n *= 2) {
              pixelMean(c, x, y, n, n * n, used, false, cur, nullptr);
              used += n * n;
              diff = 0.f;
              for (int k = 0; k < 4; ++k) diff = std::max(diff, std::fabs(cur[k] - prev[k]));
              std::copy(cur, cur + 4, prev);
              if (diff <= 0.5f * tol && n > std::max(2, 2 * sq)) break;
              if (2 * n > maxN) {
                ++capped;
                break;
              }
            }
            ++refined;
            c.refining = false;
            rowErr += double(diff) * diff;
            std::copy(cur, cur + 4, img.px(x, y));
          }
          sqErr[size_t(y)] += rowErr;
        }
        tileDone(r);
      });
  }
  // The statistics of this process.
  RenderStats local;
  for (const Context& c : contexts) {
    local.rays += c.n.rays;
    local.opacitySamples += c.n.opacity;
    local.shadingSamples += c.n.shading;
    local.shadowSamples += c.n.shadow;
    local.secondaryRays += c.n.secondary;
    local.bends += c.n.bends;
    local.maxLevel = std::max(local.maxLevel, c.n.maxLevel);
  }
  local.refinedPixels = refined;
  local.cappedPixels = capped;
  if (deal) {  // the refined tiles and every process's statistics on the root
    std::string b = detail::packTiles(img, adaptive ? refinedTiles : std::vector<long>());
    detail::packStats(local, sqErr, b);
    const std::vector<std::string> all = deal->gather(b);
    if (deal->root()) {
      local = RenderStats();
      std::fill(sqErr.begin(), sqErr.end(), 0.0);
      for (const std::string& part : all)
        detail::addStats(part, detail::unpackTiles(img, part), local, sqErr);
    }
  }
  if (composite) {  // the background under the remaining transmittance
    for (int y = 0; y < settings.height; ++y)
      for (int x = 0; x < settings.width; ++x) {
        float* p = img.px(x, y);
        const float T = 1.f - p[3];
        p[0] += bg[0] * T;
        p[1] += bg[1] * T;
        p[2] += bg[2] * T;
        p[3] = 1.f;
      }
  }
  if (stats) {
    *stats = local;
    stats->cellWalk = marcher.cells();
    stats->intervalBisection = marcher.intervals();
    double e = 0;
    for (double v : sqErr) e += v;
    stats->pixelErrorRms = std::sqrt(e / (double(settings.width) * settings.height));
    stats->occupiedFraction = ownWalker ? source.occupiedFraction() : occ->fractionOccupied();
    stats->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return img;
}

}  // namespace render
