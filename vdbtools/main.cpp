// vdbtools: inspect and compare. A thin CLI over libvdbtools.
//   vdbtools info F.vdb [--json]
//   vdbtools compare A.exr|png B.exr|png [--diff D.png] [--tolerance RMSE]
//   vdbtools diff A.vdb B.vdb [--grid NAME] [--tolerance RMS]
//   vdbtools bench SCENE.cvg --out DIR [--res WxH] [--set k=v]
//   vdbtools import IN.nrrd|IN.raw OUT.vdb [--dims NX NY NZ --type T ...]
//   vdbtools convert IN.vdb OUT.vdb [--half | --float] [--compression none|zip|blosc]
//                    [--no-active-mask] [--grid NAME ...]
#include "field/file_formats.h"
#include "field/scene.h"
#include "fileio/image.h"
#include "vdbtools/bench.h"
#include "vdbtools/convert.h"
#include "vdbtools/grid_diff.h"
#include "vdbtools/image_compare.h"
#include "vdbtools/import.h"
#include "vdbtools/info.h"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <stdexcept>

int main(int argc, char** argv) {
  field::registerFileFormats();  // volume("x.vdb"), image("x.png") in scenes
  CLI::App app{
      "vdbtools: inspect and compare volumes and images.\n"
      "Subcommands: info, compare, diff, bench, convert, import."};
  app.require_subcommand(1);

  auto* info = app.add_subcommand(
      "info", "Every grid of a .vdb: type, class, voxel size (non-cubic noted), active voxels "
              "and tiles, value range, memory, metadata");
  std::string infoFile;
  bool json = false;
  info->add_option("file", infoFile, "The .vdb file")->required();
  info->add_flag("--json", json, "Machine-readable output");

  auto* compare = app.add_subcommand(
      "compare", "RMSE, PSNR and max error between two images (RGB of the premultiplied "
                 "images, i.e. over black; alpha separately). Exit 3 when over --tolerance");
  std::string a, b, diffOut;
  double tolerance = -1, diffScale = 10;
  compare->add_option("a", a, "First image (.exr or .png)")->required();
  compare->add_option("b", b, "Second image (.exr or .png)")->required();
  compare->add_option("--diff", diffOut, "Write |a - b| (times --diff-scale) to this image");
  compare->add_option("--diff-scale", diffScale, "Scale of the difference image")->capture_default_str();
  compare->add_option("--tolerance", tolerance, "Fail (exit 3) when the RGB RMSE exceeds this");

  auto* diff = app.add_subcommand(
      "diff", "Per-grid error statistics (max, mean, RMS of |a - b|) of two .vdb files over "
              "the union of the active regions; grids matched by name (float and vec3s); B "
              "resampled trilinearly when the transforms differ. Exit 3 when any RMS exceeds "
              "--tolerance (or a grid is in only one file, or the types differ)");
  std::string diffA, diffB, diffGrid;
  double diffTolerance = -1;
  diff->add_option("a", diffA, "First .vdb file")->required();
  diff->add_option("b", diffB, "Second .vdb file")->required();
  diff->add_option("--grid", diffGrid, "Compare only this grid");
  diff->add_option("--tolerance", diffTolerance, "Fail (exit 3) when a grid's RMS exceeds this");

  auto* bench = app.add_subcommand(
      "bench", "The speed-against-error report: a converged reference (direct path, step "
               "Delta/8, 16 spp), the direct path at steps Delta/2..4 Delta and the indirect "
               "path at grid resolutions x steps; writes DIR/report.csv, DIR/report.md and "
               "DIR/error-vs-time.png (needs gnuplot)");
  std::string benchScene, benchOut, benchRes = "128x128", benchResList, benchStepList;
  std::vector<std::string> benchSets;
  vdbtools::BenchOptions bo;
  bench->add_option("scene", benchScene, "Scene file (.cvg)")->required();
  bench->add_option("--out", benchOut, "Output directory (created if missing)")->required();
  bench->add_option("--res", benchRes, "Image size WxH")->capture_default_str();
  bench->add_option("--spp", bo.spp, "Samples per pixel of the measured renders")->capture_default_str();
  bench->add_option("--reference-spp", bo.referenceSpp, "Samples per pixel of the reference")->capture_default_str();
  bench->add_option("--resolutions", benchResList, "Grid resolutions of the indirect path, comma-separated (default 64,128,256)");
  bench->add_option("--steps", benchStepList, "Direct-path steps in units of Delta, comma-separated (default 0.5,1,2,4)");
  bench->add_option("--threads", bo.threads, "Worker threads (default: all cores)");
  bench->add_option("--set", benchSets, "Override a scene param: name=value (repeatable)");

  auto* convert = app.add_subcommand(
      "convert", "Rewrite a .vdb file: float grids stored as half (16-bit) or full float, "
                 "another compression, only some grids. Transforms, grid classes, grid and "
                 "file metadata are kept. The input is checked first; the output is written "
                 "to a temporary file and renamed (never left half-written; IN and OUT may be "
                 "the same file)");
  std::string convIn, convOut, convCodec;
  std::vector<std::string> convGrids;
  bool convHalf = false, convFloat = false, convNoMask = false, convQuiet = false;
  convert->add_option("in", convIn, "Input .vdb file")->required();
  convert->add_option("out", convOut, "Output .vdb file")->required();
  auto* halfFlag = convert->add_flag(
      "--half", convHalf, "Store float grids (float, double, vec3s, ...) as half floats: about "
                          "half the size, 11 significant bits (relative error <= 2^-11)");
  auto* floatFlag = convert->add_flag("--float", convFloat,
                                      "Store float grids at full precision (undoes --half; "
                                      "values already rounded to half stay rounded)");
  halfFlag->excludes(floatFlag);
  convert->add_option("--compression", convCodec,
                      "none, zip or blosc (default: OpenVDB's, i.e. blosc when the library has "
                      "it, else zip); the active-mask encoding of inactive voxels is kept "
                      "unless --no-active-mask")
      ->check(CLI::IsMember({"none", "zip", "blosc"}));
  convert->add_flag("--no-active-mask", convNoMask,
                    "Write inactive voxel values in full instead of OpenVDB's active-mask "
                    "encoding (both are lossless)");
  convert->add_option("--grid", convGrids,
                      "Keep only the grid(s) with this name (repeatable, or several names "
                      "after one --grid, or comma-separated); default: all")
      ->delimiter(',');
  convert->add_flag("-q,--quiet", convQuiet, "Print nothing on success");
  convert->footer("Without --half or --float each grid keeps the precision it was stored "
                  "with. Exit status: 0 success, 1 error (the output is left untouched).");

  auto* import = app.add_subcommand(
      "import", "Write a scalar volume (NRRD, or a headerless raw file described by --dims, "
                "--type, ...) as an OpenVDB float grid with the volume's own geometry "
                "(spacing, space directions, origin). Samples equal to the background stay "
                "inactive, so empty space costs nothing");
  std::string impIn, impOut, impGrid = "density", impType = "uint8", impEndian = "little";
  std::vector<int> impDims;
  std::vector<double> impSpacing, impOrigin;
  double impBackground = 0, impTolerance = 0, impScale = 1, impOffset = 0;
  size_t impHeader = 0;
  bool impHalf = false, impFog = false, impQuiet = false;
  import->add_option("in", impIn, "Input volume: .nrrd / .nhdr, or a raw file with --dims")->required();
  import->add_option("out", impOut, "Output .vdb file")->required();
  import->add_option("--grid", impGrid, "Name of the grid (default: density)");
  import->add_option("--dims", impDims, "Raw: NX NY NZ (makes the input a raw file)")->expected(3);
  import->add_option("--type", impType, "Raw: int8, uint8, int16, uint16, int32, uint32, float, double (default uint8)");
  import->add_option("--endian", impEndian, "Raw: little or big (default little)")
      ->check(CLI::IsMember({"little", "big"}));
  import->add_option("--spacing", impSpacing, "Raw: SX SY SZ sample spacing (default 1 1 1)")->expected(3);
  import->add_option("--origin", impOrigin, "Raw: X Y Z of the first sample (default 0 0 0)")->expected(3);
  import->add_option("--header", impHeader, "Raw: bytes to skip at the start of the file");
  import->add_option("--background", impBackground, "Value of inactive voxels (default 0)");
  import->add_option("--tolerance", impTolerance, "Samples within this of the background stay inactive (default 0)");
  import->add_option("--scale", impScale, "Store value * scale + offset (default 1)");
  import->add_option("--offset", impOffset, "See --scale (default 0); e.g. --scale 0.001 --offset 1 maps HU -1000 to 0");
  import->add_flag("--half", impHalf, "Store as 16-bit floats");
  import->add_flag("--fog", impFog, "Mark the grid as a fog volume (for densities)");
  import->add_flag("-q,--quiet", impQuiet, "Print nothing on success");
  import->footer("The grid's transform maps voxel (i, j, k) to the sample's position, so the "
                 "file renders and imports (Blender) where the header places it. Exit status: "
                 "0 success, 1 error (no output file is left behind).");

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help
  } catch (const CLI::ParseError& e) {
    std::cerr << "vdbtools: error: " << e.what() << "\nRun with --help for more information.\n";
    return e.get_exit_code();
  }
  try {
    if (*info) {
      std::cout << vdbtools::describeVdb(infoFile, json);
      return 0;
    }
    if (*compare) {
      fileio::Image ia = fileio::readImage(a), ib = fileio::readImage(b), d;
      vdbtools::ImageDiff r = vdbtools::compareImages(ia, ib, diffOut.empty() ? nullptr : &d, diffScale);
      std::printf("rmse %.6g  psnr %.3f dB  max %.6g  alpha-rmse %.6g  (%dx%d)\n", r.rmse,
                  r.psnr, r.maxAbs, r.alphaRmse, r.width, r.height);
      if (!diffOut.empty()) fileio::writeImage(d, diffOut);
      if (tolerance >= 0 && r.rmse > tolerance) {
        std::fprintf(stderr, "vdbtools: rmse %.6g exceeds the tolerance %.6g\n", r.rmse, tolerance);
        return 3;
      }
      return 0;
    }
    if (*diff) {
      vdbtools::GridDiffReport r = vdbtools::diffVdbFiles(diffA, diffB, diffGrid);
      std::cout << vdbtools::formatGridDiff(r);
      if (diffTolerance >= 0) {
        std::vector<std::string> bad = vdbtools::gridsOverTolerance(r, diffTolerance);
        if (!bad.empty()) {
          std::string list;
          for (const auto& n : bad) list += (list.empty() ? "" : ", ") + ("'" + n + "'");
          std::fprintf(stderr, "vdbtools: grid(s) %s exceed the tolerance %.6g (RMS, or missing "
                               "/ different type / non-finite)\n", list.c_str(), diffTolerance);
          return 3;
        }
      }
      return 0;
    }
    if (*convert) {
      vdbtools::ConvertOptions co;
      co.precision = convHalf ? vdbtools::ConvertOptions::Precision::Half
                     : convFloat ? vdbtools::ConvertOptions::Precision::Float
                                 : vdbtools::ConvertOptions::Precision::Keep;
      if (!convCodec.empty()) co.codec = vdbtools::parseCodec(convCodec);
      co.activeMask = !convNoMask;
      co.grids = convGrids;
      vdbtools::ConvertResult r = vdbtools::convertVdb(convIn, convOut, co);
      if (!convQuiet) std::cerr << "vdbtools: " << vdbtools::formatConvert(convOut, r);
      return 0;
    }
    if (*import) {
      vdbtools::ImportOptions io;
      io.gridName = impGrid;
      io.background = impBackground;
      io.tolerance = impTolerance;
      io.scale = impScale;
      io.offset = impOffset;
      io.half = impHalf;
      io.fog = impFog;
      bool rawGiven = !impDims.empty() || *import->get_option("--type") || *import->get_option("--spacing") ||
                      *import->get_option("--origin") || *import->get_option("--header") ||
                      *import->get_option("--endian");
      if (rawGiven) {
        if (impDims.size() != 3)
          throw std::runtime_error(impIn + ": a raw volume needs --dims NX NY NZ");
        field::RawLayout L;
        for (int k = 0; k < 3; ++k) L.dims[k] = impDims[k];
        L.type = impType;
        L.bigEndian = impEndian == "big";
        if (!impSpacing.empty()) L.spacing = {impSpacing[0], impSpacing[1], impSpacing[2]};
        if (!impOrigin.empty()) L.origin = {impOrigin[0], impOrigin[1], impOrigin[2]};
        L.headerBytes = impHeader;
        io.raw = L;
      } else if (!field::isNrrdPath(impIn)) {
        throw std::runtime_error(impIn + ": not a .nrrd/.nhdr file; describe a raw file with --dims NX NY NZ --type T");
      }
      vdbtools::ImportResult r = vdbtools::importVolume(impIn, impOut, io);
      if (!impQuiet)
        std::fprintf(stderr, "vdbtools: wrote %s: grid '%s', %dx%dx%d %s samples, %llu active voxels, "
                     "values %g..%g, voxel size %g x %g x %g\n", impOut.c_str(), impGrid.c_str(),
                     r.dims[0], r.dims[1], r.dims[2], r.sampleType.c_str(),
                     static_cast<unsigned long long>(r.activeVoxels), r.minValue, r.maxValue,
                     r.voxelSize[0], r.voxelSize[1], r.voxelSize[2]);
      return 0;
    }
    if (*bench) {
      int w = 0, h = 0;
      char x = 0, extra = 0;
      if (std::sscanf(benchRes.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || x != 'x' ||
          w <= 0 || h <= 0 || w > 8192 || h > 8192)
        throw std::runtime_error("--res '" + benchRes + "': expected WxH with 1 <= W, H <= 8192");
      bo.width = w;
      bo.height = h;
      auto parseList = [](const std::string& opt, const std::string& s) {
        std::vector<double> v;
        std::stringstream ss(s);
        std::string tok;
        while (std::getline(ss, tok, ',')) {
          size_t used = 0;
          double d = 0;
          try {
            d = std::stod(tok, &used);
          } catch (const std::exception&) {
            used = 0;
          }
          if (used != tok.size() || !(d > 0))
            throw std::runtime_error(opt + " '" + s + "': expected positive numbers separated by commas");
          v.push_back(d);
        }
        if (v.empty()) throw std::runtime_error(opt + ": give at least one value");
        return v;
      };
      if (!benchResList.empty()) {
        bo.resolutions.clear();
        for (double d : parseList("--resolutions", benchResList)) {
          if (d != std::floor(d) || d > 4096)
            throw std::runtime_error("--resolutions: expected integers up to 4096");
          bo.resolutions.push_back(int(d));
        }
      }
      if (!benchStepList.empty()) bo.directSteps = parseList("--steps", benchStepList);
      bo.scenePath = benchScene;
      bo.outDir = benchOut;
      bo.sets = benchSets;
      bo.log = [](const std::string& s) { std::fprintf(stderr, "bench: %s\n", s.c_str()); };
      vdbtools::BenchResult r = vdbtools::runBench(bo);
      std::fprintf(stderr, "bench: wrote %s/report.csv and %s/report.md\n", benchOut.c_str(),
                   benchOut.c_str());
      if (r.plotted)
        std::fprintf(stderr, "bench: wrote %s/error-vs-time.png\n", benchOut.c_str());
      else
        std::fprintf(stderr, "vdbtools: warning: %s\n", r.plotMessage.c_str());
      return 0;
    }
    std::cerr << "vdbtools: error: '" << app.get_subcommands().front()->get_name()
              << "' is not implemented in fieldvol " FIELDVOL_VERSION "\n";
    return 2;
  } catch (const field::SceneError& e) {
    // Scene diagnostics carry their own "error: " (after file:line:column when located).
    std::string msg = e.what();
    if (msg.rfind("error: ", 0) == 0) msg.erase(0, 7);
    else if (size_t at = msg.find(": error: "); at != std::string::npos && at < msg.find('\n'))
      msg.erase(at, 7);
    std::cerr << "vdbtools: error: " << msg << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "vdbtools: error: " << e.what() << "\n";
    return 1;
  }
}
