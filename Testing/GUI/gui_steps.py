"""The Python half of the GUI test, run inside the paraview GUI (its Python shell).

gui_blunt_fin.xml (QtTesting events, played by `paraview --test-script ... --exit`) drives
the GUI as a user would: Tools > Manage Plugins to load FlowImaging, Filters > Flow Imaging >
Computational Flow Imaging, Apply. Between those events it types one-line commands into the
Python shell that call the functions below (open the blunt fin; check that the plugin is
listed; check what loading it defined; set the filter's properties; set up the view and
save a screenshot; grab the whole screen with xwd). Each step records what it saw in result.json
(in $FLOWIMAGING_GUI_OUTPUT), which test_gui_blunt_fin.py reads after the GUI has exited;
a step that fails records the failure and prints a traceback (which fails the test).
"""
import json
import os
import subprocess
import sys
import traceback

import numpy as np
import paraview.simple as ps
from paraview import servermanager
from vtkmodules.util.numpy_support import vtk_to_numpy

OUT = os.environ["FLOWIMAGING_GUI_OUTPUT"]
DATA = os.environ["FLOWIMAGING_DATA"]
SCREENSHOT = os.path.join(OUT, "bluntfin_schlieren_screenshot.png")
APPLY_SCREENSHOT = os.path.join(OUT, "bluntfin_schlieren_on_apply.png")
SCREEN_GRAB = os.path.join(OUT, "screen.xwd")
INTENSITY = os.path.join(OUT, "intensity.npy")
RESULT = os.path.join(OUT, "result.json")

result = {"steps": [], "errors": [], "completed": False}


def _say(text):
    out = sys.__stdout__ or sys.stdout
    out.write("gui_steps: %s\n" % text)
    out.flush()


def _save():
    text = json.dumps(result, indent=2, sort_keys=True, default=repr)
    with open(RESULT, "w") as f:
        f.write(text)


def _text(proxy, name):
    """A string property's value as a plain str (for result.json)."""
    value = proxy.GetProperty(name).GetData()
    if isinstance(value, (list, tuple)) and len(value) == 1:
        value = value[0]
    return str(value)


def _step(function):
    """Record a step's success or its traceback in result.json; never raise into the shell
    (the events go on, and the checker reports every failed step)."""
    def run(*args, **kwargs):
        name = function.__name__
        try:
            function(*args, **kwargs)
            result["steps"].append(name)
            _say("%s: done" % name)
        except Exception:
            text = traceback.format_exc()
            result["errors"].append("%s: %s" % (name, text))
            (sys.__stderr__ or sys.stderr).write(text)
            _say("%s: FAILED" % name)
        _save()
    return run


def _flow_imaging_filters():
    return [p for p in ps.GetSources().values()
            if p.GetXMLGroup() == "filters" and p.GetXMLName() == "ComputationalFlowImaging"]


@_step
def open_blunt_fin():
    fin = ps.PLOT3DReader(registrationName="bluntfin",
                          FileName=os.path.join(DATA, "bluntfinxyz.bin"),
                          QFileName=[os.path.join(DATA, "bluntfinq.bin")])
    view = ps.GetActiveViewOrCreate("RenderView")
    ps.Show(fin, view)
    ps.SetActiveSource(fin)  # the menu's filter takes the active source as its input
    ps.Render(view)
    result["fin_points"] = fin.GetDataInformation().GetNumberOfPoints()
    result["fin_point_arrays"] = list(fin.PointData.keys())


def check_plugin_listed():
    """Before Tools > Manage Plugins: FlowImaging must be in the plugin list (from
    PV_PLUGIN_CONFIG_FILE). If it is not, selecting it in the dialog would fail inside the
    dialog's modal loop, which never returns: end the GUI now (exit code 3) instead."""
    pm = servermanager.vtkSMProxyManager.GetProxyManager().GetPluginManager()
    info = pm.GetLocalInformation()
    files = {info.GetPluginName(i): info.GetPluginFileName(i)
             for i in range(info.GetNumberOfPlugins())}
    result["plugins_listed"] = files
    # A missing file would make the dialog show a modal error box: the same hang.
    if not os.path.isfile(files.get("FlowImaging") or ""):
        result["errors"].append("check_plugin_listed: FlowImaging is not in the plugin list "
                                "(PV_PLUGIN_CONFIG_FILE=%s) or its file is missing: %s"
                                % (os.environ.get("PV_PLUGIN_CONFIG_FILE"), files))
        _save()
        _say("FlowImaging is not listed: ending the GUI")
        os._exit(3)
    result["steps"].append("check_plugin_listed")
    _save()


@_step
def check_plugin_loaded():
    """After Tools > Manage Plugins > Load Selected: the plugin is loaded, its proxies are
    defined, and the filter's definition asks for the 'Flow Imaging' menu category."""
    pm = servermanager.vtkSMProxyManager.GetProxyManager().GetPluginManager()
    info = pm.GetLocalInformation()
    plugins = {info.GetPluginName(i): [info.GetPluginFileName(i), bool(info.GetPluginLoaded(i))]
               for i in range(info.GetNumberOfPlugins())}
    result["plugin"] = plugins.get("FlowImaging")
    pdm = servermanager.ProxyManager().SMProxyManager.GetProxyDefinitionManager()
    definition = pdm.GetProxyDefinition("filters", "ComputationalFlowImaging")
    result["definition_found"] = definition is not None
    categories = []
    if definition is not None:
        hints = definition.FindNestedElementByName("Hints")
        if hints is not None:
            for i in range(hints.GetNumberOfNestedElements()):
                element = hints.GetNestedElement(i)
                if element.GetName() == "ShowInMenu" and element.GetAttribute("category"):
                    categories.append(element.GetAttribute("category"))
    result["show_in_menu_categories"] = categories


@_step
def set_filter_properties():
    """After Filters > Flow Imaging > Computational Flow Imaging (not yet applied)."""
    made = _flow_imaging_filters()
    result["filters_made_by_menu"] = [name for (name, _), p in ps.GetSources().items()
                                      if p in made]
    assert len(made) == 1, "the menu action made %d Computational Flow Imaging filters" % len(made)
    image = made[0]
    fin = ps.FindSource("bluntfin")
    result["filter_input_is_fin"] = image.Input.SMProxy is fin.SMProxy
    result["filter_hints_category"] = image.SMProxy.GetHints().FindNestedElementByName(
        "ShowInMenu").GetAttribute("category")
    image.OpticalMode = "Schlieren"
    image.DensityArray = ["POINTS", "Density"]
    image.ReferenceDensity = 1.0
    image.Resolution = [400, 200]


def _camera_facts(view, bounds):
    """The view's size and camera, and where an image of these bounds lies in a screenshot
    (pixels, origin top left): the parallel camera maps a world length L to
    L * H / (2 * parallel scale) pixels about the view's centre."""
    size = [int(v) for v in view.ViewSize]
    camera = view.GetActiveCamera()
    facts = {
        "size": size,
        "background": [float(c) for c in view.Background],
        "parallel_projection": bool(camera.GetParallelProjection()),
        "parallel_scale": camera.GetParallelScale(),
        "focal_point": list(camera.GetFocalPoint()),
        "direction_of_projection": list(camera.GetDirectionOfProjection()),
        "view_up": list(camera.GetViewUp()),
    }
    w, h = size
    ppu = h / (2.0 * camera.GetParallelScale())
    fx, fy, _ = camera.GetFocalPoint()
    x0, x1, y0, y1 = bounds[:4]
    # Point data: the Slice covers the point extent (cell centres are the rays).
    rect = [w / 2.0 + (x0 - fx) * ppu, h / 2.0 - (y1 - fy) * ppu,
            w / 2.0 + (x1 - fx) * ppu, h / 2.0 - (y0 - fy) * ppu]
    return facts, rect


@_step
def check_apply_defaults():
    """Right after the plain Apply, before anything else touches the display: what the
    plugin's GUI part (pqFlowImagingDisplayDefaults) made of it. Records the display's
    representation and colouring, the colour map's points, range and rescale mode, the
    filter's DisplayRange field data for this image (fetched, and from the data
    information the GUI part reads), the
    view's interaction mode and camera, and a screenshot of the view as Apply left it (the
    scalar bar and orientation axes hidden for it, nothing else changed)."""
    (image,) = _flow_imaging_filters()
    view = ps.GetActiveViewOrCreate("RenderView")
    display = servermanager.GetRepresentation(image, view)
    assert display is not None, "Apply made no representation of the image in the render view"
    lut = display.LookupTable
    facts = {
        "Representation": _text(display, "Representation"),
        "ColorArrayName": list(display.ColorArrayName),
        "InteractionMode": _text(view, "InteractionMode"),
        "fin_visible": bool(servermanager.GetRepresentation(ps.FindSource("bluntfin"), view)
                            .Visibility),
    }
    if lut is not None:
        points = [float(v) for v in lut.RGBPoints]
        facts["lut_rgb_points"] = points
        facts["lut_range"] = [points[0], points[-4]] if points else []
        facts["lut_rescale_mode"] = _text(lut, "AutomaticRescaleRangeMode")
        facts["lut_is_intensity_lut"] = (lut.SMProxy is
                                         ps.GetColorTransferFunction("Intensity").SMProxy)
    import flowimaging  # the plugin's module (loaded by now)
    # The filter's DisplayRange: in the fetched output's field data, and as the GUI part
    # reads it (the data information).
    facts["display_range_field_data"] = flowimaging.display_range(servermanager.Fetch(image))
    facts["display_range_information"] = flowimaging.display_range(image)
    camera_facts, rect = _camera_facts(view, list(image.GetDataInformation().GetBounds()))
    facts["view"] = camera_facts
    facts["image_rect"] = rect
    result["apply_defaults"] = facts
    # The screenshot of the view as Apply left it.
    bar = display.IsScalarBarVisible(view)
    axes = view.OrientationAxesVisibility
    display.SetScalarBarVisibility(view, False)
    view.OrientationAxesVisibility = 0
    ps.SaveScreenshot(APPLY_SCREENSHOT, view, ImageResolution=camera_facts["size"],
                      TransparentBackground=0)
    display.SetScalarBarVisibility(view, bar)
    view.OrientationAxesVisibility = axes
    result["apply_screenshot"] = APPLY_SCREENSHOT


@_step
def show_and_screenshot():
    """After Apply: what the panel applied, then the view a user would set up for a
    schlieren image (2-D camera, grey map symmetric about 0), and a screenshot."""
    (image,) = _flow_imaging_filters()
    result["applied"] = {
        "OpticalMode": _text(image, "OpticalMode"),
        "DensityArray": list(image.DensityArray),
        "ReferenceDensity": image.ReferenceDensity,
        "Resolution": list(image.Resolution),
    }
    info = image.GetDataInformation()
    result["image_extent"] = list(info.GetExtent())
    result["image_bounds"] = list(info.GetBounds())
    view = ps.GetActiveViewOrCreate("RenderView")
    display = servermanager.GetRepresentation(image, view)
    assert display is not None, ("Apply made no representation of the image in the render "
                                 "view (see ParaView's error above)")
    # What Apply gave, before this script changes anything (possible defaults of the filter).
    result["default_display"] = {
        "Representation": _text(display, "Representation"),
        "ColorArrayName": list(display.ColorArrayName),
        "InteractionMode": _text(view, "InteractionMode"),
    }
    ps.Hide(ps.FindSource("bluntfin"), view)
    display.Representation = "Slice"
    ps.ColorBy(display, ("POINTS", "Intensity"))
    data = servermanager.Fetch(image)
    nx, ny, _ = data.GetDimensions()
    values = vtk_to_numpy(data.GetPointData().GetArray("Intensity")).reshape(ny, nx)
    np.save(INTENSITY, values)  # for the checker: the screenshot must show this image
    import flowimaging  # the plugin's module (loaded by now)
    lo, hi = flowimaging.display_range(data)  # as the README's demo images
    result["intensity_range"] = [float(values.min()), float(values.max())]
    result["colour_range"] = [lo, hi]
    lut = ps.GetColorTransferFunction("Intensity")
    lut.ApplyPreset("Grayscale", True)
    lut.AutomaticRescaleRangeMode = "Never"
    lut.RescaleTransferFunction(lo, hi)
    display.SetScalarBarVisibility(view, False)
    view.OrientationAxesVisibility = 0
    view.InteractionMode = "2D"
    view.ResetCamera(True)  # "Reset Camera Closest": the image's bounds fill the view
    ps.Render(view)

    result["view"], result["image_rect"] = _camera_facts(view, result["image_bounds"])
    size = result["view"]["size"]
    ps.SaveScreenshot(SCREENSHOT, view, ImageResolution=size, TransparentBackground=0)
    result["screenshot"] = SCREENSHOT


@_step
def grab_screen():
    """The whole Xvfb screen, after the GUI has repainted: the real window drawn."""
    display = os.environ.get("DISPLAY", "")
    result["display"] = display
    subprocess.run([os.environ.get("FLOWIMAGING_XWD", "xwd"), "-root", "-silent", "-display", display, "-out", SCREEN_GRAB],
                   check=True, timeout=60)
    result["screen_grab"] = SCREEN_GRAB


@_step
def before_interferogram():
    """After the screenshots, before the user picks Interferogram in the properties panel
    and applies: the camera as the user (here show_and_screenshot) left it."""
    view = ps.GetActiveViewOrCreate("RenderView")
    camera = view.GetActiveCamera()
    result["camera_before_reapply"] = [camera.GetParallelScale()] + list(camera.GetFocalPoint())


@_step
def check_reapply_defaults():
    """After the second Apply: the display's map and range are set again for the new mode,
    the camera is as the user (here show_and_screenshot) left it."""
    import flowimaging  # the plugin's module (loaded by now)
    (image,) = _flow_imaging_filters()
    view = ps.GetActiveViewOrCreate("RenderView")
    display = servermanager.GetRepresentation(image, view)
    lut = display.LookupTable
    camera = view.GetActiveCamera()
    points = [float(v) for v in lut.RGBPoints]
    result["reapply_defaults"] = {
        "OpticalMode": _text(image, "OpticalMode"),
        "Representation": _text(display, "Representation"),
        "ColorArrayName": list(display.ColorArrayName),
        "lut_rgb_points": points,
        "lut_range": [points[0], points[-4]],
        "lut_rescale_mode": _text(lut, "AutomaticRescaleRangeMode"),
        "camera": [camera.GetParallelScale()] + list(camera.GetFocalPoint()),
        "display_range_field_data": flowimaging.display_range(servermanager.Fetch(image)),
        "intensity_range": list(image.GetDataInformation().GetPointDataInformation()
                                .GetArrayInformation("Intensity").GetComponentRange(0)),
    }


@_step
def finish():
    result["completed"] = not result["errors"]
