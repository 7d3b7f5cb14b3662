# cliutil: the command-line helpers every tool shares (option values, error output,
# frame sequences and their runner).
find_package(TBB REQUIRED)
add_library(cliutil STATIC src/cli_args.cpp src/frames.cpp src/frame_runner.cpp)
target_include_directories(cliutil PUBLIC include)
target_link_libraries(cliutil PUBLIC field PRIVATE TBB::tbb)
