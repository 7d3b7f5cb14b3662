# libvdbtools: the file tools over fileio: inspection (info), grid comparison (diff),
# conversion (convert), volume import (through libfield's NRRD/raw readers) and image
# comparison. OpenVDB in info.cpp, grid_diff.cpp, convert.cpp and import.cpp. No
# renderer, no voxeliser.
add_library(vdbtoolslib STATIC
  src/info.cpp
  src/image_compare.cpp
  src/grid_diff.cpp
  src/convert.cpp
  src/import.cpp
)
target_include_directories(vdbtoolslib PUBLIC include)
target_link_libraries(vdbtoolslib PUBLIC fileio field PRIVATE OpenVDB::openvdb)

# vdbtools_bench: the speed-against-error benchmark, the one tool that voxelises and
# renders (voxel + render).
add_library(vdbtools_bench STATIC src/bench.cpp)
target_include_directories(vdbtools_bench PUBLIC include)
target_link_libraries(vdbtools_bench PUBLIC vdbtoolslib renderlib PRIVATE voxel field)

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
  cmd/merge.cpp
)
# merge: libvoxel joins the parts of voxelize --brick.
target_link_libraries(vdbtools PRIVATE vdbtools_bench vdbtoolslib voxel cliutil field field_vdb CLI11::CLI11)
