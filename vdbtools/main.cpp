// vdbtools: inspect, compare and convert. A thin CLI over libvdbtools that assembles
// the subcommands, one file each in vdbtools/cmd:
//   vdbtools info F.vdb [--json]
//   vdbtools compare A.exr|png B.exr|png [--diff D.png] [--tolerance RMSE]
//   vdbtools diff A.vdb B.vdb [--grid NAME] [--tolerance RMS]
//   vdbtools bench SCENE.cvg --out DIR [--res WxH] [--set k=v]
//   vdbtools import IN.nrrd|IN.raw -o OUT.vdb [--dims NX NY NZ --type T ...]
//   vdbtools convert IN.vdb -o OUT.vdb [--half | --float] [--compression none|zip|blosc]
//                    [--no-active-mask] [--grid NAME ...]
//   vdbtools merge PART.vdb... -o OUT.vdb   (the parts of voxelize --brick i/N)
// (import and convert also take OUT as a second positional argument.)
#include "cli/cli_args.h"
#include "cmd/command.h"
#include "field/file_formats.h"

#include <CLI/CLI.hpp>

#include <iostream>
#include <vector>

int main(int argc, char** argv) {
  field::registerFileFormats();  // volume("x.vdb"), image("x.png") in scenes
  CLI::App app{
      "vdbtools: inspect and compare volumes and images.\n"
      "Subcommands: info, compare, diff, bench, convert, import, merge."};
  app.require_subcommand(1);
  namespace cmd = vdbtools::cmd;
  const std::vector<cmd::Command> commands = {
      cmd::addInfo(app),  cmd::addCompare(app), cmd::addDiff(app),
      cmd::addBench(app), cmd::addConvert(app), cmd::addImport(app),
      cmd::addMerge(app)};

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help
  } catch (const CLI::ParseError& e) {
    std::cerr << "vdbtools: error: " << e.what() << "\nRun with --help for more information.\n";
    return e.get_exit_code();
  }
  try {
    for (const cmd::Command& c : commands)
      if (*c.sub) return c.run();
    std::cerr << "vdbtools: error: '" << app.get_subcommands().front()->get_name()
              << "' is not implemented in fieldvol " FIELDVOL_VERSION "\n";
    return 2;
  } catch (const std::exception& e) {
    return cli::printError("vdbtools", e);
  }
}
