# libvdbtools: inspection (OpenVDB, in info.cpp only) and image comparison.
add_library(vdbtoolslib STATIC
  src/info.cpp
  src/image_compare.cpp
)
target_include_directories(vdbtoolslib PUBLIC include)
target_link_libraries(vdbtoolslib PUBLIC renderlib PRIVATE OpenVDB::openvdb)

add_executable(vdbtools main.cpp)
target_link_libraries(vdbtools PRIVATE vdbtoolslib renderlib CLI11::CLI11)
