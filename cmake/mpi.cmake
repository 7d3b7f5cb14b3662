# MPI (Debian's OpenMPI: openmpi-bin, libopenmpi-dev) for `mpirun -np N voxelize|render`
# (cli/src/mpi_session.cpp, the one translation unit that includes <mpi.h>). Optional:
# without it (or with -DFIELDVOL_MPI=OFF) the tools are built without MPI support
# (cli/src/mpi_session_none.cpp): they run as before, say so in --version-like messages
# (`voxelize --mpi-info`), and refuse to run under mpirun with "built without MPI
# support". Sets FIELDVOL_HAVE_MPI and FIELDVOL_MPIEXEC (the launcher, for the tests).
option(FIELDVOL_MPI "Run voxelize and render on MPI ranks when MPI is installed" ON)
set(FIELDVOL_HAVE_MPI OFF)
if(FIELDVOL_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
  if(MPI_CXX_FOUND)
    set(FIELDVOL_HAVE_MPI ON)
    set(FIELDVOL_MPIEXEC "${MPIEXEC_EXECUTABLE}")
  endif()
endif()
if(FIELDVOL_HAVE_MPI)
  message(STATUS "fieldvol: MPI support (${MPI_CXX_LIBRARIES}; tests run ${FIELDVOL_MPIEXEC})")
else()
  message(STATUS "fieldvol: no MPI (libopenmpi-dev): built without MPI support")
endif()
