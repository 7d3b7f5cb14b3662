# libFuzzer targets (FIELDVOL_FUZZ=ON, clang, normally with FIELDVOL_SANITIZE=ON):
#   fuzz_scene  the scene front end, compilation, evaluators and a tiny live render
#   fuzz_vdb    .vdb input as `render ANY.vdb` and `vdbtools info` read it
# Every library is compiled with -fsanitize=fuzzer-no-link (top-level CMakeLists.txt);
# the targets link libFuzzer's main. CTest runs each for FIELDVOL_FUZZ_SECONDS over
# seeds made at test time (fuzz/run-fuzzer.sh); fuzz/README.md has the long runs.
set(FIELDVOL_FUZZ_SECONDS 60 CACHE STRING "Seconds each fuzz target runs under CTest")

add_executable(fuzz_scene fuzz_scene.cpp)
target_link_libraries(fuzz_scene PRIVATE renderlib field field_vdb)
target_compile_definitions(fuzz_scene PRIVATE FIELDVOL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_options(fuzz_scene PRIVATE -fsanitize=fuzzer)

add_executable(fuzz_vdb fuzz_vdb.cpp)
target_link_libraries(fuzz_vdb PRIVATE renderlib vdbtoolslib fileio)
target_link_options(fuzz_vdb PRIVATE -fsanitize=fuzzer)

if(FIELDVOL_BUILD_TESTS)
  foreach(target scene vdb)
    add_test(NAME fuzz.${target}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run-fuzzer.sh ${target}
              ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${PROJECT_SOURCE_DIR}
              ${CMAKE_CURRENT_BINARY_DIR}/${target} ${FIELDVOL_FUZZ_SECONDS})
    math(EXPR fuzz_timeout "${FIELDVOL_FUZZ_SECONDS} + 300")
    set_tests_properties(fuzz.${target} PROPERTIES LABELS fuzz TIMEOUT ${fuzz_timeout})
  endforeach()
endif()
