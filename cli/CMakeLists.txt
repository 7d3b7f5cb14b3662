# cliutil: the command-line helpers every tool shares (option values, error output,
# frame sequences and their runner, whether mpirun started the process, the line for a
# slow step).
find_package(TBB REQUIRED)
find_package(Threads REQUIRED)
add_library(cliutil STATIC src/cli_args.cpp src/frames.cpp src/frame_runner.cpp src/mpi_launch.cpp
            src/slow_step_notice.cpp)
target_include_directories(cliutil PUBLIC include)
target_link_libraries(cliutil PUBLIC field Threads::Threads PRIVATE TBB::tbb)

# cli_mpi: the MPI job of `mpirun voxelize|render` (cli/mpi_session.h) and how a tool
# starts under mpirun (cli/mpi_start.h) and runs a sequence's frames on the ranks
# (cli/mpi_frames.h); without MPI the session is the stub whose
# constructor says "built without MPI support".
if(FIELDVOL_HAVE_MPI)
  add_library(cli_mpi STATIC src/mpi_session.cpp)
  target_link_libraries(cli_mpi PRIVATE MPI::MPI_CXX)
else()
  add_library(cli_mpi STATIC src/mpi_session_none.cpp)
endif()
target_sources(cli_mpi PRIVATE src/mpi_start.cpp src/mpi_frames.cpp)
target_include_directories(cli_mpi PUBLIC include)
find_package(Threads REQUIRED)
target_link_libraries(cli_mpi PUBLIC Threads::Threads CLI11::CLI11 PRIVATE cliutil)
