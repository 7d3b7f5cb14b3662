// vdbtools: inspect, compare, import and benchmark (issue 7). A thin CLI; the
// subcommands land with their issues.
#include <CLI/CLI.hpp>

#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{
      "vdbtools: inspect, compare, import and benchmark volumes.\n\n"
      "STATUS: the subcommands below are not implemented yet in this version; each\n"
      "exits with status 2. Use vdb_print (libopenvdb-tools) to inspect files meanwhile."};
  app.require_subcommand(1);
  auto* info = app.add_subcommand("info", "List grids: type, class, transform, voxels, range, metadata");
  auto* diff = app.add_subcommand("diff", "Error statistics between the grids of two .vdb files");
  auto* compare = app.add_subcommand("compare", "RMSE/PSNR/max error between two images");
  auto* bench = app.add_subcommand("bench", "Speed-against-error report for a scene");
  std::vector<std::string> files;
  for (auto* s : {info, diff, compare, bench}) s->add_option("files", files, "Input files");
  CLI11_PARSE(app, argc, argv);
  std::cerr << "vdbtools: error: '" << app.get_subcommands().front()->get_name()
            << "' is not implemented in fieldvol " FIELDVOL_VERSION "\n";
  return 2;
}
