# libvoxel: scene -> sparse OpenVDB grids.
#
# OpenVDB::openvdb comes from cmake/openvdb.cmake (top level).
find_package(TBB CONFIG REQUIRED)

add_library(voxel STATIC
  src/voxelizer.cpp
  src/field_plan.cpp
  src/bounds.cpp
  src/density_topology.cpp
  src/density_values.cpp
  src/stored_field.cpp
  src/attributes.cpp
  src/attribute_apron.cpp
  src/grid_assembly.cpp
  src/file_metadata.cpp
  src/reporting.cpp
  src/reconstruction_error.cpp
  src/tolerance.cpp
  src/voxelize_request.cpp
  src/voxelize_grids.cpp
  src/part_plan.cpp
  src/part_key.cpp
  src/voxelize_parts.cpp
)
target_include_directories(voxel PUBLIC include)
# fileio: the grid contract and the atomic .vdb writer.
target_link_libraries(voxel PUBLIC field PRIVATE fileio OpenVDB::openvdb TBB::tbb)

# voxel_mpi: `mpirun voxelize` (voxel/voxelize_distributed.h) over cli_mpi's bytes: no
# MPI or OpenVDB headers; only the CLI links it (not the Python module).
add_library(voxel_mpi STATIC src/voxelize_distributed.cpp)
target_link_libraries(voxel_mpi PUBLIC voxel cli_mpi)

add_executable(voxelize main.cpp)
target_link_libraries(voxelize PRIVATE voxel voxel_mpi cliutil field field_vdb fileio CLI11::CLI11)
