# pvbatch tests: the plugin driven through paraview.simple, as users do.
if (TARGET ParaView::pvbatch)
  set(flowimaging_pvbatch "$<TARGET_FILE:ParaView::pvbatch>")
else ()
  find_program(flowimaging_pvbatch pvbatch REQUIRED)
endif ()

# The plugin is found by name through the plugin list the build writes (not auto-loaded).
set(flowimaging_plugins_file "${CMAKE_BINARY_DIR}/lib/paraview-plugins/flowimaging.plugins.xml")

function (flowimaging_add_pvbatch_test name script)
  cmake_parse_arguments(arg "" "TIMEOUT" "ARGS" ${ARGN})
  if (NOT arg_TIMEOUT)
    set(arg_TIMEOUT 300)
  endif ()
  add_test(NAME "python.${name}"
    COMMAND "${flowimaging_pvbatch}" "${CMAKE_CURRENT_SOURCE_DIR}/${script}" ${arg_ARGS}
    WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
  set_tests_properties("python.${name}" PROPERTIES
    TIMEOUT "${arg_TIMEOUT}"
    ENVIRONMENT "PV_PLUGIN_CONFIG_FILE=${flowimaging_plugins_file};PYTHONPATH=${CMAKE_CURRENT_SOURCE_DIR};FLOWIMAGING_DATA=${PROJECT_SOURCE_DIR}/Testing/Data;FLOWIMAGING_TEST_OUTPUT=${CMAKE_CURRENT_BINARY_DIR}"
    # A failing VTK error message must fail the test even when the script goes on.
    FAIL_REGULAR_EXPRESSION "Traceback|Segmentation fault")
endfunction ()

flowimaging_add_pvbatch_test(PluginAndProperties test_plugin_and_properties.py)
flowimaging_add_pvbatch_test(ClosedForm test_closed_form.py TIMEOUT 600)
flowimaging_add_pvbatch_test(BluntFinConservation test_blunt_fin_conservation.py)
flowimaging_add_pvbatch_test(BadInput test_bad_input.py)
