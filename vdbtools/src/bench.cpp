// `vdbtools bench` (bench.h): the speed-against-error report of a scene, direct path
// against indirect, each render set up by the rendering policy (render_policy.h).
#include "vdbtools/bench.h"

#include "render/render_policy.h"
#include "render/scene_setup.h"

#include "field/scene.h"
#include "render/camera.h"
#include "render/grid_source.h"
#include "render/integrator.h"
#include "render/live_source.h"
#include "vdbtools/image_compare.h"
#include "voxel/voxelizer.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace vdbtools {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string tempName(const std::string& path) {
  return path + ".tmp." + std::to_string(::getpid());
}

// Write `text` to `path` through a temporary file and a rename.
void writeAtomic(const std::string& path, const std::string& text) {
  std::string tmp = tempName(path);
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error("cannot write '" + tmp + "': " + std::strerror(errno));
    f << text;
    f.flush();
    if (!f) {
      std::remove(tmp.c_str());
      throw std::runtime_error("cannot write '" + tmp + "'");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    int e = errno;
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "': " + std::strerror(e));
  }
}

void makeDir(const std::string& dir) {
  struct stat st;
  if (::stat(dir.c_str(), &st) == 0) {
    if (!S_ISDIR(st.st_mode)) throw std::runtime_error("--out '" + dir + "' is not a directory");
  } else if (::mkdir(dir.c_str(), 0777) != 0) {
    throw std::runtime_error("cannot create the directory '" + dir + "': " + std::strerror(errno));
  }
  if (::access(dir.c_str(), W_OK) != 0)
    throw std::runtime_error("--out '" + dir + "' is not writable");
}

std::string shellQuote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}
std::string gnuplotQuote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("''") : std::string(1, c);
  return o + "'";
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}
std::string psnrStr(double p) { return std::isfinite(p) ? fmt("%.2f", p) : "inf"; }
// Step factor 0: the adaptive stepping (render's default: interval bisection on the
// live fields, the cell walk on the grids).
std::string stepStr(double factor) {
  if (factor == 0) return "adaptive";
  if (factor == 1) return "Δ";
  if (factor < 1) return "Δ/" + fmt("%g", 1 / factor);
  return fmt("%g", factor) + "Δ";
}
std::string stepAscii(double factor) {
  if (factor == 0) return "adaptive";
  if (factor == 1) return "D";
  if (factor < 1) return "D/" + fmt("%g", 1 / factor);
  return fmt("%g", factor) + "D";
}

bool haveGnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

}  // namespace

BenchResult runBench(const BenchOptions& o) {
  auto log = [&](const std::string& s) {
    if (o.log) o.log(s);
  };
  if (o.width <= 0 || o.height <= 0 || o.width > 8192 || o.height > 8192)
    throw std::runtime_error("--res: expected WxH with 1 <= W, H <= 8192");
  if (o.spp <= 0 || o.referenceSpp <= 0) throw std::runtime_error("--spp must be positive");
  if (o.outDir.empty()) throw std::runtime_error("--out: give a directory");
  field::ParamOverrides ov;
  for (const auto& s : o.sets) field::parseOverride(s, ov);
  field::Scene scene = field::loadScene(o.scenePath, ov);
  makeDir(o.outDir);

  const double delta = scene.render.samplingDistance;
  if (!(delta > 0)) throw std::runtime_error("the scene's sampling_distance must be positive");
  render::LiveSource live(scene);

  render::IntegratorSettings base;
  base.width = o.width;
  base.height = o.height;
  base.spp = o.spp;
  base.threads = o.threads;
  base.lights = render::lightsFromScene(scene);
  render::Camera cam = render::cameraFromScene(scene, o.width, o.height);
  // Every render at an explicit step, the rest (shadow step, light cache) as `render`
  // chooses it for the path.
  render::InputScales scales;
  scales.sceneStep = scene.render.step;
  scales.liveStep = live.defaultStep();
  auto settingsAt = [&](render::InputKind kind, double step) {
    render::IntegratorSettings s = base;
    render::StepRequest request;
    request.step = step;
    render::applyStepPolicy(kind, scales, request, s);
    return s;
  };

  BenchResult result;
  result.delta = delta;

  // The converged reference.
  render::IntegratorSettings rs = settingsAt(render::InputKind::Scene, delta * o.referenceStepFactor);
  rs.spp = o.referenceSpp;
  rs.shadowCache = false;
  rs.jitter = true;  // the jittered lattice: no banding at the reference's step
  log("reference: direct, step " + stepAscii(o.referenceStepFactor) + ", " +
      std::to_string(rs.spp) + " spp, exact shadows");
  auto t0 = Clock::now();
  fileio::Image ref = render::renderImage(live, cam, rs);
  {
    BenchRow r;
    r.path = "reference";
    r.stepFactor = o.referenceStepFactor;
    r.step = rs.step;
    r.renderSeconds = since(t0);
    r.rmse = 0;
    r.psnr = INFINITY;
    result.rows.push_back(r);
  }

  auto measure = [&](render::InputKind kind, const render::FieldSource& src, BenchRow& r) {
    render::IntegratorSettings s = settingsAt(kind, r.step);
    auto t = Clock::now();
    fileio::Image img = render::renderImage(src, cam, s);
    r.renderSeconds += since(t);
    ImageDiff d = compareImages(ref, img);
    r.rmse = d.rmse;
    r.psnr = d.psnr;
  };

  std::vector<double> directSteps{0};  // the adaptive row first
  directSteps.insert(directSteps.end(), o.directSteps.begin(), o.directSteps.end());
  for (double f : directSteps) {
    BenchRow r;
    r.path = "direct";
    r.stepFactor = f;
    r.step = f * delta;
    log("direct, step " + stepAscii(f));
    measure(render::InputKind::Scene, live, r);
    result.rows.push_back(r);
  }

  // Warm-up (OpenVDB initialisation, the thread pool) so the first timed voxelisation
  // does not pay it.
  {
    voxel::Options wo;
    wo.resolution = 16;
    wo.quiet = true;
    wo.skipWrite = true;
    wo.threads = o.threads;
    voxel::voxelizeScene(scene, wo, "");
  }
  for (int res : o.resolutions) {
    std::string vdb = o.outDir + "/.bench-" + std::to_string(::getpid()) + "-" +
                      std::to_string(res) + ".vdb";
    voxel::Options vo;
    vo.resolution = res;
    vo.quiet = true;
    vo.threads = o.threads;
    log("indirect: voxelise at " + std::to_string(res));
    auto tv = Clock::now();
    voxel::Stats vs = voxel::voxelizeScene(scene, vo, vdb);
    double voxSeconds = since(tv);
    try {
      std::vector<double> indirectSteps{0};
      indirectSteps.insert(indirectSteps.end(), o.indirectSteps.begin(), o.indirectSteps.end());
      for (double f : indirectSteps) {
        BenchRow r;
        r.path = "indirect";
        r.resolution = res;
        r.stepFactor = f;
        r.step = f * delta;
        r.voxelizeSeconds = voxSeconds;
        r.memoryBytes = vs.memoryBytes;
        log("indirect " + std::to_string(res) + ", step " + stepAscii(f));
        // Loading the grids counts as render time (as `render --volume` pays it).
        auto tl = Clock::now();
        render::GridSource grids(vdb, render::indirectOptions(scene, live));
        r.renderSeconds = since(tl);
        measure(render::InputKind::SceneGrids, grids, r);
        result.rows.push_back(r);
      }
    } catch (...) {
      std::remove(vdb.c_str());
      throw;
    }
    std::remove(vdb.c_str());
  }

  // report.csv
  std::ostringstream csv;
  csv << "path,resolution,step_factor,step,voxelize_s,render_s,total_s,rmse,psnr,memory_bytes\n";
  for (const BenchRow& r : result.rows) {
    csv << r.path << "," << (r.resolution ? std::to_string(r.resolution) : "") << ","
        << fmt("%g", r.stepFactor) << "," << fmt("%.6g", r.step) << ","
        << fmt("%.4f", r.voxelizeSeconds) << "," << fmt("%.4f", r.renderSeconds) << ","
        << fmt("%.4f", r.voxelizeSeconds + r.renderSeconds) << "," << fmt("%.6g", r.rmse)
        << "," << psnrStr(r.psnr) << "," << r.memoryBytes << "\n";
  }

  // report.md
  std::ostringstream md;
  md << "# Speed against error: " << o.scenePath;
  for (const auto& kv : o.sets) md << " --set " << kv;
  md << "\n\n";
  md << o.width << "x" << o.height << ", " << o.spp << " spp, Δ = " << fmt("%g", delta)
     << ". Reference: the direct path on the jittered lattice at step " << stepStr(o.referenceStepFactor) << ", "
     << o.referenceSpp << " spp, exact shadow rays (" << fmt("%.2f", result.rows[0].renderSeconds)
     << " s). Step \"adaptive\": render's default (interval bisection on the live fields, the "
        "cell walk on the grids); the other rows march the fixed lattice without jitter. "
        "RMSE/PSNR of the premultiplied RGB against it. Render s of the indirect path "
        "includes loading the grids; voxelise s includes writing them; memory is the "
        "grids' in-memory size.\n\n";
  md << "| path | resolution | step | voxelise s | render s | RMSE | PSNR | memory |\n";
  md << "|---|---|---|---|---|---|---|---|\n";
  for (size_t i = 1; i < result.rows.size(); ++i) {
    const BenchRow& r = result.rows[i];
    md << "| " << r.path << " | " << (r.resolution ? std::to_string(r.resolution) + "³" : "-")
       << " | " << stepStr(r.stepFactor) << " | "
       << (r.path == "indirect" ? fmt("%.3f", r.voxelizeSeconds) : std::string("-")) << " | "
       << fmt("%.3f", r.renderSeconds) << " | " << fmt("%.5f", r.rmse) << " | "
       << psnrStr(r.psnr) << " | "
       << (r.memoryBytes ? fmt("%.1f MiB", r.memoryBytes / 1048576.0) : std::string("-"))
       << " |\n";
  }

  // error-vs-time.png (gnuplot), through temporary files.
  std::string png = o.outDir + "/error-vs-time.png";
  if (!haveGnuplot()) {
    result.plotMessage = "gnuplot is not installed (apt-get install gnuplot-nox): "
                         "error-vs-time.png not written";
    md << "\n(No plot: gnuplot is not installed.)\n";
  } else {
    std::string dat = tempName(o.outDir + "/.bench-plot") + ".dat";
    std::string gp = tempName(o.outDir + "/.bench-plot") + ".gp";
    std::string tmpPng = tempName(png) + ".png";
    std::ostringstream d;
    d << "# direct: render s, rmse, label\n";
    for (const BenchRow& r : result.rows)
      if (r.path == "direct")
        d << fmt("%.6g", std::max(r.renderSeconds, 1e-4)) << " " << fmt("%.6g", std::max(r.rmse, 1e-8))
          << " \"" << stepAscii(r.stepFactor) << "\"\n";
    d << "\n\n# indirect: voxelise + render s, rmse, label\n";
    std::vector<const BenchRow*> ind;
    for (const BenchRow& r : result.rows)
      if (r.path == "indirect") ind.push_back(&r);
    std::sort(ind.begin(), ind.end(), [](const BenchRow* a, const BenchRow* b) {
      return a->voxelizeSeconds + a->renderSeconds < b->voxelizeSeconds + b->renderSeconds;
    });
    for (const BenchRow* r : ind)
      d << fmt("%.6g", std::max(r->voxelizeSeconds + r->renderSeconds, 1e-4)) << " "
        << fmt("%.6g", std::max(r->rmse, 1e-8)) << " \"" << r->resolution << ","
        << stepAscii(r->stepFactor) << "\"\n";
    d << "\n\n# indirect, render only\n";
    for (const BenchRow* r : ind)
      d << fmt("%.6g", std::max(r->renderSeconds, 1e-4)) << " " << fmt("%.6g", std::max(r->rmse, 1e-8))
        << " \"\"\n";
    // The indirect path's curve: its Pareto front (each point faster than every more
    // accurate one), the best error reachable in a given total time.
    d << "\n\n# indirect, Pareto front of voxelise + render\n";
    double best = INFINITY;
    for (const BenchRow* r : ind)
      if (r->rmse < best) {
        best = r->rmse;
        d << fmt("%.6g", std::max(r->voxelizeSeconds + r->renderSeconds, 1e-4)) << " "
          << fmt("%.6g", std::max(r->rmse, 1e-8)) << " \"\"\n";
      }
    std::ostringstream s;
    s << "set terminal pngcairo size 900,600 noenhanced\n"
      << "set output " << gnuplotQuote(tmpPng) << "\n"
      << "set logscale xy\nset grid\n"
      << "set xlabel 'time (s)'\nset ylabel 'RMSE against the reference'\n"
      << "set title " << gnuplotQuote("error against time: " + o.scenePath) << "\n"
      << "set key top right\n"
      << "plot " << gnuplotQuote(dat) << " index 0 using 1:2 with linespoints lw 2 pt 7 lc rgb '#d62728' title 'direct (render)', "
      << "'' index 0 using 1:2:3 with labels offset 1,0.7 notitle, "
      << "'' index 1 using 1:2 with points pt 5 ps 1.2 lc rgb '#1f77b4' title 'indirect (voxelise + render)', "
      << "'' index 3 using 1:2 with lines lw 2 lc rgb '#1f77b4' title 'indirect, best error for the time', "
      << "'' index 1 using 1:2:3 with labels offset 1,-0.7 notitle, "
      << "'' index 2 using 1:2 with points pt 4 lc rgb '#ff7f0e' title 'indirect (render only)'\n";
    try {
      writeAtomic(dat, d.str());
      writeAtomic(gp, s.str());
      std::string cmd = "gnuplot " + shellQuote(gp) + " 2>&1";
      std::string out;
      if (FILE* p = ::popen(cmd.c_str(), "r")) {
        char buf[256];
        while (std::fgets(buf, sizeof buf, p)) out += buf;
        int st = ::pclose(p);
        struct stat sb;
        if (st == 0 && ::stat(tmpPng.c_str(), &sb) == 0 && sb.st_size > 0 &&
            std::rename(tmpPng.c_str(), png.c_str()) == 0) {
          result.plotted = true;
        } else {
          result.plotMessage = "gnuplot failed, error-vs-time.png not written: " + out;
        }
      } else {
        result.plotMessage = "cannot run gnuplot, error-vs-time.png not written";
      }
    } catch (const std::exception& e) {
      result.plotMessage = std::string("plot not written: ") + e.what();
    }
    std::remove(dat.c_str());
    std::remove(gp.c_str());
    std::remove(tmpPng.c_str());
    if (result.plotted) md << "\n![error against time](error-vs-time.png)\n";
    else md << "\n(No plot: " << result.plotMessage << ")\n";
  }
  writeAtomic(o.outDir + "/report.csv", csv.str());
  writeAtomic(o.outDir + "/report.md", md.str());
  return result;
}

}  // namespace vdbtools
