add_executable(render main.cpp)
target_link_libraries(render PRIVATE field CLI11::CLI11)
