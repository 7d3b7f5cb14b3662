// libFuzzer target for .vdb input: the bytes are written to a file and opened the way
// `render ANY.vdb` opens it (render::GridSource: the structural check, the trial read in
// a child process, OpenVDB's read, the grid checks and NaN/inf replacement, the block
// table and value ranges), then sampled at a few points and rendered at 3x3 by the
// cell walk; `vdbtools info` (describeVdb, text and JSON) reads it too. A clear
// std::runtime_error is the expected outcome of a corrupt file; a crash, a sanitizer
// report, a leak or a timeout in this process is a finding. (What OpenVDB's reader does
// wrong in the child is caught there by design and is not a finding.)
#include "render/camera.h"
#include "render/grid_source.h"
#include "render/integrator.h"
#include "render/render_policy.h"
#include "vdbtools/info.h"

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace {

std::string inputPath() {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir && *dir ? dir : "/tmp") + "/fieldvol-fuzz-vdb-" +
         std::to_string(::getpid()) + ".vdb";
}

void renderTiny(const render::GridSource& grids) {
  render::Aabb bounds = grids.bounds();
  if (bounds.empty()) return;
  render::dvec3 ext = bounds.size();
  double diag = std::sqrt(ext.x * ext.x + ext.y * ext.y + ext.z * ext.z);
  if (!(diag > 1e-9 && diag < 1e9)) return;
  render::IntegratorSettings st;
  st.width = st.height = 3;
  st.threads = 1;
  st.step = diag / 24;  // the fixed lattice (level sets) stays bounded
  st.lights.push_back(render::LightDesc());
  render::View view = render::frameBounds(bounds, 40.0);
  render::Camera cam(view.eye, view.lookAt, view.up, 40.0, st.width, st.height);
  (void)render::renderImage(grids, cam, st);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = inputPath();
  {
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return 0;
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  try {
    render::GridSource grids(path, render::GridSourceOptions());
    renderTiny(grids);
  } catch (const std::exception&) {
  }
  try {
    (void)vdbtools::describeVdb(path, false);
    (void)vdbtools::describeVdb(path, true);
  } catch (const std::exception&) {
  }
  std::remove(path.c_str());
  return 0;
}
