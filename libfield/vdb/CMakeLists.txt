# field_vdb: OpenVDB grids and images (through the renderer's image reader) as libfield datasets. Kept out of libfield so that the core
# (and its tests) never include OpenVDB headers.
find_package(TBB REQUIRED)
add_library(field_vdb STATIC src/vdb_dataset.cpp src/file_formats.cpp)
target_include_directories(field_vdb PUBLIC include)
# renderlib: readVdbFile (the structural file check before OpenVDB reads) and readImage.
target_link_libraries(field_vdb PUBLIC field PRIVATE renderlib OpenVDB::openvdb TBB::tbb)
