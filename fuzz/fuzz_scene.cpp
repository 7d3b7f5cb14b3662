// libFuzzer target for the scene front end and everything a scene's text reaches before
// pixels: parse + elaborate (parseScene, on its deep stack), compilation of every
// field the renderer and voxeliser compile (Program, register-allocated Tape), the batch,
// interval and gradient evaluators over a few points and boxes, the npr program, and a
// 3x3 render of the live scene with the integrator's default sampling. Scene errors
// (SceneError, std::runtime_error) are the expected outcome of most inputs; a crash, a
// sanitizer report, a leak or a timeout is a finding.
//
// What the input cannot choose, so that a run measures robustness and not the scene's
// own cost: the image size (3x3), the step (1/24 of the scene's bounds' diagonal), the
// empty-space grid (8 cells a side), at most 4 lights, ray-tree depth 2, one thread. Inputs are read as the scene file
// data/scenes/fuzz-input.cvg, so the seeds' includes and datasets resolve.
#include "field/batch_eval.h"
#include "field/file_formats.h"
#include "field/gradient_eval.h"
#include "field/interval_eval.h"
#include "field/program.h"
#include "field/scene.h"
#include "field/tape.h"
#include "render/camera.h"
#include "render/integrator.h"
#include "render/live_source.h"
#include "render/npr.h"
#include "render/render_policy.h"
#include "render/scene_setup.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

void exercise(const field::Dag& dag, field::NodeId node) {
  if (node == field::kNoNode) return;
  field::Program prog = field::Program::compile(dag, node);
  field::Tape tape = field::Tape::compile(prog);
  if (tape.numVars() == 0) {
    constexpr size_t n = 19;  // not a multiple of any lane count
    std::vector<float> x(n), y(n), z(n), v(n), dx(n), dy(n), dz(n);
    for (size_t i = 0; i < n; ++i) {
      x[i] = -1.5f + 0.17f * float(i);
      y[i] = 0.5f - 0.09f * float(i);
      z[i] = float(i % 5) * 0.3f - 0.6f;
    }
    x[n - 1] = 1e30f;  // far outside every scene
    field::BatchEvaluator(tape).eval(x.data(), y.data(), z.data(), v.data(), n);
    field::GradientEvaluator(tape).eval(x.data(), y.data(), z.data(), v.data(), dx.data(),
                                       dy.data(), dz.data(), n);
  }
  field::IntervalEvaluator ie(prog);
  const field::Box boxes[] = {{{-2, -2, -2}, {2, 2, 2}},
                              {{0.1, 0.2, 0.3}, {0.1001, 0.2001, 0.3001}},
                              {{-1e30, -1e30, -1e30}, {1e30, 1e30, 1e30}}};
  for (const field::Box& b : boxes) {
    ie.eval(b);
    field::Program shorter = ie.shortened();
    (void)field::Tape::compile(shorter);
  }
}

void renderTiny(field::Scene& scene) {
  render::LiveSource live(scene);
  render::Aabb bounds = live.bounds();
  if (bounds.empty()) return;
  render::dvec3 ext = bounds.hi - bounds.lo;
  double diag = std::sqrt(ext.x * ext.x + ext.y * ext.y + ext.z * ext.z);
  if (!(diag > 1e-6 && diag < 1e6)) return;
  render::IntegratorSettings st;
  st.width = st.height = 3;
  st.threads = 1;
  st.step = diag / 24;
  st.occupancyCells = 8;
  st.lights = render::lightsFromScene(scene);
  if (st.lights.size() > 4) st.lights.resize(4);
  render::applyRayTree(scene, st);
  st.maxDepth = std::min(st.maxDepth < 0 ? 2 : st.maxDepth, 2);
  st.npr = render::NprProgram::compile(scene, live.origin());
  render::View view = render::frameBounds(bounds, 40.0);
  render::Camera cam(view.eye, view.lookAt, view.up, 40.0, st.width, st.height);
  (void)render::renderImage(live, cam, st);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  field::registerFileFormats();  // volume("x.vdb"), image("x.png"), as the tools do
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    field::Scene scene =
        field::parseScene(FIELDVOL_SOURCE_DIR "/data/scenes/fuzz-input.cvg", text);
    field::Dag& dag = *scene.dag;
    exercise(dag, scene.root.opacity);
    exercise(dag, scene.root.anyView(dag));
    for (const auto& [name, node] : scene.root.attributes) exercise(dag, node);
    // The named fields too, but not all of a long chain (each program holds the previous).
    size_t n = 0;
    for (const auto& [name, node] : scene.fields)
      if (++n <= 8) exercise(dag, node);
    renderTiny(scene);
  } catch (const std::bad_alloc&) {
    // Allowed only as the renderer's refusal of an absurd size; with a 3x3 image and a
    // bounded step none should occur, so let libFuzzer see it.
    throw;
  } catch (const std::exception&) {
    // SceneError and the other clear refusals: the expected outcome.
  }
  return 0;
}
