# libvoxel: scene -> sparse OpenVDB grids.
#
# OpenVDB::openvdb comes from cmake/openvdb.cmake (top level).
find_package(TBB CONFIG REQUIRED)

add_library(voxel STATIC
  src/voxelizer.cpp
  src/density_mapping.cpp
  src/vdb_write.cpp
)
target_include_directories(voxel PUBLIC include)
target_link_libraries(voxel PUBLIC field PRIVATE OpenVDB::openvdb TBB::tbb)

add_executable(voxelize main.cpp)
target_link_libraries(voxelize PRIVATE voxel cliutil field field_vdb CLI11::CLI11)
