# libfield: the model. Scene language, expression DAG and tapes, evaluators, spatial
# objects and CVG. No OpenVDB headers here.
add_library(field STATIC
  src/ops.cpp
  src/dag.cpp
  src/diagnostics.cpp
  src/nesting.cpp
  src/spatial_object.cpp
  src/cvg.cpp
  src/transform.cpp
  src/program.cpp
  src/tape.cpp
  src/batch_eval.cpp
  src/interval.cpp
  src/interval_eval.cpp
  src/region_programs.cpp
  src/gradient_eval.cpp
  src/lang/ast.cpp
  src/lang/lexer.cpp
  src/lang/parser.cpp
  src/lang/elaborate.cpp
  src/lang/expressions.cpp
  src/lang/builtins.cpp
  src/lang/builtins_math.cpp
  src/lang/builtins_procedural.cpp
  src/lang/builtins_spatial.cpp
  src/lang/builtins_discrete.cpp
  src/lang/scene_blocks.cpp
  src/dense_volume.cpp
  src/volume_bytes.cpp
  src/volume_file.cpp
  src/metaimage.cpp
  src/xml_tokens.cpp
  src/vtk_image_data.cpp
  src/dicom_series.cpp
  src/volume_format.cpp
  src/dataset_loader.cpp
  src/image_volume.cpp
)
target_include_directories(field PUBLIC include)
# zlib: gzip-encoded NRRD, compressed MetaImage and VTK volumes.
find_package(ZLIB REQUIRED)
target_link_libraries(field PRIVATE ZLIB::ZLIB)
# TBB: RegionPrograms builds each octree level's programs in parallel.
find_package(TBB CONFIG REQUIRED)
target_link_libraries(field PRIVATE TBB::tbb)
# GDCM (cmake/gdcm.cmake): DICOM, in src/dicom_series.cpp only.
if(FIELDVOL_HAVE_GDCM)
  set_property(SOURCE src/dicom_series.cpp APPEND PROPERTY COMPILE_DEFINITIONS FIELDVOL_HAVE_GDCM=1)
  target_link_libraries(field PRIVATE gdcmMSFF)
endif()
# The evaluator kernels are plain loops over SoA blocks: let GCC vectorise them.
set_source_files_properties(src/batch_eval.cpp src/gradient_eval.cpp
  PROPERTIES COMPILE_OPTIONS "-O3;-fno-trapping-math")
