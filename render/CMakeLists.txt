# librender: camera, integrator, field sources. Images and .vdb files through fileio.
# OpenVDB only in the grid_*.cpp files and tree_dda.cpp (the hierarchical DDA over a
# grid's topology).
find_package(TBB REQUIRED)
add_library(renderlib STATIC
  src/camera.cpp
  src/live_source.cpp
  src/occupancy.cpp
  src/integrator.cpp
  src/lighting.cpp
  src/shading_refinement.cpp
  src/ray_tree.cpp
  src/modes.cpp
  src/render_image.cpp
  src/grid_source.cpp
  src/grid_metadata.cpp
  src/grid_sampler.cpp
  src/tree_dda.cpp
  src/npr.cpp
  src/scene_setup.cpp
  src/render_policy.cpp
  src/render_request.cpp
  src/tile_bytes.cpp
)
target_include_directories(renderlib PUBLIC include)
# fileio is PUBLIC: the integrator's output is a fileio::Image.
target_link_libraries(renderlib PUBLIC field fileio TBB::tbb PRIVATE OpenVDB::openvdb)

add_executable(render main.cpp)
# cli_mpi: `mpirun render` (render/mpi_pixel_deal.h); librender itself has no MPI.
target_link_libraries(render PRIVATE renderlib cliutil cli_mpi field field_vdb CLI11::CLI11)
