# `cmake --install` gives a plugin ParaView loads from the install tree alone: install into
# a scratch prefix, then image a phantom with pvbatch finding the plugin by PV_PLUGIN_PATH.
add_test(NAME install.PluginFromInstallTree
  COMMAND "${CMAKE_COMMAND}"
    "-DBUILD_DIR=${CMAKE_BINARY_DIR}"
    "-DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/prefix"
    "-DPVBATCH=${flowimaging_pvbatch}"
    "-DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/check_installed_plugin.py"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/InstallAndCheck.cmake")
set_tests_properties(install.PluginFromInstallTree PROPERTIES TIMEOUT 120)
