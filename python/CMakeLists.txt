# The Python module `fieldvol` (pybind11): a package directory build/python/fieldvol/
# holding __init__.py (copied from python/fieldvol/) and the extension _fieldvol, so
# PYTHONPATH=build/python makes `import fieldvol` work from the build tree;
# `cmake --install` puts the package under Python's platlib in the prefix. Built only
# when cmake/python.cmake found what it needs (FIELDVOL_HAVE_PYTHON); its tests
# (python/tests/, pytest through Debian's /usr/bin/python3) are registered either way
# and skip with a notice when the module was not built or pytest/numpy are missing.
set(FIELDVOL_PY_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/fieldvol)

if(FIELDVOL_HAVE_PYTHON)
  pybind11_add_module(_fieldvol MODULE NO_EXTRAS  # no LTO: the link stays short on 2 cores
    src/module.cpp
    src/args.cpp
    src/errors.cpp
    src/interrupt.cpp
    src/numpy_points.cpp
    src/scene.cpp
    src/evaluation.cpp
    src/voxelize.cpp
    src/render.cpp
    src/images.cpp
  )
  target_link_libraries(_fieldvol PRIVATE voxel renderlib cliutil field field_vdb fileio TBB::tbb)
  # Export PyInit__fieldvol only: libopenvdb.so, loaded with the module, would otherwise
  # bind its template and inline functions to the module's copies of them (OpenVDB's
  # classes are declared with default visibility, and a dlopen'd module comes first in
  # its dependencies' lookup scope), and openvdb::initialize() crashed when it did.
  target_link_options(_fieldvol PRIVATE -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/src/exports.map)
  set_property(TARGET _fieldvol APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/exports.map)
  if(FIELDVOL_HAVE_PYOPENVDB)
    # The one translation unit with Boost.Python: grids into pyopenvdb objects.
    target_sources(_fieldvol PRIVATE src/pyopenvdb_bridge.cpp)
    target_compile_definitions(_fieldvol PRIVATE FIELDVOL_HAVE_PYOPENVDB=1)
    target_link_libraries(_fieldvol PRIVATE Boost::python${Python3_VERSION_MAJOR}${Python3_VERSION_MINOR}
                          OpenVDB::openvdb)
  endif()
  set_target_properties(_fieldvol PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${FIELDVOL_PY_PACKAGE_DIR})
  add_custom_command(TARGET _fieldvol POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/fieldvol/__init__.py
            ${FIELDVOL_PY_PACKAGE_DIR}/__init__.py)
  # cmake --install: the package in Python's platlib under the prefix (Debian's scheme
  # reads {prefix}/local/lib/python3.X/dist-packages for the prefix /usr: dropping the
  # "local/" gives /usr/local/lib/python3.X/dist-packages for the default prefix, where
  # Debian's python3 looks).
  execute_process(COMMAND ${Python3_EXECUTABLE} -c
    "import os, sysconfig; p = os.path.relpath(sysconfig.get_path('platlib', vars={'base': '/B', 'platbase': '/B'}), '/B'); print(p[6:] if p.startswith('local/') else p)"
    OUTPUT_VARIABLE FIELDVOL_PY_INSTALL_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
  install(TARGETS _fieldvol LIBRARY DESTINATION ${FIELDVOL_PY_INSTALL_DIR}/fieldvol)
  install(FILES fieldvol/__init__.py DESTINATION ${FIELDVOL_PY_INSTALL_DIR}/fieldvol)
endif()

if(FIELDVOL_BUILD_TESTS)
  # One CTest test for the pytest suite (about 10 s); 77 = skipped (run_tests.sh says why).
  add_test(NAME python.module
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_tests.sh ${CMAKE_BINARY_DIR}
            ${PROJECT_SOURCE_DIR} "${FIELDVOL_PYTHON_SKIP_REASON}" "${Python3_EXECUTABLE}")
  set_tests_properties(python.module PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS python)
endif()
