# GUI only: on Apply, show the image as a grey 2-D picture with the mode's range
# (pqFlowImagingDisplayDefaults.h). pvpython and pvbatch never start it.
set(flowimaging_ui_interfaces)
set(flowimaging_ui_sources)
if (PARAVIEW_USE_QT)
  paraview_plugin_add_auto_start(
    CLASS_NAME pqFlowImagingDisplayDefaults
    INTERFACES flowimaging_autostart_interfaces
    SOURCES    flowimaging_autostart_sources)
  list(APPEND flowimaging_ui_interfaces ${flowimaging_autostart_interfaces})
  list(APPEND flowimaging_ui_sources
    ${flowimaging_autostart_sources}
    pqFlowImagingDisplayDefaults.cxx
    pqFlowImagingDisplayDefaults.h)
endif ()

paraview_add_plugin(FlowImaging
  VERSION           "${PROJECT_VERSION}"
  MODULES           FlowImaging::Filters
  UI_INTERFACES     ${flowimaging_ui_interfaces}
  SOURCES           ${flowimaging_ui_sources}
  MODULE_FILES      "${CMAKE_CURRENT_SOURCE_DIR}/../Filters/vtk.module"
  SERVER_MANAGER_XML
    "${CMAKE_CURRENT_SOURCE_DIR}/../ServerManager/FlowImagingFilter.xml"
    "${CMAKE_CURRENT_SOURCE_DIR}/../ServerManager/FlowImagingPhantom.xml"
  # `import flowimaging` once the plugin is loaded: camera and display helpers.
  PYTHON_MODULES    flowimaging.py)

# The command-line batch tool (pvbatch flowimaging_render.py --help).
install(PROGRAMS flowimaging_render.py DESTINATION ${CMAKE_INSTALL_DATADIR}/flowimaging)
