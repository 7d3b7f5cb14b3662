// voxelize: SCENE.cvg -> OUT.vdb (sparse OpenVDB grids). A thin layer over libvoxel.
#include "field/file_formats.h"
#include "voxel/voxelizer.h"

#include "field/diagnostics.h"
#include "field/scene.h"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <unistd.h>

namespace {

int fail(const std::string& msg) {
  std::cerr << "voxelize: error: " << msg << "\n";
  return 1;
}

bool parseBounds(const std::string& s, double lo[3], double hi[3]) {
  std::vector<double> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    double d = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0') return false;
    v.push_back(d);
  }
  if (v.size() != 6) return false;
  for (int i = 0; i < 3; ++i) lo[i] = v[i], hi[i] = v[i + 3];
  return true;
}

// "4G", "512M", "1000000" -> bytes; 0 on error.
uint64_t parseBytes(const std::string& s) {
  char* end = nullptr;
  double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || !(v > 0)) return 0;
  std::string unit(end);
  double mul = 1;
  if (unit == "" || unit == "B") mul = 1;
  else if (unit == "K" || unit == "KiB" || unit == "k") mul = 1024.0;
  else if (unit == "M" || unit == "MiB") mul = 1024.0 * 1024;
  else if (unit == "G" || unit == "GiB") mul = 1024.0 * 1024 * 1024;
  else if (unit == "T" || unit == "TiB") mul = 1024.0 * 1024 * 1024 * 1024;
  else return 0;
  return uint64_t(v * mul);
}

}  // namespace

int main(int argc, char** argv) {
  field::registerFileFormats();  // volume("x.vdb"), image("x.png") in scenes
  CLI::App app{"voxelize: sample a CVG scene onto sparse OpenVDB grids (density, color, "
               "attributes), ready for Blender and vdb_render"};
  std::string scenePath, outPath, boundsStr, fieldsStr, maxMem;
  int res = 128, threads = 0;
  double voxelSize = 0;
  bool half = false, quiet = false, allowNan = false;
  std::vector<std::string> sets;
  app.add_option("scene", scenePath, "scene file (.cvg)")->required();
  app.add_option("-o,--output", outPath, "output .vdb file (written atomically)")->required();
  auto* resOpt = app.add_option("--res", res, "voxels along the longest side of the bounds")
                     ->capture_default_str();
  app.add_option("--voxel-size", voxelSize, "voxel size in world units (instead of --res)")
      ->excludes(resOpt);
  app.add_option("--bounds", boundsStr,
                 "x0,y0,z0,x1,y1,z1 (default: the scene's render bounds, else derived from "
                 "the opacity by interval analysis)");
  app.add_option("--fields", fieldsStr,
                 "comma-separated grids to write (default: density, color and every other "
                 "attribute the scene sets)");
  app.add_flag("--half", half, "store float grids as half floats");
  app.add_option("--set", sets, "override a scene parameter: name=value (repeatable)");
  app.add_option("--threads", threads, "worker threads (default: all cores)");
  app.add_option("--max-memory", maxMem, "memory limit, e.g. 4G or 512M (default: half the RAM)");
  app.add_flag("--allow-nonfinite", allowNan,
               "write NaN/inf produced by expressions as 0/+-FLT_MAX instead of failing");
  app.add_flag("-q,--quiet", quiet, "no progress bar and no summary");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return fail(e.what());
  }

  voxel::Options opt;
  opt.resolution = res;
  opt.voxelSize = voxelSize;
  opt.half = half;
  opt.threads = threads;
  opt.quiet = quiet;
  opt.allowNonFinite = allowNan;
  if (app.count("--voxel-size") && !(voxelSize > 0))
    return fail("--voxel-size must be positive, got " + std::to_string(voxelSize));
  if (!app.count("--voxel-size") && res <= 0)
    return fail("--res must be a positive number of voxels, got " + std::to_string(res));
  if (threads < 0) return fail("--threads must be >= 0");
  if (!boundsStr.empty()) {
    if (!parseBounds(boundsStr, opt.boundsMin, opt.boundsMax))
      return fail("--bounds expects six comma-separated numbers x0,y0,z0,x1,y1,z1, got '" +
                  boundsStr + "'");
    opt.hasBounds = true;
  }
  if (!fieldsStr.empty()) {
    std::stringstream ss(fieldsStr);
    std::string f;
    while (std::getline(ss, f, ','))
      if (!f.empty()) opt.fields.push_back(f);
    if (opt.fields.empty()) return fail("--fields is empty");
  }
  if (!maxMem.empty()) {
    opt.maxMemoryBytes = parseBytes(maxMem);
    if (!opt.maxMemoryBytes)
      return fail("--max-memory expects a size such as 4G, 512M or a byte count, got '" +
                  maxMem + "'");
  }

  bool tty = !quiet && ::isatty(STDERR_FILENO);
  if (tty) {
    opt.progress = [](const char* stage, double f) {
      int w = 30, n = int(f * w + 0.5);
      std::fprintf(stderr, "\r%-10.10s [%.*s%*s] %3d%%", stage, n,
                   "##############################", w - n, "", int(f * 100 + 0.5));
      if (f >= 1.0) std::fprintf(stderr, "\n");
      std::fflush(stderr);
    };
  }

  try {
    field::ParamOverrides overrides;
    for (auto& s : sets) field::parseOverride(s, overrides);
    field::Scene scene = field::loadScene(scenePath, overrides);
    voxel::Stats st = voxel::voxelizeScene(scene, opt, outPath);
    if (!quiet) {
      std::cerr << "wrote " << outPath << "\n" << voxel::formatSummary(st);
    } else {
      for (auto& r : st.nonFinite)
        std::cerr << "voxelize: warning: field '" << r.field << "' produced " << r.count
                  << " non-finite values; " << r.replacement << "\n";
    }
  } catch (const field::SceneError& e) {
    std::cerr << e.what();
    std::string w = e.what();
    if (w.empty() || w.back() != '\n') std::cerr << "\n";
    return 1;
  } catch (const std::exception& e) {
    if (tty) std::fprintf(stderr, "\n");
    return fail(e.what());
  }
  return 0;
}
