# field_vdb: OpenVDB grids and images (decoded by fileio's image codecs) as libfield
# datasets. Kept out of libfield so that the core (and its tests) never include OpenVDB
# headers.
find_package(TBB REQUIRED)
add_library(field_vdb STATIC src/vdb_dataset.cpp src/file_formats.cpp)
target_include_directories(field_vdb PUBLIC include)
# fileio: readVdbFile (the structural file check before OpenVDB reads), readImage and
# the grid contract's names.
target_link_libraries(field_vdb PUBLIC field PRIVATE fileio OpenVDB::openvdb TBB::tbb)
