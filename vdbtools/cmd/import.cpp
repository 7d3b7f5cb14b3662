// vdbtools import IN -o OUT.vdb (or IN OUT): a scalar volume (NRRD, MetaImage, VTK
// ImageData, DICOM, raw) as a float grid with the volume's own geometry (libvdbtools'
// import.h).
#include "command.h"

#include "field/volume_file.h"
#include "fileio/grid_contract.h"
#include "vdbtools/import.h"

#include <cctype>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace vdbtools::cmd {

Command addImport(CLI::App& app) {
  struct Args {
    std::string in, out, grid = fileio::kDensityGrid, type = "uint8", endian = "little", array;
    std::vector<int> dims;
    std::vector<double> spacing, origin;
    double background = 0, tolerance = 0, scale = 1, offset = 0;
    size_t header = 0;
    bool half = false, fog = false, quiet = false;
  };
  auto a = std::make_shared<Args>();
  auto* import = app.add_subcommand(
      "import", "Write a scalar volume (" + field::volumeFormatsText() +
                    ", or a headerless raw file described by --dims, --type, ...) as an OpenVDB "
                    "float grid with the volume's own geometry (spacing, directions, origin, in "
                    "the LPS world frame). Samples equal to the background stay inactive, so "
                    "empty space costs nothing");
  import->add_option("in", a->in,
                     "Input volume: .nrrd / .nhdr, .mha / .mhd, .vti, a DICOM directory or .dcm "
                     "file, or a raw file with --dims")
      ->required();
  import->add_option("--array", a->array, ".vti: the PointData array (default: the active scalars, else the first)");
  addOutput(import, a->out, "Output .vdb file");
  import->add_option("--grid", a->grid, "Name of the grid (default: density)");
  import->add_option("--dims", a->dims, "Raw: NX NY NZ (makes the input a raw file)")->expected(3);
  import->add_option("--type", a->type, "Raw: int8, uint8, int16, uint16, int32, uint32, int64, uint64, float, double (default uint8)");
  import->add_option("--endian", a->endian, "Raw: little or big (default little)")
      ->check(CLI::IsMember({"little", "big"}));
  import->add_option("--spacing", a->spacing, "Raw: SX SY SZ sample spacing, non-zero; a negative one flips its axis (default 1 1 1)")->expected(3);
  import->add_option("--origin", a->origin, "Raw: X Y Z of the first sample (default 0 0 0)")->expected(3);
  import->add_option("--header", a->header, "Raw: bytes to skip at the start of the file");
  import->add_option("--background", a->background, "Value of inactive voxels (default 0)");
  import->add_option("--tolerance", a->tolerance, "Samples within this of the background stay inactive (default 0)");
  import->add_option("--scale", a->scale, "Store value * scale + offset (default 1)");
  import->add_option("--offset", a->offset, "See --scale (default 0); e.g. --scale 0.001 --offset 1 maps HU -1000 to 0");
  import->add_flag("--half", a->half, "Store as 16-bit floats");
  import->add_flag("--fog", a->fog, "Mark the grid as a fog volume (for densities)");
  import->add_flag("-q,--quiet", a->quiet, "Print nothing on success");
  import->footer("Formats: " + field::volumeFormatsText() +
                 ", raw (--dims). DICOM values are rescaled (Hounsfield units for CT); slices "
                 "are ordered along the slice normal. The grid's transform maps voxel (i, j, "
                 "k) to the sample's position (rotated and flipped axes included), so the "
                 "file renders and imports (Blender) where the header places it. Exit status: "
                 "0 success, 1 error (no output file is left behind).");
  return {import, [a, import] {
            // (fileio::isNanoVdbPath's test, without its OpenVDB header)
            std::string ext = a->out.size() >= 5 ? a->out.substr(a->out.size() - 5) : "";
            for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
            if (ext == ".nvdb")
              throw std::runtime_error("'" + a->out + "': import writes OpenVDB (.vdb); write a .vdb "
                                       "and convert it with `vdbtools convert IN.vdb OUT.nvdb`");
            vdbtools::ImportOptions io;
            io.gridName = a->grid;
            io.background = a->background;
            io.tolerance = a->tolerance;
            io.scale = a->scale;
            io.offset = a->offset;
            io.half = a->half;
            io.fog = a->fog;
            bool rawGiven = !a->dims.empty() || *import->get_option("--type") ||
                            *import->get_option("--spacing") || *import->get_option("--origin") ||
                            *import->get_option("--header") || *import->get_option("--endian");
            if (rawGiven) {
              if (a->dims.size() != 3)
                throw std::runtime_error(a->in + ": a raw volume needs --dims NX NY NZ");
              field::RawLayout L;
              for (int k = 0; k < 3; ++k) L.dims[k] = a->dims[k];
              L.type = a->type;
              L.bigEndian = a->endian == "big";
              if (!a->spacing.empty()) L.spacing = {a->spacing[0], a->spacing[1], a->spacing[2]};
              if (!a->origin.empty()) L.origin = {a->origin[0], a->origin[1], a->origin[2]};
              L.headerBytes = a->header;
              io.raw = L;
            } else if (!field::isVolumePath(a->in)) {
              throw std::runtime_error(a->in + ": not a volume file this tool knows (" +
                                       field::volumeFormatsText() +
                                       "); describe a raw file with --dims NX NY NZ --type T");
            }
            io.array = a->array;
            vdbtools::ImportResult r = vdbtools::importVolume(a->in, a->out, io);
            if (!a->quiet)
              std::fprintf(stderr,
                           "vdbtools: wrote %s: grid '%s', %dx%dx%d %s samples, %llu active "
                           "voxels, values %g..%g, voxel size %g x %g x %g\n",
                           a->out.c_str(), a->grid.c_str(), r.dims[0], r.dims[1], r.dims[2],
                           r.sampleType.c_str(), static_cast<unsigned long long>(r.activeVoxels),
                           r.minValue, r.maxValue, r.voxelSize[0], r.voxelSize[1], r.voxelSize[2]);
            return 0;
          }};
}

}  // namespace vdbtools::cmd
