"""Helpers for the FlowImaging plugin in the ParaView GUI's Python shell, pvpython and
pvbatch (importable as `import flowimaging` once the plugin is loaded).

    import flowimaging
    image = ComputationalFlowImaging(Input=source)
    flowimaging.view_from_camera(image)   # rays along the active camera, image up = its up
    flowimaging.show_image(image)         # a 2-D grey picture with the mode's colour range
"""
import math

from paraview import simple


def _unit(v):
    n = math.sqrt(sum(c * c for c in v))
    if n == 0:
        raise ValueError("zero vector")
    return [c / n for c in v]


def view_from_camera(image_filter, view=None, center=True):
    """Set the filter's ViewDirection and ViewUp from a render view's camera (the active
    view by default): rays along the camera's direction of projection (focal point minus
    position), image up along the camera's view up. With center=True the image is also
    centred on the camera's focal point. Returns (direction, up)."""
    view = view or simple.GetActiveViewOrCreate("RenderView")
    camera = view.GetActiveCamera()
    position, focal = camera.GetPosition(), camera.GetFocalPoint()
    direction = _unit([f - p for f, p in zip(focal, position)])
    up = list(camera.GetViewUp())
    image_filter.ViewDirection = direction
    image_filter.ViewUp = up
    if center:
        image_filter.UseInputCenter = 0
        image_filter.ImageCenter = list(focal)
    return direction, up


def _text(value):
    """The text of an enumeration property's value."""
    return value.GetData() if hasattr(value, "GetData") else str(value)


# Colour range of each mode: symmetric about zero for signed images, [0, 1] for fringes.
_SYMMETRIC = {"Schlieren", "Shadowgraph"}


def show_image(image_filter, view=None, array="Intensity", percentile=99.5):
    """Show the image as a flat grey picture in a render view: Slice representation, 2-D
    camera fitted to it, the Grayscale preset with a range suited to the mode (schlieren and
    shadowgraph in relative scale: symmetric about 0, +- the given percentile of |value|;
    interferograms: [0, 1]; otherwise the data range). Returns the display.

    The GUI applies the same rule on Apply (Plugin/pqFlowImagingDisplayDefaults.cxx, with
    array Intensity and percentile 99.5): keep the two in step."""
    view = view or simple.GetActiveViewOrCreate("RenderView")
    display = simple.Show(image_filter, view)
    display.SetRepresentationType("Slice")
    simple.ColorBy(display, ("POINTS", array))
    lut = simple.GetColorTransferFunction(array)
    # Our range, not ParaView's automatic one (set the mode first: it rescales when set).
    lut.AutomaticRescaleRangeMode = "Never"
    lut.ApplyPreset("Grayscale", False)
    image_filter.UpdatePipeline()
    data = simple.servermanager.Fetch(image_filter)
    values = data.GetPointData().GetArray(array)
    mode = _text(image_filter.OpticalMode)
    scale = _text(image_filter.IntensityScale)
    if values is not None and values.GetNumberOfTuples() > 0:
        magnitudes = sorted(abs(values.GetValue(i)) for i in range(values.GetNumberOfTuples()))
        if mode in _SYMMETRIC and scale == "Relative":
            top = magnitudes[min(len(magnitudes) - 1, int(len(magnitudes) * percentile / 100.0))]
            top = top or 1.0
            lut.RescaleTransferFunction(-top, top)
        elif mode == "Interferogram":
            lut.RescaleTransferFunction(0.0, 1.0)
        else:
            lo, hi = values.GetRange()
            lut.RescaleTransferFunction(lo, hi if hi > lo else lo + 1.0)
    view.InteractionMode = "2D"
    view.CameraPosition = [0.0, 0.0, 1.0]
    view.CameraFocalPoint = [0.0, 0.0, 0.0]
    view.CameraViewUp = [0.0, 1.0, 0.0]
    view.ResetCamera(False)
    return display
