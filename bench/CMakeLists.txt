find_package(benchmark REQUIRED)
add_executable(bench_eval bench_eval.cpp)
target_link_libraries(bench_eval PRIVATE field benchmark::benchmark)
target_compile_definitions(bench_eval PRIVATE FIELDVOL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
