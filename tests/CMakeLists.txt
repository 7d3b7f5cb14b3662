find_package(GTest REQUIRED)
include(GoogleTest)

# The numerical-stability cases live in tests/stability (see its README.md): those
# without OpenVDB (stability/test_*.cpp not ending in _vdb.cpp) join the core tests,
# those that need grids (stability/test_*_vdb.cpp) the OpenVDB tests below.
file(GLOB FIELDVOL_STABILITY_VDB_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/stability/test_*_vdb.cpp)
file(GLOB FIELDVOL_STABILITY_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/stability/test_*.cpp)
if(FIELDVOL_STABILITY_VDB_SOURCES)
  list(REMOVE_ITEM FIELDVOL_STABILITY_SOURCES ${FIELDVOL_STABILITY_VDB_SOURCES})
endif()

# The marker volume written in every volume format (support/marker_volume.h), for the
# readers' tests and, through fieldvol_write_volumes, the CLI checks. Its DICOM writer
# needs GDCM (cmake/gdcm.cmake).
find_package(ZLIB REQUIRED)
add_library(fieldvol_test_volumes STATIC support/marker_volume.cpp)
target_include_directories(fieldvol_test_volumes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fieldvol_test_volumes PRIVATE ZLIB::ZLIB)
if(FIELDVOL_HAVE_GDCM)
  target_compile_definitions(fieldvol_test_volumes PUBLIC FIELDVOL_HAVE_GDCM=1)
  target_link_libraries(fieldvol_test_volumes PRIVATE gdcmMSFF)
endif()
add_executable(fieldvol_write_volumes support/write_volumes.cpp)
target_link_libraries(fieldvol_write_volumes PRIVATE fieldvol_test_volumes)

file(GLOB FIELDVOL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
list(APPEND FIELDVOL_TEST_SOURCES ${FIELDVOL_STABILITY_SOURCES})
add_executable(fieldvol_tests ${FIELDVOL_TEST_SOURCES})
target_link_libraries(fieldvol_tests PRIVATE field fileio renderlib cliutil fieldvol_test_volumes ZLIB::ZLIB GTest::gtest GTest::gtest_main)
# Shared test helpers: tests/support/*.h ("support/NAME.h"); those needing OpenVDB
# (vdb_support.h/.cpp) only in fieldvol_vdb_tests.
target_include_directories(fieldvol_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(fieldvol_tests PRIVATE
  FIELDVOL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FIELDVOL_BINARY_DIR="${PROJECT_BINARY_DIR}")
# Sanitizer builds: leaks in third-party code (GDCM's JPEG-LS codec) are suppressed.
set(FIELDVOL_TEST_ENV "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/cmake/lsan-suppressions.txt")
gtest_discover_tests(fieldvol_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${FIELDVOL_TEST_ENV}")

# Tests of the voxeliser (OpenVDB) live in their own binary so the core tests do not
# pull OpenVDB headers.
# The numerical-stability cases that need grids (tests/stability/test_*_vdb.cpp) join them.
file(GLOB FIELDVOL_VDB_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vdb/test_*.cpp)
list(APPEND FIELDVOL_VDB_TEST_SOURCES ${FIELDVOL_STABILITY_VDB_SOURCES})
if(FIELDVOL_VDB_TEST_SOURCES AND TARGET voxel)
  add_executable(fieldvol_vdb_tests ${FIELDVOL_VDB_TEST_SOURCES} support/vdb_support.cpp)
  target_include_directories(fieldvol_vdb_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(fieldvol_vdb_tests PRIVATE voxel renderlib vdbtoolslib fileio field field_vdb fieldvol_test_volumes OpenVDB::openvdb GTest::gtest GTest::gtest_main)
  target_compile_definitions(fieldvol_vdb_tests PRIVATE
    FIELDVOL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FIELDVOL_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(fieldvol_vdb_tests DISCOVERY_TIMEOUT 120 PROPERTIES ENVIRONMENT "${FIELDVOL_TEST_ENV}")
  # vdb/test_nanovdb.cpp reads .nvdb files back with NanoVDB's reader (cmake/nanovdb.cmake).
  fieldvol_nanovdb_source(vdb/test_nanovdb.cpp)
endif()

# End-to-end checks of the command-line tools (exit codes, messages, no output files).
file(GLOB FIELDVOL_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(script ${FIELDVOL_CLI_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME cli.${name}
    COMMAND bash ${script} ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${PROJECT_SOURCE_DIR})
  # 77: a peer the script needs (blender, vdb_render) is not installed.
  set_tests_properties(cli.${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900
    ENVIRONMENT "${FIELDVOL_TEST_ENV}")
endforeach()
# cli/mpi.sh runs the tools with `mpirun -np 2` (cmake/mpi.cmake's launcher; skips with a
# notice without MPI): `ctest -L mpi`.
set_tests_properties(cli.mpi PROPERTIES LABELS mpi
  ENVIRONMENT "${FIELDVOL_TEST_ENV};FIELDVOL_MPIEXEC=${FIELDVOL_MPIEXEC}")
