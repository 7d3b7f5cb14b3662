// vdbtools merge PARTS... -o OUT.vdb: the parts of `voxelize --brick i/N` joined into the
// file one voxelize run writes (libvoxel's voxel/voxelize_parts.h does the work).
#include "command.h"

#include "voxel/voxelize_parts.h"

#include <iostream>
#include <memory>
#include <vector>

namespace vdbtools::cmd {

Command addMerge(CLI::App& app) {
  struct Args {
    std::vector<std::string> parts;
    std::string out;
    bool quiet = false;
  };
  auto a = std::make_shared<Args>();
  auto* merge = app.add_subcommand(
      "merge", "Join the parts written by `voxelize SCENE --brick i/N -o PART.vdb` (i = 0 .. "
               "N-1, any order) into the file `voxelize SCENE -o OUT.vdb` writes: the same "
               "grids, values and metadata. Parts of different scenes, params, resolutions or "
               "options, a duplicated or a missing part are refused, naming the file. Written "
               "atomically; OUT.nvdb writes NanoVDB");
  merge->add_option("parts", a->parts, "The part files (.vdb)")->required();
  merge->add_option("-o,--output", a->out, "Output .vdb file (or .nvdb)")->required();
  merge->add_flag("-q,--quiet", a->quiet, "Print nothing on success");
  return {merge, [a] {
            const voxel::MergeStats s = voxel::mergePartFiles(a->parts, a->out);
            if (!a->quiet) std::cerr << "vdbtools: wrote " << a->out << "\n" << voxel::formatMergeSummary(s);
            return 0;
          }};
}

}  // namespace vdbtools::cmd
