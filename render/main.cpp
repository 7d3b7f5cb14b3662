// render: one integrator, three inputs. A thin CLI over librender:
//   render SCENE.cvg -o OUT            direct: the live fields
//   render SCENE.cvg --volume G.vdb    indirect: every field the grids hold from the grids
//   render ANY.vdb -o OUT              a third-party file, framed automatically
// Option text is parsed here and by cliutil (cli/cli_args.h); librender checks the values
// and sets the render up (render/render_request.h, shared with the Python module), with
// the defaults per input kind (steps, shadows, framing) of its policy
// (render/render_policy.h).
// --frames A-B renders a sequence, the scene's `frame` param set per frame, through
// cliutil's frame runner (cli/frame_runner.h: several frames at once when cores are free).
// Under mpirun (cli/mpi_launch.h) the image's tiles are dealt to the ranks
// (render/mpi_pixel_deal.h) and rank 0 writes it, or a sequence's frames are dealt to the
// ranks, each writing its own; errors are printed once, by rank 0.
#include "cli/cli_args.h"
#include "cli/frame_runner.h"
#include "cli/frames.h"
#include "cli/mpi_frames.h"
#include "cli/mpi_launch.h"
#include "cli/mpi_start.h"
#include "cli/slow_step_notice.h"
#include "field/file_formats.h"
#include "field/scene.h"
#include "fileio/nanovdb_write.h"
#include "fileio/output_path.h"
#include "render/mpi_pixel_deal.h"
#include "render/render_policy.h"
#include "render/render_request.h"

#include <CLI/CLI.hpp>

#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>

namespace {

render::dvec3 toVec(const std::array<double, 3>& v) { return {v[0], v[1], v[2]}; }

// "dir=x,y,z[,color=r,g,b]" or "pos=x,y,z[,color=r,g,b]"; also "intensity=k".
render::LightDesc parseLight(const std::string& spec) {
  render::LightDesc L;
  L.color = {1, 1, 1};
  double intensity = 1;
  bool kindSet = false;
  size_t i = 0;
  while (i < spec.size()) {
    size_t eq = spec.find('=', i);
    if (eq == std::string::npos) throw std::runtime_error("--light '" + spec + "': expected key=value");
    std::string key = spec.substr(i, eq - i);
    size_t end = spec.find('=', eq + 1);
    // the value runs to the comma before the next key (or the end)
    size_t stop = end == std::string::npos ? spec.size() : spec.rfind(',', end);
    std::string val = spec.substr(eq + 1, stop - eq - 1);
    i = stop == spec.size() ? stop : stop + 1;
    std::array<double, 3> a;
    const bool isVec = cli::tryParseVec3(val, a);
    const render::dvec3 v = isVec ? toVec(a) : render::dvec3(0);
    if (key == "dir" || key == "direction") {
      if (!isVec || glm::length(v) == 0) throw std::runtime_error("--light: bad direction '" + val + "'");
      L.kind = render::LightDesc::Kind::Directional;
      L.direction = v;
      kindSet = true;
    } else if (key == "pos" || key == "position") {
      if (!isVec) throw std::runtime_error("--light: bad position '" + val + "'");
      L.kind = render::LightDesc::Kind::Point;
      L.position = v;
      kindSet = true;
    } else if (key == "color" || key == "colour") {
      if (!isVec) throw std::runtime_error("--light: bad color '" + val + "'");
      L.color = v;
    } else if (key == "intensity") {
      intensity = cli::parseNumber(val, "--light intensity");
    } else {
      throw std::runtime_error("--light: unknown key '" + key + "' (dir, pos, color, intensity)");
    }
  }
  if (!kindSet) throw std::runtime_error("--light '" + spec + "': give dir=x,y,z or pos=x,y,z");
  L.color *= intensity;
  return L;
}


}  // namespace

int main(int argc, char** argv) {
  // Under mpirun only rank 0 prints errors (every rank meets the same ones).
  const bool speaks = cli::launchedRank() == 0;
  int mpiStatus = 0;
  const std::unique_ptr<cli::MpiSession> mpi = cli::startMpi("render", &argc, &argv, mpiStatus);
  if (mpiStatus) return mpiStatus;
  field::registerFileFormats();  // volume("x.vdb"), image("x.png") in scenes
  CLI::App app{
      "render: ray-march volumes with one integrator for every input.\n"
      "  render SCENE.cvg -o OUT.png                 direct: the scene's live fields\n"
      "  render SCENE.cvg --volume G.vdb -o OUT.exr  indirect: fields from voxelize's grids\n"
      "  render ANY.vdb -o OUT.png                   a .vdb file, framed automatically\n"
      "Camera, lights and render settings come from the scene; options override them.\n"
      "Output: .exr (float RGBA, premultiplied, optional Z) or .png (8-bit sRGB + alpha)."};
  std::string input, outputArg, resStr, eyeS, lookS, upS, modeS = "dvr", volumeArg, gridName;
  std::string framesStr;
  int jobs = 0;
  double stepVoxels = 0, absorb = 0.1, scatter = 1.5;
  std::vector<std::string> sets, fieldSets, lightSpecs;
  int spp = 0, threads = 0;
  double maxSamples = 1e11;
  double step = 0, fov = 0;
  bool quiet = false, noShadows = false, depth = false, flat = false, exactShadows = false;
  bool strict = false;
  bool fixedSteps = false, antiAlias = false, jitter = false;
  double tolerance = 1.0 / 255;
  int maxSpp = 256;
  double shadowStep = 0;
  double shadowSpread = -1;  // -1: the default for the input
  app.add_option("input", input, "Scene file (.cvg) or grid file (.vdb)")->required();
  app.add_option("--volume", volumeArg,
                 "With a scene: render the grids voxelize wrote (indirect path); with --frames "
                 "a name with #s (out_####.vdb) pairs each frame with its file");
  app.add_option("--grid", gridName, "Grid to render from a .vdb (default: density, else the first float grid)");
  app.add_option("--step-voxels", stepVoxels, "March the fixed lattice of this step in voxels of the grid instead of the cell walk (--fixed-steps alone: 2 for a .vdb input, with shadow rays at the same step)");
  app.add_option("--absorb", absorb, "Third-party fog: absorption per unit density per voxel (vdb_render's -absorb)")
      ->capture_default_str();
  app.add_option("--scatter", scatter, "Third-party fog: scattering per unit density per voxel (vdb_render's -scatter)")
      ->capture_default_str();
  app.add_option("-o,--output", outputArg, "Output image (.exr or .png)")->required();
  app.add_option("--res", resStr, "Image size WxH (default: the scene's render block, else 512x512)");
  app.add_option("--spp", spp, "Samples per pixel in every pixel (default: scene, else 1, at the pixel's centre)");
  app.add_option("--tolerance", tolerance,
                 "Error allowed per pixel and channel of premultiplied RGBA (default 1/255): "
                 "the live fields' interval bisection budget, and --anti-alias's stopping rule");
  app.add_flag("--anti-alias", antiAlias,
               "Adaptive anti-aliasing: pixels at edges and sub-pixel features get 4, 16, 64, 256 "
               "stratified samples until two levels agree within --tolerance");
  app.add_option("--max-spp", maxSpp, "--anti-alias: the cap of samples per pixel (default 256)");
  app.add_flag("--jitter", jitter,
               "The stochastic sampler: the fixed lattice's first sample along each ray "
               "jittered per pixel sample (noise instead of banding; the default before the adaptive "
               "stepping)");
  app.add_option("--step", step, "March the fixed lattice of this step in world units instead of the adaptive stepping (the cell walk on grids, interval bisection of the scene's step on live fields)");
  app.add_flag("--fixed-steps", fixedSteps,
               "March the fixed lattice of the default step instead of the adaptive stepping "
               "(grids: the cell walk, exact transmittance for the trilinear grid; live "
               "fields: the interval bisection)");
  app.add_option("--eye", eyeS, "Camera position x,y,z");
  app.add_option("--look-at", lookS, "Camera target x,y,z");
  app.add_option("--up", upS,
                 "camera up vector x,y,z; for a .vdb on its own also the up axis it is "
                 "framed with (default: voxelize's recorded scene up; +z for files written "
                 "by Blender; +y for Houdini, Maya, Bifrost, EmberGen; else +z if the volume "
                 "is tallest along z, else +y)");
  app.add_option("--fov", fov, "Vertical field of view, degrees");
  app.add_option("--light", lightSpecs,
                 "Replace the scene's lights (repeatable): dir=x,y,z[,color=r,g,b][,intensity=k] "
                 "or pos=x,y,z[,...]");
  app.add_option("--mode", modeS, "dvr (default), mip, or iso=L1,L2,... (iso-surfaces of the geometry field)");
  app.add_flag("--no-shadows", noShadows, "Do not attenuate lights by the volume");
  app.add_flag("--strict", strict,
               "Refuse a .vdb grid holding NaN or inf values (default: read them as 0, i.e. "
               "empty, with a warning giving their count and the first voxel)");
  app.add_flag("--exact-shadows", exactShadows,
               "One shadow ray per shaded sample instead of the cached light transmittance");
  app.add_option("--shadow-spread", shadowSpread,
                 "Light cache: where the cached transmittances around a sample differ by more "
                 "than this, the sample gets its own shadow ray (default 0.3; 1 for a .vdb "
                 "input: no cap). The adaptive default also gives a sample its own ray where "
                 "interpolating could cost its pixel more than half the tolerance");
  app.add_option("--shadow-step", shadowStep, "Shadow-ray step as a multiple of the step (default 2; 1 for a .vdb input at its default step)");
  app.add_flag("--flat", flat, "No Phong shading: emission-absorption with the albedo");
  app.add_flag("--depth", depth, "Add a depth (Z) channel to EXR output");
  app.add_option("--threads", threads, "Worker threads (default: all cores)");
  app.add_option("--max-samples", maxSamples,
                 "Refuse a render whose estimated primary-ray samples (pixels x spp x "
                 "steps across the bounds) exceed this; a day's work at the default")
      ->capture_default_str();
  app.add_option("--set", sets, "Override a scene param: name=value (repeatable)");
  app.add_option("--field", fieldSets,
                 "Use a stored grid for a field of the scene: NAME=FILE.vdb reads the float "
                 "grid NAME of FILE (written by voxelize --store-fields NAME) in place of "
                 "`field NAME`'s definition, reconstructed trilinearly; every expression that "
                 "uses NAME (transfer functions, isobands) stays live: post-classification "
                 "(repeatable; with --frames, FILE_####.vdb is each frame's file)");
  app.add_flag("-q,--quiet", quiet, "No progress bar or summary");
  app.add_option("--frames", framesStr,
                 "A sequence: A-B, A-B:STEP or N; each frame rendered with the scene's param "
                 "'frame' set to its number (the scene must declare it) to -o's name with the "
                 "number: img.png -> img_0001.png ... (4 digits, more when needed; img_##.png "
                 "pads to the #s). Frames run several at once when cores are free (--jobs), "
                 "each image the same as alone. A failing frame stops the run with its number: "
                 "it leaves no file; frames finished (or running) by then keep theirs. At most "
                 "100000 frames")
      ->type_name("RANGE");
  app.add_option("--jobs", jobs,
                 "With --frames: frames at once (default: auto, the first frame alone, then as "
                 "many as --threads and the memory the first took allow; at most 16)");
  cli::addMpiInfoFlag(app, "render", "`mpirun -np N render ...` deals the image's tiles to the ranks");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return speaks ? app.exit(e) : e.get_exit_code();
  }

  // Warnings and notices, each printed once per run: a sequence's frames would repeat
  // them (a frame's own --volume file is named by the pattern, so they read alike).
  std::mutex noticeMu;
  std::set<std::string> noticed;
  auto notice = [&](std::string line, const std::string& volume) {
    if (!volume.empty() && volume != volumeArg)
      for (size_t at = line.find(volume); at != std::string::npos; at = line.find(volume, at + volumeArg.size()))
        line.replace(at, volume.size(), volumeArg);
    std::lock_guard<std::mutex> lock(noticeMu);
    if (noticed.insert(line).second) std::fputs(line.c_str(), stderr);
  };

  // One image: the input with the overrides `ov`, the grids of `volume` (indirect; "":
  // none), written to `output`. Returns the summary lines ("" when quiet); `progressBar`:
  // the progress bar. Under mpirun with `spread` its tiles are dealt to the ranks (the
  // ranks agree on every error, rank 0 writes); without, this rank renders it alone.
  auto renderOne = [&](const field::ParamOverrides& ov, const std::string& output,
                       const std::string& volume, bool progressBar,
                       bool spread = true) -> std::string {
    cli::MpiSession* const dist = spread ? mpi.get() : nullptr;
    // The set-up, on every rank of `dist`, which agree on its errors.
    bool vdbInput = false;
    field::Scene scene;
    std::optional<render::PreparedRender> preparedBox;
    std::chrono::steady_clock::time_point tLoad;
    auto setup = [&] {
      fileio::checkImageOutputPath(output);  // refuse a bad output path before any work
      fileio::checkNotAnInput(output, {input, volume});
      fileio::checkInputFile(input);
      if (!volume.empty()) fileio::checkInputFile(volume);
      if (fileio::isNanoVdbPath(volume.empty() ? input : volume))
        throw std::runtime_error("'" + (volume.empty() ? input : volume) +
                                 "': render reads OpenVDB (.vdb) files, not NanoVDB (.nvdb)");
      vdbInput = render::inputKind(input, volume) == render::InputKind::GridFile;
      // (A line for a step that takes seconds: the progress bar starts after both.)
      const bool tell = !app.count("--frames") && !quiet && speaks;  // (frames would interleave)
      if (!vdbInput) {
        {
          cli::SlowStepNotice slow("render: parsing " + input, tell);
          scene = field::loadScene(input, ov);
        }
        if (speaks)
          for (const std::string& w : scene.warnings) notice("render: warning: " + w + "\n", volume);
        // Nor an included file or a data file the scene read (image("photo.png")).
        std::vector<std::string> inputs = scene.files;
        inputs.insert(inputs.end(), scene.dataFiles.begin(), scene.dataFiles.end());
        fileio::checkNotAnInput(output, inputs);
      } else if (!ov.empty()) {
        const bool isField = ov.begin()->first.rfind(field::kFieldOverridePrefix, 0) == 0;
        throw std::runtime_error(std::string(isField ? "--field" : "--set") + " needs a scene (.cvg) input");
      }
      if (vdbInput && !volume.empty()) throw std::runtime_error("--volume needs a scene (.cvg) input");
      // The options' text into values; librender checks them (render/render_request.h).
      render::RenderRequest rq;
      rq.gridFile = vdbInput ? input : volume;
      rq.gridName = gridName;
      rq.overridesGiven = !sets.empty();
      if (!resStr.empty()) {
        const cli::Size size = cli::parseSize("--res", resStr, 32768);
        rq.width = size.width;
        rq.height = size.height;
      }
      if (app.count("--spp")) rq.spp = spp;
      if (app.count("--tolerance")) rq.tolerance = tolerance;
      rq.antiAlias = antiAlias;
      if (app.count("--max-spp")) rq.maxSpp = maxSpp;
      rq.jitter = jitter;
      if (app.count("--step")) rq.step = step;
      if (app.count("--step-voxels")) rq.stepVoxels = stepVoxels;
      rq.fixedSteps = fixedSteps;
      if (app.count("--shadow-step")) rq.shadowStep = shadowStep;
      if (app.count("--shadow-spread")) rq.shadowSpread = shadowSpread;
      if (app.count("--fov")) rq.fov = fov;
      if (!eyeS.empty()) rq.eye = toVec(cli::parseVec3("--eye", eyeS));
      if (!lookS.empty()) rq.lookAt = toVec(cli::parseVec3("--look-at", lookS));
      if (!upS.empty()) rq.up = toVec(cli::parseVec3("--up", upS));
      for (const auto& s : lightSpecs) rq.lights.push_back(parseLight(s));
      if (modeS == "dvr") rq.mode = render::RenderMode::Dvr;
      else if (modeS == "mip") rq.mode = render::RenderMode::Mip;
      else if (modeS.rfind("iso=", 0) == 0) {
        rq.mode = render::RenderMode::Iso;
        for (const std::string& tok : cli::splitList(modeS.substr(4)))
          rq.isoLevels.push_back(cli::parseNumber(tok, "--mode iso"));
      } else {
        throw std::runtime_error("--mode '" + modeS + "': expected dvr, mip or iso=LEVELS");
      }
      rq.noShadows = noShadows;
      rq.strict = strict;
      rq.exactShadows = exactShadows;
      rq.flat = flat;
      rq.depth = depth;
      rq.absorb = absorb;
      rq.scatter = scatter;
      rq.threads = threads;
      rq.maxSamples = maxSamples;
      rq.warn = [&](const std::string& w) {
        if (speaks) notice("render: warning: " + w + "\n", volume);
      };
      tLoad = std::chrono::steady_clock::now();
      cli::SlowStepNotice slow(vdbInput ? "render: reading " + input
                                        : "render: compiling the scene's fields (region programs)",
                               tell);
      preparedBox.emplace(render::prepareRender(vdbInput ? nullptr : &scene, rq));
    };
    if (dist) dist->step(setup);
    else setup();
    render::PreparedRender& prepared = *preparedBox;
    render::IntegratorSettings& st = prepared.settings;
    if (!quiet && speaks && !prepared.framing.empty()) notice("render: " + prepared.framing + "\n", volume);

    bool tty = progressBar;
    std::mutex mu;
    int lastPct = -1;
    if (tty)
      st.progress = [&](double f) {
        int pct = int(f * 100);
        std::lock_guard<std::mutex> lock(mu);
        if (pct == lastPct) return;
        lastPct = pct;
        int bar = pct / 2;
        std::fprintf(stderr, "\rrender [%-50s] %3d%%", std::string(bar, '#').c_str(), pct);
      };
    // Fault injection for tests/cli/mpi.sh: this rank fails in the middle of the render,
    // while the others deal tiles with it (the MPI_Abort path below).
    if (const char* f = std::getenv("FIELDVOL_TEST_FAIL_RANK"); dist && f && std::atoi(f) == dist->rank())
      st.progress = [](double) -> void {
        throw std::runtime_error("injected failure (FIELDVOL_TEST_FAIL_RANK)");
      };
    const auto tRender = std::chrono::steady_clock::now();
    render::RenderStats stats;
    fileio::Image img;
    std::optional<render::MpiPixelDeal> pixelDeal;
    if (dist) {
      pixelDeal.emplace(*dist);
      st.deal = &*pixelDeal;
      // The ranks meet in collectives inside: a rank that fails there ends the job.
      try {
        img = render::runRender(prepared, &stats);
      } catch (const std::exception& e) {
        dist->abort("render", e.what());
      }
    } else {
      img = render::runRender(prepared, &stats);
    }
    if (tty) std::fprintf(stderr, "\n");
    const auto tWrite = std::chrono::steady_clock::now();
    if (dist) dist->step([&] { if (dist->root()) fileio::writeImage(img, output); });
    else fileio::writeImage(img, output);
    const auto tEnd = std::chrono::steady_clock::now();
    auto secs = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
    std::string summary;
    if (!quiet && (!dist || dist->root())) {
      char stepText[64];
      if (stats.cellWalk) std::snprintf(stepText, sizeof stepText, "cell walk");
      else if (stats.intervalBisection)
        std::snprintf(stepText, sizeof stepText, "interval bisection of step %g", st.step);
      else std::snprintf(stepText, sizeof stepText, "step %g", st.step > 0 ? st.step : prepared.source().defaultStep());
      char line[8192];
      std::snprintf(line, sizeof line,
                   "render: wrote %s (%dx%d, %d spp, %s, %s) in %.2f s: %llu rays, "
                   "%llu opacity + %llu shading + %llu shadow samples, %.1f%% of space occupied; "
                   "loading %.3f s, rendering %.3f s, writing %.3f s\n",
                   output.c_str(), st.width, st.height, st.spp,
                   stepText,
                   prepared.grids ? (vdbInput ? "grid file" : "indirect") : "direct", stats.seconds,
                   (unsigned long long)stats.rays, (unsigned long long)stats.opacitySamples,
                   (unsigned long long)stats.shadingSamples,
                   (unsigned long long)stats.shadowSamples, 100 * stats.occupiedFraction,
                   secs(tLoad, tRender), secs(tRender, tWrite), secs(tWrite, tEnd));
      summary += line;
      if (st.adaptivePixels) {
        std::snprintf(line, sizeof line,
                     "render: anti-aliasing to tolerance %g: %llu pixels refined (%llu at the "
                     "cap of %d spp), estimated RMS error %.2g\n",
                     st.tolerance, (unsigned long long)stats.refinedPixels,
                     (unsigned long long)stats.cappedPixels, st.maxSpp, stats.pixelErrorRms);
        summary += line;
      }
    }
    return summary;
  };

  try {
    field::ParamOverrides ov;
    for (const auto& s : sets) field::parseOverride(s, ov);
    for (const auto& s : fieldSets) field::parseFieldOverride(s, ov);
    if (!app.count("--frames")) {
      if (app.count("--jobs")) throw std::runtime_error("--jobs needs --frames");
      std::fputs(renderOne(ov, outputArg, volumeArg, !quiet && ::isatty(2)).c_str(), stderr);
      return 0;
    }
    // A sequence: a scene with the param the frames set.
    const cli::FrameRange frames = cli::parseFrameRange("--frames", framesStr);
    if (jobs < 0 || jobs > cli::kMaxJobs)
      throw std::runtime_error("--jobs must be 0 (auto) to " + std::to_string(cli::kMaxJobs));
    if (render::inputKind(input, volumeArg) == render::InputKind::GridFile)
      throw std::runtime_error("--frames needs a scene (.cvg) input");
    if (ov.count("frame"))
      throw std::runtime_error("--frames sets the param 'frame' of each frame; drop --set frame=...");
    // --field F=G_####.vdb: each frame reads its own file (as --volume G_####.vdb).
    fileio::checkInputFile(input);
    const field::Scene scene =
        field::loadScene(input, cli::framedFieldOverrides(ov, frames.frames().front()));
    if (!scene.params.count("frame")) {
      std::string names;
      for (const auto& [name, value] : scene.params) names += (names.empty() ? "" : ", ") + name;
      throw std::runtime_error("--frames: the scene '" + input + "' has no param 'frame' "
                               "(declare `param frame = 1` and use it; its params: " +
                               (names.empty() ? std::string("none") : names) + ")");
    }
    if (threads < 0) throw std::runtime_error("--threads must be 0 (all cores) or a positive count");
    const bool volumePerFrame = cli::hasFramePattern(volumeArg);
    cli::FrameRunOptions run;
    run.threads = threads > 4096 ? 4096 : threads;
    run.jobs = jobs;
    threads = 0;  // each frame: the runner holds the run to --threads
    // Frame f to its file; its summary, "render: wrote ..." as "render: frame N: wrote ...".
    auto renderFrame = [&](long f, bool spread) {
      field::ParamOverrides frameOv = cli::framedFieldOverrides(ov, f);
      frameOv["frame"] = std::to_string(f);
      const std::string summary =
          renderOne(frameOv, cli::framePath(outputArg, f),
                    volumePerFrame ? cli::framePath(volumeArg, f) : volumeArg, false, spread);
      const std::string tag = "render: ";
      return summary.rfind(tag, 0) == 0
                 ? tag + "frame " + std::to_string(f) + ": " + summary.substr(tag.size())
                 : summary;
    };
    if (mpi) {
      // Under mpirun the frames are dealt to the ranks (cli/mpi_frames.h); each renders
      // its frames whole and writes them (atomically, as always).
      const auto t0 = std::chrono::steady_clock::now();
      const std::vector<long> list = frames.frames();
      cli::runFramesOnRanks(*mpi, list, [&](long f) { std::fputs(renderFrame(f, false).c_str(), stderr); });
      if (!quiet && mpi->root())
        std::fprintf(stderr, "render: %zu frame(s) written by %d MPI rank(s) in %.2f s\n", list.size(),
                     mpi->size(), std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      return 0;
    }
    const cli::FrameRunStats rs = cli::runFrames(frames.frames(), run, [&](long f) {
      return cli::FrameWork([&, f] { return renderFrame(f, true); });
    });
    if (!quiet)
      std::fprintf(stderr, "render: %zu frame(s) written, %d at once, in %.2f s\n", rs.frames,
                   rs.jobs, rs.seconds);
  } catch (const cli::FrameFailure& e) {
    return cli::printFrameFailure("render", e);
  } catch (const std::exception& e) {
    return speaks ? cli::printError("render", e) : 1;
  }
  return 0;
}
