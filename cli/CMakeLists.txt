# cliutil: the command-line helpers every tool shares (option values, error output).
add_library(cliutil STATIC src/cli_args.cpp)
target_include_directories(cliutil PUBLIC include)
target_link_libraries(cliutil PUBLIC field)
