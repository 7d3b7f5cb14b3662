// vdbtools info F.vdb [--json]: every grid of a .vdb file (libvdbtools' info.h).
#include "command.h"

#include "vdbtools/info.h"

#include <iostream>
#include <memory>

namespace vdbtools::cmd {

Command addInfo(CLI::App& app) {
  struct Args {
    std::string file;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  auto* info = app.add_subcommand(
      "info", "Every grid of a .vdb: type, class, voxel size (non-cubic noted), active voxels "
              "and tiles, value range, memory, metadata");
  info->add_option("file", a->file, "The .vdb file")->required();
  info->add_flag("--json", a->json, "Machine-readable output");
  return {info, [a] {
            std::cout << vdbtools::describeVdb(a->file, a->json);
            return 0;
          }};
}

}  // namespace vdbtools::cmd
