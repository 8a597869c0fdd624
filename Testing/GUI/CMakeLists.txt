# GUI test: the plugin in a real ParaView window under Xvfb (Debian's xvfb). QtTesting
# events (gui_blunt_fin.xml) drive the GUI: Tools > Manage Plugins, Filters > Flow Imaging,
# Apply, and Python shell commands (gui_steps.py) for the view and the screenshot; the
# checks run in pvpython after the GUI has exited (test_gui_blunt_fin.py). The screenshot,
# a grab of the whole screen, result.json and the GUI's log are kept in
# <build>/Testing/GUI/artefacts.
if (TARGET ParaView::paraview)
  set(flowimaging_paraview "$<TARGET_FILE:ParaView::paraview>")
else ()
  find_program(flowimaging_paraview paraview REQUIRED)
endif ()
if (TARGET ParaView::pvpython)
  set(flowimaging_gui_pvpython "$<TARGET_FILE:ParaView::pvpython>")
else ()
  find_program(flowimaging_gui_pvpython pvpython REQUIRED)
endif ()
# .ci/install-deps installs them (Debian: xvfb, xauth for xvfb-run; x11-apps for xwd).
find_program(flowimaging_xvfb_run xvfb-run REQUIRED)
find_program(flowimaging_xwd xwd REQUIRED)

add_test(NAME gui.BluntFinScreenshot
  COMMAND "${flowimaging_gui_pvpython}" "${CMAKE_CURRENT_SOURCE_DIR}/test_gui_blunt_fin.py"
    --paraview "${flowimaging_paraview}"
    --xvfb-run "${flowimaging_xvfb_run}"
    --xwd "${flowimaging_xwd}"
    --plugins-file "${CMAKE_BINARY_DIR}/lib/paraview-plugins/flowimaging.plugins.xml"
    --data "${PROJECT_SOURCE_DIR}/Testing/Data"
    --output "${CMAKE_CURRENT_BINARY_DIR}/output"
    --artefacts "${CMAKE_CURRENT_BINARY_DIR}/artefacts"
  WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
set_tests_properties(gui.BluntFinScreenshot PROPERTIES
  TIMEOUT 180
  # The checker loads the plugin by name too (flowimaging's PNG writer).
  ENVIRONMENT "PV_PLUGIN_CONFIG_FILE=${CMAKE_BINARY_DIR}/lib/paraview-plugins/flowimaging.plugins.xml"
  FAIL_REGULAR_EXPRESSION "Traceback|Segmentation fault")
