// Whether this process was started by mpirun (or srun with PMI), read from the launcher's
// environment (OMPI_COMM_WORLD_SIZE, PMIX_RANK, PMI_RANK / PMI_SIZE) before MPI is
// initialised, and its rank there: the tools take their MPI path only then, so running
// them without mpirun is exactly what it was. No MPI headers (mpi_session.h has MPI).
#pragma once

namespace cli {

// True when the launcher's environment names a job of any size (1 included).
bool launchedByMpirun();

// The rank the launcher gave this process (0 when not launched by one): to print a
// command-line error once, from rank 0, before MPI is up.
int launchedRank();

}  // namespace cli
