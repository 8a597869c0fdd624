"""Helpers for the FlowImaging plugin in the ParaView GUI's Python shell, pvpython and
pvbatch (importable as `import flowimaging` once the plugin is loaded).

    import flowimaging
    image = ComputationalFlowImaging(Input=source)
    flowimaging.view_from_camera(image)   # rays along the active camera, image up = its up
    flowimaging.show_image(image)         # a 2-D grey picture with the mode's colour range
    flowimaging.display_range(image)      # that range: [lo, hi] of the Intensity array

The one helper module of the plugin's scripts: the batch tool (flowimaging_render.py), the
demos and the tests use its field_data, display_range, rank_and_size, write_png and
write_grey_png.
"""
import math
import struct
import zlib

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


def field_data(data):
    """The field data of a VTK data object (e.g. the filter's fetched output) as a dict:
    name -> a float or str for one value, a list for several."""
    out = {}
    fd = data.GetFieldData()
    for i in range(fd.GetNumberOfArrays()):
        a = fd.GetAbstractArray(i)
        if a is None or not a.GetName():
            continue
        values = [a.GetVariantValue(j) for j in range(a.GetNumberOfValues())]
        if a.IsA("vtkStringArray"):
            values = [v.ToString() for v in values]
        else:
            values = [v.ToDouble() for v in values]
        out[a.GetName()] = values[0] if len(values) == 1 else values
    return out


def display_range(image):
    """[lo, hi], the colour range the image is shown with: the filter's field data
    "DisplayRange" (defined in Filters/Core/DisplayRange.h: for schlieren and shadowgraph in
    the Relative scale +- the 99.5th percentile of |Intensity|, for interferograms [0, 1],
    otherwise the data range). `image` is the filter's output (a VTK data object) or the
    filter's proxy; for a proxy the range comes from its data information, as the GUI reads
    it, so no image is fetched (also with a separate server)."""
    if hasattr(image, "GetFieldData"):
        array = image.GetFieldData().GetArray("DisplayRange")
        if array is None or array.GetNumberOfTuples() != 1:
            raise ValueError("the data have no DisplayRange field data (not the output of "
                             "ComputationalFlowImaging?)")
        return list(array.GetTuple(0))
    from vtkmodules.vtkCommonDataModel import vtkDataObject
    image.UpdatePipeline()
    info = image.GetDataInformation().DataInformation.GetArrayInformation(
        "DisplayRange", vtkDataObject.FIELD_ASSOCIATION_NONE)
    if info is None or info.GetNumberOfComponents() != 2:
        raise ValueError("%s has no DisplayRange field data" % image.GetXMLLabel())
    # One tuple: the range of component c is [value c, value c].
    return [info.GetComponentRange(0)[0], info.GetComponentRange(1)[0]]


def rank_and_size():
    """(rank, number of ranks) of this process: (0, 1) without MPI. Under
    `mpirun ... pvbatch --sym` every rank runs the script; rank 0 holds the whole image."""
    from paraview import servermanager
    pm = servermanager.vtkProcessModule.GetProcessModule()
    return pm.GetPartitionId(), pm.GetNumberOfLocalPartitions()


def write_png(path, pixels):
    """Write a PNG (zlib; no other library). pixels: a numpy array (ny, nx) of uint8 or
    uint16 (8- or 16-bit grey) or (ny, nx, 3) of uint8 (RGB), row 0 at the bottom as in VTK
    images (so PNG's top row is the last row; vtkPNGReader returns them bottom-up again)."""
    import numpy as np
    pixels = np.asarray(pixels)
    if pixels.ndim == 2 and pixels.dtype in (np.uint8, np.uint16):
        colour, depth = 0, 8 * pixels.dtype.itemsize
    elif pixels.ndim == 3 and pixels.shape[2] == 3 and pixels.dtype == np.uint8:
        colour, depth = 2, 8
    else:
        raise ValueError("write_png takes (ny, nx) uint8/uint16 or (ny, nx, 3) uint8, not "
                         "%s %s" % (pixels.shape, pixels.dtype))
    ny, nx = pixels.shape[:2]
    rows = np.ascontiguousarray(pixels[::-1].astype(pixels.dtype.newbyteorder(">")))
    rows = rows.reshape(ny, -1).view(np.uint8)
    # Each scanline: filter type 0 (none), then the row's bytes.
    raw = np.hstack([np.zeros((ny, 1), np.uint8), rows]).tobytes()

    def chunk(kind, payload):
        return (struct.pack(">I", len(payload)) + kind + payload +
                struct.pack(">I", zlib.crc32(kind + payload) & 0xFFFFFFFF))

    header = struct.pack(">IIBBBBB", nx, ny, depth, colour, 0, 0, 0)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) +
                chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))


def write_grey_png(path, values, lo, hi):
    """Write values (ny, nx; row 0 at the bottom) as an 8-bit grey PNG, [lo, hi] mapped
    linearly onto black..white (0..255, rounded), values outside clipped: e.g. an image's
    Intensity on display_range(image), as the GUI shows it."""
    import numpy as np
    g = np.clip((np.asarray(values, float) - lo) / (hi - lo), 0.0, 1.0)
    write_png(path, (255.0 * g + 0.5).astype(np.uint8))


def show_image(image_filter, view=None):
    """Show the image as a flat grey picture in a render view, as the GUI does on Apply
    (Plugin/pqFlowImagingDisplayDefaults.cxx): Slice representation coloured by Intensity,
    2-D camera fitted to it, the Grayscale preset on display_range(image_filter) with
    automatic rescaling off. Returns the display."""
    view = view or simple.GetActiveViewOrCreate("RenderView")
    display = simple.Show(image_filter, view)
    display.SetRepresentationType("Slice")
    simple.ColorBy(display, ("POINTS", "Intensity"))
    lut = simple.GetColorTransferFunction("Intensity")
    # Our range, not ParaView's automatic one (set the mode first: it rescales when set).
    lut.AutomaticRescaleRangeMode = "Never"
    lut.ApplyPreset("Grayscale", False)
    lut.RescaleTransferFunction(*display_range(image_filter))
    view.InteractionMode = "2D"
    view.CameraPosition = [0.0, 0.0, 1.0]
    view.CameraFocalPoint = [0.0, 0.0, 0.0]
    view.CameraViewUp = [0.0, 1.0, 0.0]
    view.ResetCamera(False)
    return display
