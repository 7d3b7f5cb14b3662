# fileio: the file-I/O layer at the bottom of the tree. Image codecs (OpenEXR, libpng),
# the structural .vdb check and the trial read in a child process, reading and
# atomically writing .vdb files (OpenVDB), the axes of voxelize's files, the
# checks on grids read from files, grid selectors (NAME#K), and the grid contract between voxelize and the
# renderer. Links no other fieldvol library: libfield's field_vdb, libvoxel, librender
# and vdbtools link down to it.
find_package(TBB REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(PNG REQUIRED)
add_library(fileio STATIC
  src/grid_contract.cpp
  src/grid_select.cpp
  src/image.cpp
  src/output_path.cpp
  src/page_buffer.cpp
  src/scene_axes.cpp
  src/temp_file_guard.cpp
  src/vdb_file_check.cpp
  src/vdb_read.cpp
  src/vdb_trial_read.cpp
  src/vdb_checks.cpp
  src/vdb_write.cpp
)
target_include_directories(fileio PUBLIC include)
# OpenVDB is PUBLIC: vdb_read.h, vdb_write.h and vdb_checks.h expose its types (the
# translation units that include them already use OpenVDB).
target_link_libraries(fileio PUBLIC OpenVDB::openvdb PRIVATE TBB::tbb OpenEXR::OpenEXR PNG::PNG)
