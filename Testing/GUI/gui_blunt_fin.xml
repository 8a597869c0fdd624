<?xml version="1.0" ?>
<!-- QtTesting events for gui.BluntFinScreenshot, played by
     paraview -dr -test-script=gui_blunt_fin.xml -exit (see test_gui_blunt_fin.py).
     The "executeCommand" events type one line into the Python shell; the functions they
     call are in gui_steps.py (found through $FLOWIMAGING_GUI_DIR). -->
<pqevents>
  <!-- Open the blunt fin (PLOT3D: geometry and solution files) from the Python shell. -->
  <pqevent object="pqClientMainWindow/pythonShellDock/pythonShell/consoleWidget" command="executeCommand"
           arguments="import os, sys; sys.path.insert(0, os.environ['FLOWIMAGING_GUI_DIR']); import gui_steps; gui_steps.open_blunt_fin(); gui_steps.check_plugin_listed()" />

  <!-- Tools > Manage Plugins: FlowImaging is listed (PV_PLUGIN_CONFIG_FILE), Load Selected, Close. -->
  <pqevent object="pqClientMainWindow/menubar" command="activate" arguments="menuTools" />
  <pqevent object="pqClientMainWindow/menubar/menuTools" command="activate" arguments="actionManage_Plugins" />
  <pqevent object="pqClientMainWindow/PluginManagerDialog/splitter/localGroup/localPlugins" command="setCurrent" arguments="FlowImaging" />
  <pqevent object="pqClientMainWindow/PluginManagerDialog/splitter/localGroup/loadSelected_Local" command="activate" arguments="" />
  <pqevent object="pqClientMainWindow/PluginManagerDialog/buttonBox/1QPushButton0" command="activate" arguments="" />
  <pqevent object="pqClientMainWindow/pythonShellDock/pythonShell/consoleWidget" command="executeCommand"
           arguments="gui_steps.check_plugin_loaded()" />

  <!-- Filters > Flow Imaging > Computational Flow Imaging (fails here if the category or
       the item is missing), the properties of the test, Apply. -->
  <pqevent object="pqClientMainWindow/menubar" command="activate" arguments="menuFilters" />
  <pqevent object="pqClientMainWindow/menubar/menuFilters/Flow Imaging" command="activate" arguments="ComputationalFlowImaging" />
  <pqevent object="pqClientMainWindow/pythonShellDock/pythonShell/consoleWidget" command="executeCommand"
           arguments="gui_steps.set_filter_properties()" />
  <pqevent object="pqClientMainWindow/propertiesDock/propertiesPanel/Accept" command="activate" arguments="" />
  <pqevent object="pqClientMainWindow" command="process_events" arguments="500" />

  <!-- What the plain Apply showed (the plugin's GUI defaults), and its screenshot. -->
  <pqevent object="pqClientMainWindow/pythonShellDock/pythonShell/consoleWidget" command="executeCommand"
           arguments="gui_steps.check_apply_defaults()" />

  <!-- 2-D camera, grey map, screenshot; let the window repaint, then grab the whole screen. -->
  <pqevent object="pqClientMainWindow/pythonShellDock/pythonShell/consoleWidget" command="executeCommand"
           arguments="gui_steps.show_and_screenshot()" />
  <pqevent object="pqClientMainWindow" command="process_events" arguments="1000" />
  <pqevent object="pqClientMainWindow/pythonShellDock/pythonShell/consoleWidget" command="executeCommand"
           arguments="gui_steps.grab_screen()" />

  <!-- Optical Mode: Interferogram in the properties panel, Apply again: the map is set again for the new mode. -->
  <pqevent object="pqClientMainWindow/pythonShellDock/pythonShell/consoleWidget" command="executeCommand"
           arguments="gui_steps.before_interferogram()" />
  <pqevent object="pqClientMainWindow/propertiesDock/propertiesPanel/scrollArea/qt_scrollarea_viewport/scrollAreaWidgetContents/PropertiesFrame/ProxyPanel/OpticalMode/ComboBox" command="set_string" arguments="Interferogram" />
  <pqevent object="pqClientMainWindow/propertiesDock/propertiesPanel/Accept" command="activate" arguments="" />
  <pqevent object="pqClientMainWindow" command="process_events" arguments="500" />
  <pqevent object="pqClientMainWindow/pythonShellDock/pythonShell/consoleWidget" command="executeCommand"
           arguments="gui_steps.check_reapply_defaults(); gui_steps.finish()" />
</pqevents>
