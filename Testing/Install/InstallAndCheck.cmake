# Run by ctest: install the build into PREFIX and run SCRIPT with the installed plugin.
file(REMOVE_RECURSE "${PREFIX}")
execute_process(COMMAND "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${PREFIX}"
  RESULT_VARIABLE installed OUTPUT_QUIET)
if (NOT installed EQUAL 0)
  message(FATAL_ERROR "cmake --install failed (${installed})")
endif ()
set(plugin "${PREFIX}/lib/paraview-plugins/FlowImaging/FlowImaging.so")
if (NOT EXISTS "${plugin}")
  message(FATAL_ERROR "the install tree has no ${plugin}")
endif ()
# Only the install tree: no build-tree plugin list in the environment.
set(ENV{PV_PLUGIN_CONFIG_FILE} "")
set(ENV{PV_PLUGIN_PATH} "${PREFIX}/lib/paraview-plugins/FlowImaging")
execute_process(COMMAND "${PVBATCH}" "${SCRIPT}" "${PREFIX}"
  RESULT_VARIABLE ran OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}")
if (NOT ran EQUAL 0 OR NOT out MATCHES "installed plugin works")
  message(FATAL_ERROR "the installed plugin did not work (${ran}):\n${err}")
endif ()
