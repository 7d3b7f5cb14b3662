find_package(benchmark REQUIRED)
add_executable(bench_eval bench_eval.cpp)
target_link_libraries(bench_eval PRIVATE field benchmark::benchmark)
target_compile_definitions(bench_eval PRIVATE FIELDVOL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(TARGET voxel)
  add_executable(bench_voxelize bench_voxelize.cpp)
  target_link_libraries(bench_voxelize PRIVATE voxel fileio field OpenVDB::openvdb benchmark::benchmark)
  target_compile_definitions(bench_voxelize PRIVATE FIELDVOL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

if(TARGET voxel AND TARGET renderlib)
  # Ray tracing on Figure 4, direct and indirect (the grids made with libvoxel in the
  # set-up); the translation unit includes no OpenVDB header.
  add_executable(bench_raytrace bench_raytrace.cpp)
  target_link_libraries(bench_raytrace PRIVATE renderlib voxel field benchmark::benchmark)
  target_compile_definitions(bench_raytrace PRIVATE FIELDVOL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
