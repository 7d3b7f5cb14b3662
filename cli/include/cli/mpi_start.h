// How a tool starts under mpirun (shared by voxelize and render): the MPI session when
// the launcher started the process (cli/mpi_launch.h; none otherwise, so a run without
// mpirun is what it always was), and the --mpi-info flag that says whether the tool was
// built with MPI. No MPI headers.
#pragma once
#include "cli/mpi_session.h"

#include <CLI/CLI.hpp>

#include <memory>
#include <string>

namespace cli {

// The session when launched by mpirun, else null. When MPI cannot start (built
// without it), prints "TOOL: error: started by mpirun, but ..." once (rank 0) and
// sets `status` to 1 (else 0): the caller returns it.
std::unique_ptr<MpiSession> startMpi(const std::string& tool, int* argc, char*** argv,
                                     int& status);

// --mpi-info: prints "TOOL: built with MPI support: WHAT" or "... without ..." and exits.
void addMpiInfoFlag(CLI::App& app, const std::string& tool, const std::string& what);

}  // namespace cli
