# VTK module FlowImaging::Filters: the public filters over the VTK-free core.
set(classes
  vtkFlowImagingFilter
  vtkFlowImagingPhantom)

# The core sources are compiled into the module as well as into the stand-alone
# FlowImagingCore library (Filters/Core/CMakeLists.txt) that the unit tests use,
# so that the exported module does not depend on a non-exported target.
include("${CMAKE_CURRENT_SOURCE_DIR}/Core/CoreSources.cmake")
set(core_sources)
foreach (source IN LISTS flowimaging_core_sources)
  list(APPEND core_sources "Core/${source}")
endforeach ()

set(private_sources
  Private/vtkFlowImagingAxisymmetric.cxx
  Private/vtkFlowImagingBackground.cxx
  Private/vtkFlowImagingExtract.cxx
  Private/vtkFlowImagingGhosts.cxx
  Private/vtkFlowImagingOutput.cxx
  Private/vtkFlowImagingParallel.cxx
  Private/vtkFlowImagingRefraction.cxx
  Private/vtkFlowImagingRegionPartition.cxx
  Private/vtkFlowImagingScene.cxx
  Private/vtkFlowImagingStrategy.cxx
  Private/vtkFlowImagingSumComposite.cxx)
set(private_headers
  Private/vtkFlowImagingAxisymmetric.h
  Private/vtkFlowImagingBackground.h
  Private/vtkFlowImagingExtract.h
  Private/vtkFlowImagingGhosts.h
  Private/vtkFlowImagingOutput.h
  Private/vtkFlowImagingParallel.h
  Private/vtkFlowImagingRefraction.h
  Private/vtkFlowImagingRegionPartition.h
  Private/vtkFlowImagingScene.h
  Private/vtkFlowImagingStrategy.h
  Private/vtkFlowImagingSumComposite.h)

vtk_module_add_module(FlowImaging::Filters
  EXPORT_MACRO_PREFIX FLOWIMAGINGFILTERS
  CLASSES         ${classes}
  SOURCES         ${core_sources} ${private_sources}
  PRIVATE_HEADERS ${private_headers})
vtk_module_include(FlowImaging::Filters PRIVATE
  "${CMAKE_CURRENT_SOURCE_DIR}/Core"
  "${CMAKE_CURRENT_SOURCE_DIR}/Private")
foreach (source IN LISTS flowimaging_core_vector_sources)
  set_source_files_properties("Core/${source}"
    PROPERTIES COMPILE_OPTIONS "${flowimaging_core_vector_options}")
endforeach ()
