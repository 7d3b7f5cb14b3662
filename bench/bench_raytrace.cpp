// Volume ray tracing cost on the paper's Figure 4 (data/scenes/fig4.cvg: three reflective
// balls and a reflective table, an fBm fog ball): time per frame against the ray-tree
// depth (max_depth 0 = no secondary rays), with the light-transmittance cache (the
// default) and with exact shadows (one shadow ray per shaded sample), on the direct
// path (live fields) and on the indirect path (a 128^3 voxelisation, made in the set-up),
// with the adaptive stepping (the default: interval bisection on the live fields, the
// cell walk on the grids) and with the fixed lattice (`fixed` 1: render --fixed-steps).
//
// Fixed: 128x128, 1 spp, the scene's step (its sampling distance, 0.01), its lights,
// background and min_contribution (0.01), 1 render thread (settings.threads = 1; the
// time reported is the process's CPU time, which is what the frame costs whatever the
// load of the machine). Counters, per frame: rays (primary), secondary rays (reflected
// and unbent-transmitted), bends, and the samples: opacity (primary and secondary
// rays), shading (attributes), shadow (opacity on shadow rays), and their sum.
#include "field/scene.h"
#include "render/camera.h"
#include "render/grid_source.h"
#include "render/integrator.h"
#include "render/live_source.h"
#include "render/scene_setup.h"
#include "voxel/voxelizer.h"

#include <benchmark/benchmark.h>

#include <cstdio>
#include <memory>
#include <string>
#include <unistd.h>

namespace {

constexpr int kRes = 128;

const field::Scene& fig4() {
  static const field::Scene sc = field::loadScene(FIELDVOL_SOURCE_DIR "/data/scenes/fig4.cvg");
  return sc;
}

const render::LiveSource& live() {
  static const render::LiveSource src(fig4());
  return src;
}

// fig4 voxelised at 128^3 (every field the scene sets: density, colour, Phong,
// reflection, geometry), read back as the indirect path reads it.
const render::GridSource& grids() {
  static std::unique_ptr<render::GridSource> src = [] {
    const std::string path = "/tmp/fieldvol_bench_raytrace_" + std::to_string(::getpid()) + ".vdb";
    voxel::Options vo;
    vo.resolution = 128;
    vo.quiet = true;
    voxel::voxelizeScene(fig4(), vo, path);
    auto g = std::make_unique<render::GridSource>(path, render::indirectOptions(fig4(), live()));
    std::remove(path.c_str());
    return g;
  }();
  return *src;
}

render::IntegratorSettings settings(int maxDepth, bool exactShadows, bool fixed) {
  const field::Scene& sc = fig4();
  render::IntegratorSettings s;
  s.width = s.height = kRes;
  s.spp = 1;
  s.step = live().defaultStep();  // as the render CLI: the scene's step on both paths
  s.lights = render::lightsFromScene(sc);
  s.background = render::toDvec3(sc.render.background);
  render::applyRayTree(sc, s);
  s.maxDepth = maxDepth;
  s.shadowCache = !exactShadows;
  s.stepping = fixed ? render::Stepping::Fixed : render::Stepping::Adaptive;
  s.threads = 1;
  return s;
}

void run(benchmark::State& state, const render::FieldSource& src) {
  const int depth = int(state.range(0));
  const bool exact = state.range(1) != 0;
  const bool fixed = state.range(2) != 0;
  const render::IntegratorSettings s = settings(depth, exact, fixed);
  const render::Camera cam = render::cameraFromScene(fig4(), kRes, kRes);
  render::RenderStats st;
  for (auto _ : state) {
    fileio::Image img = render::renderImage(src, cam, s, &st);
    benchmark::DoNotOptimize(img.rgba.data());
  }
  using C = benchmark::Counter;
  const auto per = [](double v) { return C(v); };  // stats are per frame already
  state.counters["rays"] = per(double(st.rays));
  state.counters["secondary"] = per(double(st.secondaryRays));
  state.counters["bends"] = per(double(st.bends));
  state.counters["max_level"] = per(double(st.maxLevel));
  state.counters["opacity_samples"] = per(double(st.opacitySamples));
  state.counters["shading_samples"] = per(double(st.shadingSamples));
  state.counters["shadow_samples"] = per(double(st.shadowSamples));
  state.counters["samples"] =
      per(double(st.opacitySamples + st.shadingSamples + st.shadowSamples));
  state.SetLabel(std::string(exact ? "exact shadows" : "light cache") +
                 (fixed ? ", fixed lattice" : ", adaptive"));
}

void BM_Fig4Direct(benchmark::State& state) { run(state, live()); }
void BM_Fig4Indirect128(benchmark::State& state) { run(state, grids()); }

}  // namespace

// Args: {max_depth, exact shadows, fixed lattice}.
BENCHMARK(BM_Fig4Direct)
    ->ArgNames({"depth", "exact", "fixed"})
    ->Args({0, 0, 0})->Args({1, 0, 0})->Args({2, 0, 0})->Args({3, 0, 0})->Args({5, 0, 0})
    ->Args({0, 1, 0})->Args({3, 1, 0})
    ->Args({0, 0, 1})->Args({3, 0, 1})->Args({3, 1, 1})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();
BENCHMARK(BM_Fig4Indirect128)
    ->ArgNames({"depth", "exact", "fixed"})
    ->Args({0, 0, 0})->Args({3, 0, 0})->Args({0, 0, 1})->Args({3, 0, 1})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

BENCHMARK_MAIN();
