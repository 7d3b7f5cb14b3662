# The Python module (python/): FIELDVOL_HAVE_PYTHON when it can be built. It needs
# Debian's interpreter and headers (python3-dev) and pybind11 (pybind11-dev); without
# them, or in a sanitizer build (an ASan-instrumented extension cannot be loaded into an
# uninstrumented python without LD_PRELOAD of libasan), the build goes on without it and
# its tests skip with a notice. The interpreter is /usr/bin/python3 unless
# -DPython3_EXECUTABLE says otherwise: Debian's python3-numpy and python3-openvdb work
# with it only, not with another python3 first on PATH (pyenv's).
# Also FIELDVOL_HAVE_PYOPENVDB: Boost.Python and pyopenvdb.h (libboost-python-dev,
# libopenvdb-dev), for handing grids to pyopenvdb (python3-openvdb) in memory.
option(FIELDVOL_PYTHON "Build the Python module (python/) when pybind11 and python3-dev are found" ON)
set(FIELDVOL_HAVE_PYTHON OFF)
set(FIELDVOL_HAVE_PYOPENVDB OFF)
set(FIELDVOL_PYTHON_SKIP_REASON "")
if(NOT FIELDVOL_PYTHON)
  set(FIELDVOL_PYTHON_SKIP_REASON "the build was configured with -DFIELDVOL_PYTHON=OFF")
elseif(FIELDVOL_SANITIZE)
  set(FIELDVOL_PYTHON_SKIP_REASON "not built in a sanitizer build (FIELDVOL_SANITIZE=ON)")
else()
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  if(Python3_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
  if(NOT Python3_FOUND)
    set(FIELDVOL_PYTHON_SKIP_REASON "no Python 3 interpreter with headers (apt-get install python3-dev)")
  elseif(NOT pybind11_FOUND)
    set(FIELDVOL_PYTHON_SKIP_REASON "pybind11 not found (apt-get install pybind11-dev)")
  else()
    set(FIELDVOL_HAVE_PYTHON ON)
    # The libraries go into a shared extension module: position-independent code for all
    # of them, so the CLIs and the module run the same object code.
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
    find_package(Boost 1.74 QUIET COMPONENTS python${Python3_VERSION_MAJOR}${Python3_VERSION_MINOR})
    find_path(FIELDVOL_PYOPENVDB_INCLUDE openvdb/python/pyopenvdb.h)
    if(Boost_FOUND AND FIELDVOL_PYOPENVDB_INCLUDE)
      set(FIELDVOL_HAVE_PYOPENVDB ON)
    endif()
  endif()
endif()
if(FIELDVOL_HAVE_PYTHON)
  message(STATUS "fieldvol: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION}); "
                 "grids to pyopenvdb in memory: ${FIELDVOL_HAVE_PYOPENVDB}")
else()
  message(STATUS "fieldvol: no Python module: ${FIELDVOL_PYTHON_SKIP_REASON}")
endif()
