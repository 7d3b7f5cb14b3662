# NanoVDB (Debian's libnanovdb-dev: OpenVDB 10's header-only NanoVDB) for .nvdb output
# (fileio/src/nanovdb_write.cpp, the one translation unit that includes its headers).
# Optional: without the headers (or with -DFIELDVOL_NANOVDB=OFF) fieldvol is built
# without NanoVDB support and refuses .nvdb outputs with "built without NanoVDB support".
# Sets FIELDVOL_HAVE_NANOVDB and FIELDVOL_NANOVDB_INCLUDES (the include directory, empty
# when it is the compiler's own, e.g. /usr/include: -I there breaks #include_next), and
# defines fieldvol_nanovdb_source(SRC) for the few sources that include NanoVDB.
option(FIELDVOL_NANOVDB "Write .nvdb files through NanoVDB when its headers are installed" ON)
set(FIELDVOL_HAVE_NANOVDB OFF)
if(FIELDVOL_NANOVDB)
  find_path(FIELDVOL_NANOVDB_INCLUDE nanovdb/util/OpenToNanoVDB.h)
  if(FIELDVOL_NANOVDB_INCLUDE AND EXISTS "${FIELDVOL_NANOVDB_INCLUDE}/nanovdb/util/IO.h")
    set(FIELDVOL_HAVE_NANOVDB ON)
    set(FIELDVOL_NANOVDB_INCLUDES ${FIELDVOL_NANOVDB_INCLUDE})
    if(FIELDVOL_NANOVDB_INCLUDE IN_LIST CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES)
      set(FIELDVOL_NANOVDB_INCLUDES "")
    endif()
  endif()
endif()
if(FIELDVOL_HAVE_NANOVDB)
  message(STATUS "fieldvol: NanoVDB support (${FIELDVOL_NANOVDB_INCLUDE}/nanovdb)")
else()
  message(STATUS "fieldvol: no NanoVDB headers (libnanovdb-dev): built without NanoVDB support")
endif()

# fieldvol_nanovdb_source(SRC): SRC (of the calling directory) is compiled with
# FIELDVOL_HAVE_NANOVDB=1 and NanoVDB's include directory, or FIELDVOL_HAVE_NANOVDB=0.
function(fieldvol_nanovdb_source src)
  if(FIELDVOL_HAVE_NANOVDB)
    set_property(SOURCE ${src} APPEND PROPERTY COMPILE_DEFINITIONS FIELDVOL_HAVE_NANOVDB=1)
    if(FIELDVOL_NANOVDB_INCLUDES)
      set_property(SOURCE ${src} APPEND PROPERTY INCLUDE_DIRECTORIES ${FIELDVOL_NANOVDB_INCLUDES})
    endif()
  else()
    set_property(SOURCE ${src} APPEND PROPERTY COMPILE_DEFINITIONS FIELDVOL_HAVE_NANOVDB=0)
  endif()
endfunction()
