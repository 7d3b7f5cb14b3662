# librender: camera, integrator, field sources, image output. OpenVDB only in
# grid_source.cpp and tree_dda.cpp (the hierarchical DDA over a grid's topology).
find_package(TBB REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(PNG REQUIRED)
add_library(renderlib STATIC
  src/camera.cpp
  src/image.cpp
  src/page_buffer.cpp
  src/live_source.cpp
  src/occupancy.cpp
  src/integrator.cpp
  src/grid_source.cpp
  src/tree_dda.cpp
  src/npr.cpp
  src/vdb_file_check.cpp
  src/scene_setup.cpp
  src/render_policy.cpp
)
target_include_directories(renderlib PUBLIC include)
target_link_libraries(renderlib PUBLIC field TBB::tbb PRIVATE OpenEXR::OpenEXR PNG::PNG OpenVDB::openvdb)

add_executable(render main.cpp)
target_link_libraries(render PRIVATE renderlib cliutil field field_vdb CLI11::CLI11)
