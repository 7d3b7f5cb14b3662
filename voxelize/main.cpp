// voxelize: SCENE.cvg -> OUT.vdb (sparse OpenVDB grids; OUT.nvdb: NanoVDB). A thin layer
// over libvoxel; option text is parsed here and by cliutil (cli/cli_args.h), the values
// checked by libvoxel (voxel/voxelize_request.h, shared with the Python module).
// --tolerance E hands the choice of the voxel size to voxel::voxelizeToTolerance
// (voxelize/src/tolerance.cpp), which checks E itself (the single place of that check).
// --frames A-B voxelises a sequence, the scene's `frame` param set per frame, through
// cliutil's frame runner (cli/frame_runner.h: several frames at once when cores are free).
// --brick i/N writes part i of N (voxel/voxelize_parts.h; `vdbtools merge` joins them).
// Under mpirun (cli/mpi_launch.h) each rank is a part and rank 0 writes the file
// (voxel/voxelize_distributed.h), or with --frames the frames are dealt to the ranks,
// each writing its own; errors are printed once, by rank 0.
#include "cli/cli_args.h"
#include "cli/frame_runner.h"
#include "cli/frames.h"
#include "cli/mpi_frames.h"
#include "cli/mpi_launch.h"
#include "cli/mpi_start.h"
#include "cli/slow_step_notice.h"
#include "field/file_formats.h"
#include "voxel/voxelize_distributed.h"
#include "voxel/voxelize_parts.h"
#include "voxel/voxelize_request.h"
#include "voxel/voxelizer.h"

#include "field/scene.h"
#include "fileio/nanovdb_write.h"
#include "fileio/output_path.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <vector>
#include <unistd.h>

namespace {

// Under mpirun only rank 0 prints errors (every rank meets the same ones).
const bool speaks = cli::launchedRank() == 0;

int fail(const std::string& msg) { return speaks ? cli::printError("voxelize", msg) : 1; }

}  // namespace

int main(int argc, char** argv) {
  int mpiStatus = 0;
  const std::unique_ptr<cli::MpiSession> mpi = cli::startMpi("voxelize", &argc, &argv, mpiStatus);
  if (mpiStatus) return mpiStatus;
  field::registerFileFormats();  // volume("x.vdb"), image("x.png") in scenes
  CLI::App app{"voxelize: sample a CVG scene onto sparse OpenVDB grids (density, color, "
               "attributes), ready for Blender and vdb_render"};
  std::string scenePath, outPath, boundsStr, fieldsStr, maxMem, toleranceStr, framesStr, brickStr, brickPlan, storeFieldsStr;
  int res = 128, threads = 0, maxRes = 2048, jobs = 0;
  double voxelSize = 0;
  bool half = false, quiet = false, allowNan = false, sceneAxes = false;
  std::vector<std::string> sets, fieldSets;
  app.add_option("scene", scenePath, "scene file (.cvg)")->required();
  app.add_option("-o,--output", outPath,
                 "output .vdb file (written atomically); a name ending in .nvdb writes NanoVDB: "
                 "the same grids, names, types and transform, without the file's and the "
                 "grids' metadata (fieldvol_* keys: scene, params, sampling distance, opacity "
                 "mapping, bounds, axes, the view for the Blender add-on, tolerance; "
                 "fieldvol_attribute_apron; the axes' "
                 "rotation itself is in the transform), as 32-bit floats")
      ->required();
  auto* resOpt = app.add_option("--res", res, "voxels along the longest side of the bounds")
                     ->capture_default_str();
  app.add_option("--voxel-size", voxelSize, "voxel size in world units (instead of --res)")
      ->excludes(resOpt);
  app.add_option("--tolerance", toleranceStr,
                 "choose the voxel size for an error instead: refine from 64 voxels on the "
                 "longest side until the RMS difference between the live fields and the "
                 "grids' trilinear reconstruction (opacity, and each attribute where there "
                 "is matter; hashed sample points in the active leaves) is <= E for every "
                 "quantity; the p99 and max are reported too (near a jump in opacity the max "
                 "stays ~half the jump at any voxel size). Reports the chosen size and the "
                 "achieved error, also in the file's metadata. If --max-res or --max-memory "
                 "stops it first, the finest grid is written with a warning (exit 0); a "
                 "tolerance predicted to need more than 4 x --max-res is refused. E is in "
                 "opacity units for the opacity, in each attribute's own units for it")
      ->type_name("E");
  app.add_option("--max-res", maxRes,
                 "with --tolerance: the finest resolution tried (voxels along the longest side)")
      ->capture_default_str();
  app.add_option("--bounds", boundsStr,
                 "x0,y0,z0,x1,y1,z1 (default: the scene's render bounds, else derived from "
                 "the opacity by interval analysis)");
  app.add_option("--fields", fieldsStr,
                 "comma-separated grids to write (default: density, color and every other "
                 "attribute the scene sets)");
  app.add_option("--store-fields", storeFieldsStr,
                 "comma-separated scene fields (`field NAME = ...`) to write too, each as a "
                 "float grid NAME of the field's own values (before any transfer function), "
                 "active wherever it is not 0. `render SCENE --field "
                 "NAME=OUT.vdb` then classifies after reconstruction: a transfer function "
                 "of F (isobands, lut) sees a smooth F, not an interpolated step. With "
                 "--tolerance, only the stored fields are measured (in their own units)");
  app.add_flag("--half", half, "store float grids as half floats");
  app.add_flag("--scene-axes", sceneAxes,
               "keep the scene's own axes in the file. By default the scene's up axis (its "
               "camera's up, snapped to the nearest axis; +y in the bundled scenes) is turned "
               "onto +z, so Blender (z up) shows the grids upright: a y-up scene's (x, y, z) "
               "is the file's (x, -z, y). The rotation is in the grids' transform and the "
               "metadata (fieldvol_axes), and render, volume(\"x.vdb\") and vdbtools diff undo "
               "it");
  app.add_option("--set", sets, "override a scene parameter: name=value (repeatable)");
  app.add_option("--field", fieldSets,
                 "use a stored grid for a field: NAME=FILE.vdb reads the float grid NAME of "
                 "FILE in place of `field NAME`'s definition (repeatable; as render --field)");
  app.add_option("--threads", threads, "worker threads (default: all cores)");
  app.add_option("--max-memory", maxMem, "memory limit, e.g. 4G or 512M (default: half the RAM)");
  app.add_flag("--allow-nonfinite", allowNan,
               "write NaN/inf produced by expressions as 0/+-FLT_MAX instead of failing");
  app.add_flag("-q,--quiet", quiet, "no progress bar and no summary");
  app.add_option("--frames", framesStr,
                 "a sequence: A-B, A-B:STEP or N; each frame is voxelised with the scene's "
                 "param 'frame' set to its number (the scene must declare it) and written to "
                 "-o's name with the number: out.vdb -> out_0001.vdb ... (4 digits, more when "
                 "needed; out_##.vdb pads to the #s), which Blender imports as a sequence. "
                 "Frames run several at once when cores are free (--jobs), each as it would "
                 "alone. A failing frame stops the run with its number: it leaves no file; "
                 "frames finished (or running) by then keep theirs. At most 100000 frames")
      ->type_name("RANGE");
  app.add_option("--jobs", jobs,
                 "with --frames: frames at once (default: auto, the first frame alone, then "
                 "as many as --threads and the memory the first took allow; at most 16); "
                 "each frame's --max-memory is its own");

  app.add_option("--brick", brickStr,
                 "write part i of N (0 <= i < N) of the voxelisation, for batch schedulers "
                 "without MPI (a Slurm array: --brick $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT): "
                 "the bricks of 128^3 voxels dealt to it by the cost the interval pass "
                 "estimates (every part computes the same deal). `vdbtools merge PARTS... -o "
                 "OUT.vdb` joins the N parts into the file one run writes. A .vdb only; not with "
                 "--tolerance or --frames")
      ->type_name("i/N");
  app.add_option("--brick-plan", brickPlan,
                 "with --brick: also write the deal as CSV (every brick's origin, the cost the "
                 "interval pass estimates for it, its part), e.g. to choose N")
      ->type_name("FILE");
  cli::addMpiInfoFlag(app, "voxelize",
                      "`mpirun -np N voxelize ...` voxelises one part per rank (--brick i/N and "
                      "vdbtools merge work without MPI too)");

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

  // The options' text into values; libvoxel checks them (voxel/voxelize_request.h).
  voxel::VoxelizeRequest rq;
  if (app.count("--res")) rq.resolution = res;
  if (app.count("--voxel-size")) rq.voxelSize = voxelSize;
  if (app.count("--max-res")) rq.maxResolution = maxRes;
  rq.half = half;
  rq.threads = threads;
  rq.quiet = quiet;
  rq.allowNonFinite = allowNan;
  rq.sceneAxes = sceneAxes;
  rq.warn = [](const std::string& w) { std::fprintf(stderr, "voxelize: warning: %s\n", w.c_str()); };
  voxel::VoxelizeSettings settings;
  try {
    if (app.count("--tolerance")) {
      // Any number strtod reads, nan and inf included: the library says what it accepts.
      const char* b = toleranceStr.c_str();
      char* e = nullptr;
      const double tolerance = std::strtod(b, &e);
      while (e && *e == ' ') ++e;
      if (toleranceStr.empty() || e == b || *e != '\0')
        return fail("--tolerance: '" + toleranceStr + "' is not a number");
      rq.tolerance = tolerance;
    }
    if (!boundsStr.empty()) {
      std::array<double, 6> b;
      cli::parseBounds("--bounds", boundsStr, b.data(), b.data() + 3);
      rq.bounds = b;
    }
    if (!fieldsStr.empty()) rq.fields = cli::splitList(fieldsStr);
    if (!storeFieldsStr.empty()) rq.storedFields = cli::splitList(storeFieldsStr);
    if (!maxMem.empty()) rq.maxMemoryBytes = cli::parseBytes("--max-memory", maxMem);
    if (app.count("--brick")) {
      const voxel::PartSpec part = voxel::parsePartSpec(brickStr, "--brick");
      rq.partIndex = part.index;
      rq.partCount = part.count;
    }
    rq.partPlanPath = brickPlan;
    settings = voxel::settingsFor(rq);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  const bool byTolerance = settings.byTolerance;
  voxel::Options& opt = settings.options;
  if (byTolerance && !quiet)
    settings.tolerance.log = [](const std::string& line) { std::cerr << line << "\n"; };
  const bool sequence = app.count("--frames") > 0;
  if (!sequence && app.count("--jobs")) return fail("--jobs needs --frames");
  if (sequence && app.count("--brick")) return fail("--brick cannot be combined with --frames");
  if (jobs < 0 || jobs > cli::kMaxJobs)
    return fail("--jobs must be 0 (auto) to " + std::to_string(cli::kMaxJobs));
  if (half && fileio::isNanoVdbPath(outPath))
    return fail("--half: NanoVDB (.nvdb) output stores 32-bit floats; write a .vdb for half "
                "floats");
  cli::FrameRange frames;
  try {
    if (sequence) frames = cli::parseFrameRange("--frames", framesStr);
  } catch (const std::exception& e) {
    return fail(e.what());
  }

  if (mpi && !sequence) {  // one part per rank, merged and written by rank 0
    try {
      const voxel::DistributedStats ds = voxel::runVoxelizeDistributed(
          *mpi,
          [&] {
            field::ParamOverrides overrides;
            for (auto& s : sets) field::parseOverride(s, overrides);
            for (auto& s : fieldSets) field::parseFieldOverride(s, overrides);
            fileio::checkInputFile(scenePath);
            field::Scene scene = [&] {
              cli::SlowStepNotice slow("voxelize: parsing " + scenePath, mpi->root() && !quiet);
              return field::loadScene(scenePath, overrides);
            }();
            if (mpi->root())
              for (const std::string& w : scene.warnings)
                std::fprintf(stderr, "voxelize: warning: %s\n", w.c_str());
            return scene;
          },
          settings, outPath);
      if (mpi->root() && !quiet) {
        std::cerr << "wrote " << outPath << " from " << mpi->size() << " MPI rank(s)\n";
        for (const std::string& line : ds.ranks) std::cerr << "  " << line << "\n";
        std::cerr << voxel::formatMergeSummary(ds.merge);
      }
      return 0;
    } catch (const std::exception& e) {
      return speaks ? cli::printError("voxelize", e) : 1;
    }
  }

  bool tty = !quiet && !sequence && ::isatty(STDERR_FILENO);
  if (tty) {
    opt.progress = [](const char* stage, double f) {
      int w = 30, n = int(f * w + 0.5);
      std::fprintf(stderr, "\r%-10.10s [%.*s%*s] %3d%%", stage, n,
                   "##############################", w - n, "", int(f * 100 + 0.5));
      if (f >= 1.0) std::fprintf(stderr, "\n");
      std::fflush(stderr);
    };
  }

  // One voxelisation to `out`: the summary (quiet: the warnings only) as text; the
  // tolerance search's lines go to `log` (stderr when null).
  auto voxelizeOne = [&](const field::Scene& scene, voxel::VoxelizeSettings set,
                         const std::string& out, std::string* log) {
    std::ostringstream report;
    if (tty && byTolerance) std::fprintf(stderr, "\n");
    if (log && set.tolerance.log)
      set.tolerance.log = [log](const std::string& line) { *log += line + "\n"; };
    const voxel::ToleranceStats ts = voxel::runVoxelize(scene, set, out);
    const voxel::Stats& st = ts.stats;
    if (!quiet) {
      report << "wrote " << out << "\n" << voxel::formatSummary(st);
      if (byTolerance) report << voxel::formatToleranceSummary(ts);
    } else {
      if (byTolerance && !ts.met)  // the warning, even when quiet
        report << "voxelize: warning: --tolerance " << toleranceStr << " not met: "
               << ts.capReason << "; wrote the finest grid built (resolution "
               << st.resolution << ")\n";
      for (auto& r : st.nonFinite)
        report << "voxelize: warning: field '" << r.field << "' produced " << r.count
               << " non-finite values; " << r.replacement << "\n";
      for (auto& w : st.warnings) report << "voxelize: warning: " << w << "\n";
    }
    return report.str();
  };

  try {
    field::ParamOverrides overrides;
    for (auto& s : sets) field::parseOverride(s, overrides);
    for (auto& s : fieldSets) field::parseFieldOverride(s, overrides);
    fileio::checkInputFile(scenePath);  // a FIFO or a device would block or never end
    field::Scene scene = [&] {
      cli::SlowStepNotice slow("voxelize: parsing " + scenePath, !quiet && !sequence);
      // A sequence's --field G_####.vdb: its first frame's file, to check the scene.
      return field::loadScene(scenePath, sequence ? cli::framedFieldOverrides(overrides, frames.frames().front())
                                                  : overrides);
    }();
    if (!sequence) {
      for (const std::string& w : scene.warnings) std::fprintf(stderr, "voxelize: warning: %s\n", w.c_str());
      std::cerr << voxelizeOne(scene, settings, outPath, nullptr);
      return 0;
    }
    // A sequence: the scene must have the param the frames set.
    if (overrides.count("frame"))
      return fail("--frames sets the param 'frame' of each frame; drop --set frame=...");
    if (!scene.params.count("frame")) {
      std::string names;
      for (const auto& [name, value] : scene.params) names += (names.empty() ? "" : ", ") + name;
      return fail("--frames: the scene '" + scenePath + "' has no param 'frame' (declare "
                  "`param frame = 1` and use it; its params: " +
                  (names.empty() ? std::string("none") : names) + ")");
    }
    if (mpi) {
      // Under mpirun the frames are dealt to the ranks (cli/mpi_frames.h); each
      // voxelises its frames whole and writes them.
      const std::vector<long> list = frames.frames();
      cli::runFramesOnRanks(*mpi, list, [&](long f) {
        field::ParamOverrides ov = cli::framedFieldOverrides(overrides, f);
        ov["frame"] = std::to_string(f);
        const field::Scene frameScene = field::loadScene(scenePath, ov);
        const std::string summary = voxelizeOne(frameScene, settings, cli::framePath(outPath, f), nullptr);
        if (!quiet) std::cerr << "frame " << f << ": " << summary;
      });
      if (!quiet && mpi->root())
        std::fprintf(stderr, "voxelize: %zu frame(s) written by %d MPI rank(s)\n", list.size(), mpi->size());
      return 0;
    }
    voxel::VoxelizeSettings frameSettings = settings;
    frameSettings.options.threads = 0;  // the runner holds the run to --threads
    cli::FrameRunOptions run;
    run.threads = opt.threads;
    run.jobs = jobs;
    run.memoryBudget = opt.maxMemoryBytes;
    const cli::FrameRunStats rs = cli::runFrames(frames.frames(), run, [&](long f) {
      field::ParamOverrides ov = cli::framedFieldOverrides(overrides, f);
      ov["frame"] = std::to_string(f);
      auto frameScene = std::make_shared<field::Scene>(field::loadScene(scenePath, ov));
      return cli::FrameWork([&, f, frameScene] {
        std::string text, log;
        for (const std::string& w : frameScene->warnings)
          text += "voxelize: warning: frame " + std::to_string(f) + ": " + w + "\n";
        const std::string summary =
            voxelizeOne(*frameScene, frameSettings, cli::framePath(outPath, f), &log);
        if (!quiet) text += "frame " + std::to_string(f) + ": ";
        return text + log + summary;
      });
    });
    if (!quiet)
      std::fprintf(stderr, "voxelize: %zu frame(s) written, %d at once, in %.2f s\n", rs.frames,
                   rs.jobs, rs.seconds);
  } catch (const cli::FrameFailure& e) {
    return cli::printFrameFailure("voxelize", e);
  } catch (const std::exception& e) {
    if (tty && !dynamic_cast<const field::SceneError*>(&e)) std::fprintf(stderr, "\n");
    return speaks ? cli::printError("voxelize", e) : 1;
  }
  return 0;
}
