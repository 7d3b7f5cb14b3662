add_executable(vdbtools main.cpp)
target_link_libraries(vdbtools PRIVATE field CLI11::CLI11)
