# OpenVDB: Debian's FindOpenVDB.cmake insists on boost_iostreams' CMake config (from
# libboost-iostreams-dev), which is not needed to build against the shared library
# (libopenvdb.so links boost_iostreams itself; the headers only need header-only Boost).
# So we define the OpenVDB::openvdb target ourselves unless something already did.
if(NOT TARGET OpenVDB::openvdb)
  find_path(FIELDVOL_OPENVDB_INCLUDE openvdb/openvdb.h REQUIRED)
  find_library(FIELDVOL_OPENVDB_LIB openvdb REQUIRED)
  find_package(TBB CONFIG REQUIRED)
  find_package(Threads REQUIRED)
  add_library(OpenVDB::openvdb UNKNOWN IMPORTED GLOBAL)
  set_target_properties(OpenVDB::openvdb PROPERTIES
    IMPORTED_LOCATION "${FIELDVOL_OPENVDB_LIB}"
    INTERFACE_INCLUDE_DIRECTORIES "${FIELDVOL_OPENVDB_INCLUDE}")
  if(EXISTS /usr/include/Imath)
    set_property(TARGET OpenVDB::openvdb APPEND PROPERTY
      INTERFACE_INCLUDE_DIRECTORIES /usr/include/Imath)
  endif()
  find_library(FIELDVOL_IMATH_LIB NAMES Imath-3_1 Imath)
  set(_fieldvol_vdb_deps TBB::tbb Threads::Threads)
  if(FIELDVOL_IMATH_LIB)
    list(APPEND _fieldvol_vdb_deps ${FIELDVOL_IMATH_LIB})
  endif()
  set_property(TARGET OpenVDB::openvdb APPEND PROPERTY
    INTERFACE_LINK_LIBRARIES ${_fieldvol_vdb_deps})
endif()
