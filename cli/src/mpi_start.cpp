// A tool's start under mpirun (mpi_start.h).
#include "cli/mpi_start.h"

#include "cli/cli_args.h"
#include "cli/mpi_launch.h"

#include <cstdio>

namespace cli {

std::unique_ptr<MpiSession> startMpi(const std::string& tool, int* argc, char*** argv,
                                     int& status) {
  status = 0;
  if (!launchedByMpirun()) return nullptr;
  try {
    return std::make_unique<MpiSession>(argc, argv);
  } catch (const std::exception& e) {
    status = launchedRank() == 0 ? printError(tool, std::string("started by mpirun, but ") + e.what()) : 1;
    return nullptr;
  }
}

void addMpiInfoFlag(CLI::App& app, const std::string& tool, const std::string& what) {
  app.add_flag_callback(
      "--mpi-info",
      [tool, what] {
        if (builtWithMpi())
          std::printf("%s: built with MPI support: %s\n", tool.c_str(), what.c_str());
        else
          std::printf("%s: built without MPI support (no libopenmpi-dev at build time)\n",
                      tool.c_str());
        throw CLI::Success();
      },
      "say whether this " + tool + " was built with MPI support (mpirun), and exit");
}

}  // namespace cli
