// vdbtools convert IN.vdb -o OUT.vdb (or IN OUT): precision, compression and grid
// selection of a grid file, or its grids as NanoVDB (OUT.nvdb) (libvdbtools' convert.h).
#include "command.h"

#include "vdbtools/convert.h"

#include <iostream>
#include <memory>
#include <vector>

namespace vdbtools::cmd {

Command addConvert(CLI::App& app) {
  struct Args {
    std::string in, out, codec;
    std::vector<std::string> grids;
    bool half = false, toFloat = false, noMask = false, quiet = false;
  };
  auto a = std::make_shared<Args>();
  auto* convert = app.add_subcommand(
      "convert", "Rewrite a .vdb file: float grids stored as half (16-bit) or full float, "
                 "another compression, only some grids. Transforms, grid classes, grid and "
                 "file metadata are kept. The input is checked first; the output is written "
                 "to a temporary file and renamed (never left half-written; IN and OUT may be "
                 "the same file). An output named .nvdb gets the grids as NanoVDB: names, "
                 "types, classes, transforms and values, as 32-bit floats, uncompressed; the "
                 "file's and the grids' metadata are lost (NanoVDB has no place for them)");
  convert->add_option("in", a->in, "Input .vdb file")->required();
  addOutput(convert, a->out, "Output .vdb file (or .nvdb: NanoVDB)");
  auto* halfFlag = convert->add_flag(
      "--half", a->half, "Store float grids (float, double, vec3s, ...) as half floats: about "
                         "half the size, 11 significant bits (relative error <= 2^-11)");
  auto* floatFlag = convert->add_flag("--float", a->toFloat,
                                      "Store float grids at full precision (undoes --half; "
                                      "values already rounded to half stay rounded)");
  halfFlag->excludes(floatFlag);
  convert->add_option("--compression", a->codec,
                      "none, zip or blosc (default: OpenVDB's, i.e. blosc when the library has "
                      "it, else zip); the active-mask encoding of inactive voxels is kept "
                      "unless --no-active-mask")
      ->check(CLI::IsMember({"none", "zip", "blosc"}));
  convert->add_flag("--no-active-mask", a->noMask,
                    "Write inactive voxel values in full instead of OpenVDB's active-mask "
                    "encoding (both are lossless)");
  convert->add_option("--grid", a->grids,
                      "Keep only the grid(s) with this name (repeatable, or several names "
                      "after one --grid, or comma-separated); default: all")
      ->delimiter(',');
  convert->add_flag("-q,--quiet", a->quiet, "Print nothing on success");
  convert->footer("Without --half or --float each grid keeps the precision it was stored "
                  "with. Exit status: 0 success, 1 error (the output is left untouched).");
  return {convert, [a] {
            vdbtools::ConvertOptions co;
            co.precision = a->half      ? vdbtools::ConvertOptions::Precision::Half
                           : a->toFloat ? vdbtools::ConvertOptions::Precision::Float
                                        : vdbtools::ConvertOptions::Precision::Keep;
            if (!a->codec.empty()) co.codec = vdbtools::parseCodec(a->codec);
            co.activeMask = !a->noMask;
            co.grids = a->grids;
            vdbtools::ConvertResult r = vdbtools::convertVdb(a->in, a->out, co);
            if (!a->quiet) std::cerr << "vdbtools: " << vdbtools::formatConvert(a->out, r);
            return 0;
          }};
}

}  // namespace vdbtools::cmd
