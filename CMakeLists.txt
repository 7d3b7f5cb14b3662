cmake_minimum_required(VERSION 3.20)
project(fieldvol VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FIELDVOL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FIELDVOL_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(FIELDVOL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FIELDVOL_NATIVE_ARCH "Compile for this machine's CPU (-march=native)" OFF)
option(FIELDVOL_FUZZ "Build the libFuzzer targets in fuzz/ (clang only; with FIELDVOL_SANITIZE)" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

add_compile_options(-Wall -Wextra -fno-math-errno)
if(FIELDVOL_NATIVE_ARCH)
  add_compile_options(-march=native)
endif()
if(FIELDVOL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # For code that sizes itself to the sanitizer's frames (field/nesting.h) under any
  # compiler: clang 14 does not define __SANITIZE_ADDRESS__.
  add_compile_definitions(FIELDVOL_ASAN=1)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    add_compile_options(-fsanitize-ignorelist=${PROJECT_SOURCE_DIR}/cmake/sanitizer-ignorelist.txt)
  endif()
endif()
if(FIELDVOL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FIELDVOL_FUZZ needs clang (libFuzzer): cmake -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage instrumentation for libFuzzer in every library the targets reach; the
  # targets themselves link -fsanitize=fuzzer (fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

add_compile_definitions(FIELDVOL_VERSION="${PROJECT_VERSION}")

find_package(CLI11 CONFIG REQUIRED)
include(cmake/openvdb.cmake)  # the OpenVDB::openvdb target
include(cmake/gdcm.cmake)     # FIELDVOL_HAVE_GDCM, the gdcmMSFF target (DICOM)
include(cmake/nanovdb.cmake)  # FIELDVOL_HAVE_NANOVDB, FIELDVOL_NANOVDB_INCLUDE (.nvdb output)
include(cmake/python.cmake)   # FIELDVOL_HAVE_PYTHON (before the libraries: it sets PIC)
include(cmake/mpi.cmake)      # FIELDVOL_HAVE_MPI, FIELDVOL_MPIEXEC (mpirun voxelize|render)

# Bottom up: each library links only those above it in this list.
add_subdirectory(fileio)
add_subdirectory(libfield)
add_subdirectory(libfield/vdb)
add_subdirectory(cli)
add_subdirectory(voxelize)
add_subdirectory(render)
add_subdirectory(vdbtools)

if(FIELDVOL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# The Python module when FIELDVOL_HAVE_PYTHON; its test either way (after enable_testing).
add_subdirectory(python)
if(FIELDVOL_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(FIELDVOL_FUZZ)
  add_subdirectory(fuzz)
endif()
