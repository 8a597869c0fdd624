# FlowImagingCore: the VTK-free, MPI-free numerical core (namespace flowimaging).
include("${CMAKE_CURRENT_SOURCE_DIR}/CoreSources.cmake")
add_library(FlowImagingCore STATIC ${flowimaging_core_sources})
target_include_directories(FlowImagingCore PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_features(FlowImagingCore PUBLIC cxx_std_17)
set_source_files_properties(${flowimaging_core_vector_sources}
  PROPERTIES COMPILE_OPTIONS "${flowimaging_core_vector_options}")
