paraview_add_plugin(FlowImaging
  VERSION           "${PROJECT_VERSION}"
  MODULES           FlowImaging::Filters
  MODULE_FILES      "${CMAKE_CURRENT_SOURCE_DIR}/../Filters/vtk.module"
  SERVER_MANAGER_XML
    "${CMAKE_CURRENT_SOURCE_DIR}/../ServerManager/FlowImagingFilter.xml"
    "${CMAKE_CURRENT_SOURCE_DIR}/../ServerManager/FlowImagingPhantom.xml"
  # `import flowimaging` once the plugin is loaded: camera and display helpers.
  PYTHON_MODULES    flowimaging.py)

# The command-line batch tool (pvbatch flowimaging_render.py --help).
install(PROGRAMS flowimaging_render.py DESTINATION ${CMAKE_INSTALL_DATADIR}/flowimaging)
