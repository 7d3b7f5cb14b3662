# GDCM (Debian's libgdcm-dev) for the DICOM reader (libfield/src/dicom_series.cpp) and the
# tests' DICOM writer. Optional: without it (or with -DFIELDVOL_DICOM=OFF) fieldvol is
# built without DICOM support and says so when asked to read DICOM. Sets
# FIELDVOL_HAVE_GDCM and the imported target gdcmMSFF (with GDCM's include directory).
option(FIELDVOL_DICOM "Read DICOM through GDCM when it is installed" ON)
set(FIELDVOL_HAVE_GDCM OFF)
if(FIELDVOL_DICOM)
  find_package(GDCM CONFIG QUIET)
  if(GDCM_FOUND AND TARGET gdcmMSFF)
    set(FIELDVOL_HAVE_GDCM ON)
    set_property(TARGET gdcmMSFF APPEND PROPERTY INTERFACE_INCLUDE_DIRECTORIES ${GDCM_INCLUDE_DIRS})
  endif()
endif()
if(FIELDVOL_HAVE_GDCM)
  message(STATUS "fieldvol: DICOM support through GDCM ${GDCM_VERSION}")
else()
  message(STATUS "fieldvol: no GDCM (libgdcm-dev): built without DICOM support")
endif()
