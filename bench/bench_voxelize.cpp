// Voxelisation throughput: the interval-pruned top-down voxeliser against OpenVDB's own
// builders (dense sampling + tools::copyFromDense; createLevelSetSphere + sdfToFogVolume).
// Counters: active voxels per second, evaluations per active voxel.
#include "fileio/grid_contract.h"
#include "voxel/voxelizer.h"

#include "field/batch_eval.h"
#include "field/program.h"
#include "field/scene.h"
#include "field/tape.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Dense.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <openvdb/tools/LevelSetUtil.h>

#include <benchmark/benchmark.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <filesystem>
#include <random>

using field::Dag;
using field::NodeId;
using field::Op;

namespace {

NodeId dist(Dag& d, double cx, double cy, double cz) {
  NodeId dx = d.sub(d.x(), d.constant(cx)), dy = d.sub(d.y(), d.constant(cy)),
         dz = d.sub(d.z(), d.constant(cz));
  return d.make(Op::Sqrt, d.add(d.add(d.mul(dx, dx), d.mul(dy, dy)), d.mul(dz, dz)));
}

field::Scene baseScene() {
  field::Scene s;
  s.dag = std::make_shared<Dag>();
  s.render.samplingDistance = 0.01;
  s.render.hasBounds = true;
  s.render.boundsMin = {-1, -1, -1};
  s.render.boundsMax = {1, 1, 1};
  return s;
}

// The fog sphere sdfToFogVolume makes: radius 0.9, linear ramp over 3 voxels at 256^3
// (0.0234 world units) inside the rim, constant opacity 0.5 inside.
field::Scene fogSphere() {
  field::Scene s = baseScene();
  Dag& d = *s.dag;
  NodeId ramp = d.div(d.sub(d.constant(0.9), dist(d, 0, 0, 0)), d.constant(3 * 2.0 / 256));
  s.root.opacity = d.mul(d.constant(0.5), d.clamp(ramp, d.constant(0), d.constant(1)));
  return s;
}

// A blend of 64 Wyvill blobs with an iso-volume opacity and a colour.
field::Scene blobs64() {
  field::Scene s = baseScene();
  Dag& d = *s.dag;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  NodeId F = d.constant(0);
  for (int i = 0; i < 64; ++i)
    F = d.add(F, d.make(Op::Wyvill, d.mul(d.constant(1 / 0.3), dist(d, u(rng), u(rng), u(rng)))));
  s.root.opacity = d.mul(d.constant(0.8), d.clamp(d.sub(F, d.constant(0.4)), d.constant(0), d.constant(1)));
  s.root.attributes["red"] = d.clamp(F, d.constant(0), d.constant(1));
  return s;
}

void report(benchmark::State& state, uint64_t active, uint64_t evals) {
  state.counters["active_voxels"] = double(active);
  state.counters["active_voxels_per_s"] =
      benchmark::Counter(double(active), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["evals_per_active_voxel"] = active ? double(evals) / double(active) : 0;
}

void runVoxelizer(benchmark::State& state, const field::Scene& scene, int res,
                  std::vector<std::string> fields = {}) {
  voxel::Options o;
  o.resolution = res;
  o.quiet = true;
  o.skipWrite = true;
  o.fields = fields;
  voxel::Stats st;
  for (auto _ : state) st = voxel::voxelizeScene(scene, o, "");
  report(state, st.activeVoxels, st.fieldEvaluations);
  state.counters["tiles"] = double(st.activeTiles);
}

// Baseline (a): sample every voxel of the dense box with the batch evaluator, then
// tools::copyFromDense (density only).
void runDense(benchmark::State& state, const field::Scene& scene, int res) {
  double lo[3] = {scene.render.boundsMin.x, scene.render.boundsMin.y, scene.render.boundsMin.z};
  double hi[3] = {scene.render.boundsMax.x, scene.render.boundsMax.y, scene.render.boundsMax.z};
  double ext = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  double h = ext / res;
  openvdb::CoordBBox bbox;
  for (int d = 0; d < 3; ++d) {
    bbox.min()[d] = int(std::floor(lo[d] / h + 0.5));
    bbox.max()[d] = int(std::ceil(hi[d] / h - 0.5));
  }
  field::Program prog = field::Program::compile(*scene.dag, scene.root.opacity);
  field::Tape tape = field::Tape::compile(prog);
  double delta = scene.render.samplingDistance;
  uint64_t active = 0, evals = 0;
  for (auto _ : state) {
    openvdb::tools::Dense<float, openvdb::tools::LayoutZYX> dense(bbox);
    tbb::enumerable_thread_specific<std::unique_ptr<field::BatchEvaluator>> bes;
    int nx = bbox.dim()[0], ny = bbox.dim()[1], nz = bbox.dim()[2];
    tbb::parallel_for(0, nx * ny, [&](int row) {
      auto& be = bes.local();
      if (!be) be = std::make_unique<field::BatchEvaluator>(tape);
      int i = bbox.min()[0] + row / ny, j = bbox.min()[1] + row % ny;
      std::vector<float> xs(nz, float(i * h)), ys(nz, float(j * h)), zs(nz), o(nz);
      for (int k = 0; k < nz; ++k) zs[k] = float((bbox.min()[2] + k) * h);
      be->eval(xs.data(), ys.data(), zs.data(), o.data(), nz);
      float* out = dense.data() + size_t(row) * nz;
      for (int k = 0; k < nz; ++k) out[k] = float(fileio::opacityToDensity(o[k], delta));
    });
    auto grid = openvdb::FloatGrid::create(0.f);
    openvdb::tools::copyFromDense(dense, *grid, 0.f);
    active = grid->activeVoxelCount();
    evals = uint64_t(nx) * ny * nz;
    benchmark::DoNotOptimize(grid);
  }
  report(state, active, evals);
}

// Baseline (b): OpenVDB's narrow-band sphere, converted to a fog volume.
void runLevelSetSphere(benchmark::State& state, int res) {
  float h = 2.0f / res;
  uint64_t active = 0;
  for (auto _ : state) {
    auto grid = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(0.9f, openvdb::Vec3f(0), h, 3.0f);
    openvdb::tools::sdfToFogVolume(*grid);
    active = grid->activeVoxelCount();
    benchmark::DoNotOptimize(grid);
  }
  report(state, active, 0);
}

const std::string kFig1a = std::string(FIELDVOL_SOURCE_DIR) + "/data/scenes/fig1a.cvg";

}  // namespace

static void BM_Voxelize_FogSphere(benchmark::State& s) { runVoxelizer(s, fogSphere(), int(s.range(0))); }
static void BM_Dense_FogSphere(benchmark::State& s) { runDense(s, fogSphere(), int(s.range(0))); }
static void BM_LevelSet_FogSphere(benchmark::State& s) { runLevelSetSphere(s, int(s.range(0))); }
static void BM_Voxelize_Blobs64(benchmark::State& s) { runVoxelizer(s, blobs64(), int(s.range(0))); }
static void BM_Voxelize_Blobs64_DensityOnly(benchmark::State& s) {
  runVoxelizer(s, blobs64(), int(s.range(0)), {fileio::kDensityGrid});
}
static void BM_Dense_Blobs64(benchmark::State& s) { runDense(s, blobs64(), int(s.range(0))); }
static void BM_Voxelize_Fig1a(benchmark::State& s) {
  if (!std::filesystem::exists(kFig1a)) return s.SkipWithError("no data/scenes/fig1a.cvg");
  runVoxelizer(s, field::loadScene(kFig1a), int(s.range(0)));
}
static void BM_Voxelize_Fig1a_DensityOnly(benchmark::State& s) {
  if (!std::filesystem::exists(kFig1a)) return s.SkipWithError("no data/scenes/fig1a.cvg");
  runVoxelizer(s, field::loadScene(kFig1a), int(s.range(0)), {fileio::kDensityGrid});
}
static void BM_Dense_Fig1a(benchmark::State& s) {
  if (!std::filesystem::exists(kFig1a)) return s.SkipWithError("no data/scenes/fig1a.cvg");
  runDense(s, field::loadScene(kFig1a), int(s.range(0)));
}

BENCHMARK(BM_Voxelize_FogSphere)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Dense_FogSphere)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_LevelSet_FogSphere)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Voxelize_Blobs64)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Voxelize_Blobs64_DensityOnly)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Dense_Blobs64)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Voxelize_Fig1a)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Voxelize_Fig1a_DensityOnly)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Dense_Fig1a)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();

int main(int argc, char** argv) {
  openvdb::initialize();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
