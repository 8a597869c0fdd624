# FlowImaging: computational flow imaging (shadowgraph, schlieren, interferogram)
# as a ParaView plugin. See README.md for the two commands that set up, build and test.
cmake_minimum_required(VERSION 3.16)
project(FlowImaging VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if (NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif ()

find_package(ParaView 5.11 REQUIRED)

include(GNUInstallDirs)
# Plugins and libraries land in <build>/lib so that the plugin is found at
# <build>/lib/paraview-plugins/FlowImaging/FlowImaging.so (Documentation/interface.md).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")
set(BUILD_SHARED_LIBS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(FLOWIMAGING_BUILD_TESTING "Build the FlowImaging tests" ON)

# The VTK-free numerical core, also built on its own for its unit tests.
add_subdirectory(Filters/Core)

paraview_plugin_scan(
  PLUGIN_FILES      "${CMAKE_CURRENT_SOURCE_DIR}/Plugin/paraview.plugin"
  PROVIDES_PLUGINS  flowimaging_plugins
  ENABLE_BY_DEFAULT ON
  HIDE_PLUGINS_FROM_CACHE ON)

paraview_plugin_build(
  PLUGINS               ${flowimaging_plugins}
  RUNTIME_DESTINATION   "${CMAKE_INSTALL_BINDIR}"
  LIBRARY_DESTINATION   "lib"
  LIBRARY_SUBDIRECTORY  "paraview-plugins"
  PLUGINS_FILE_NAME     "flowimaging.plugins.xml")

# `cmake --build build --target demo`: the README's demo images of the bundled blunt fin,
# of an overset phantom (overlaps counted all / resolved) and of the bundled axisymmetric
# jet.
if (TARGET ParaView::pvbatch)
  set(flowimaging_demo_pvbatch "$<TARGET_FILE:ParaView::pvbatch>")
else ()
  find_program(flowimaging_demo_pvbatch pvbatch REQUIRED)
endif ()
add_custom_target(demo
  COMMAND "${CMAKE_COMMAND}" -E env
    "PV_PLUGIN_CONFIG_FILE=${CMAKE_BINARY_DIR}/lib/paraview-plugins/flowimaging.plugins.xml"
    "${flowimaging_demo_pvbatch}" "${PROJECT_SOURCE_DIR}/Testing/Demo/blunt_fin_demo.py"
    "${CMAKE_BINARY_DIR}/demo"
  COMMAND "${CMAKE_COMMAND}" -E env
    "PV_PLUGIN_CONFIG_FILE=${CMAKE_BINARY_DIR}/lib/paraview-plugins/flowimaging.plugins.xml"
    "${flowimaging_demo_pvbatch}" "${PROJECT_SOURCE_DIR}/Testing/Demo/overset_demo.py"
    "${CMAKE_BINARY_DIR}/demo"
  COMMAND "${CMAKE_COMMAND}" -E env
    "PV_PLUGIN_CONFIG_FILE=${CMAKE_BINARY_DIR}/lib/paraview-plugins/flowimaging.plugins.xml"
    "${flowimaging_demo_pvbatch}" "${PROJECT_SOURCE_DIR}/Testing/Demo/jet_demo.py"
    "${CMAKE_BINARY_DIR}/demo"
  DEPENDS FlowImaging
  COMMENT "Rendering the blunt-fin, overlap and jet demo images into ${CMAKE_BINARY_DIR}/demo"
  VERBATIM)

if (FLOWIMAGING_BUILD_TESTING)
  include(CTest)
  if (BUILD_TESTING)
    add_subdirectory(Testing)
  endif ()
endif ()
