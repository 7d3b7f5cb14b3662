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

# The CLI: main.cpp assembles the subcommands, one file each in cmd/.
add_executable(vdbtools
  main.cpp
  cmd/command.cpp
  cmd/info.cpp
  cmd/compare.cpp
  cmd/diff.cpp
  cmd/bench.cpp
  cmd/convert.cpp
  cmd/import.cpp
)
target_link_libraries(vdbtools PRIVATE vdbtoolslib voxel renderlib cliutil field field_vdb CLI11::CLI11)
