# libvdbtools: inspection, grid comparison and conversion (OpenVDB, in info.cpp,
# grid_diff.cpp and convert.cpp),
# image comparison, and the speed-against-error benchmark (voxel + render).
add_library(vdbtoolslib STATIC
  src/info.cpp
  src/image_compare.cpp
  src/grid_diff.cpp
  src/bench.cpp
  src/convert.cpp
  src/import.cpp
)
target_include_directories(vdbtoolslib PUBLIC include)
target_link_libraries(vdbtoolslib PUBLIC renderlib PRIVATE voxel field OpenVDB::openvdb)

add_executable(vdbtools main.cpp)
target_link_libraries(vdbtools PRIVATE vdbtoolslib voxel renderlib field field_vdb CLI11::CLI11)
