"""The plugin's Python helpers (`import flowimaging`): the view taken from the active
camera; the image shown as a grey 2-D picture on its DisplayRange, held against the range
computed here from the image's Intensity (Filters/Core/DisplayRange.h's definition); the
field data as a dict; PNGs written with zlib, read back with VTK's reader."""
import os
import tempfile

import numpy as np
import paraview.simple as ps
from vtkmodules.util.numpy_support import vtk_to_numpy

import flowimaging_testing as ft

ft.load_plugin()
import flowimaging  # noqa: E402  (embedded in the plugin; importable once it is loaded)

phantom = ps.FlowImagingPhantom(GridType="Image Data", Dimensions=[24, 24, 24])
image = ps.ComputationalFlowImaging(Input=phantom, DensityArray=["POINTS", "Density"],
                                    OpticalMode="Schlieren", ReferenceDensity=1.0,
                                    Resolution=[64, 48])
view = ps.CreateRenderView()
view.CameraPosition = [3.0, -2.0, 4.0]
view.CameraFocalPoint = [0.2, 0.1, -0.3]
view.CameraViewUp = [0.0, 0.0, 1.0]
direction, up = flowimaging.view_from_camera(image, view)
expected = np.subtract([0.2, 0.1, -0.3], [3.0, -2.0, 4.0])
expected /= np.linalg.norm(expected)
ft.check(np.allclose(image.ViewDirection, expected, atol=1e-12),
         "ViewDirection from the camera: %s" % list(image.ViewDirection))
ft.check(list(image.ViewUp) == list(view.CameraViewUp), "ViewUp from the camera")
ft.check(image.UseInputCenter == 0 and np.allclose(image.ImageCenter, [0.2, 0.1, -0.3]),
         "image centred on the focal point")
picture = ft.Image(image)
d, u, v = ft.view_basis(expected, [0.0, 0.0, 1.0])
ft.check(np.allclose(picture.field["ViewDirection"], d, atol=1e-12) and
         np.allclose(picture.field["ViewUp"], v, atol=1e-12),
         "the image is made along the camera (field data view basis)")

# (mode, scale): show_image's range is the DisplayRange, = the rule computed here.
for mode, scale in (("Schlieren", "Relative"), ("Shadowgraph", "Relative"),
                    ("Interferogram", "Relative"), ("Shadowgraph", "Physical"),
                    ("Optical Path Difference", "Relative")):
    image.OpticalMode = mode
    image.IntensityScale = scale
    display = flowimaging.show_image(image, view)
    lut = ps.GetColorTransferFunction("Intensity")
    points = list(lut.RGBPoints)
    lo, hi = points[0], points[-4]
    data = ps.servermanager.Fetch(image)
    intensity = vtk_to_numpy(data.GetPointData().GetArray("Intensity")).astype(float)
    expected = ft.expected_display_range(intensity, mode, scale)
    shown = flowimaging.display_range(data)
    tag = "%s, %s scale" % (mode, scale)
    ft.check(np.all(np.isfinite(intensity)) and shown == expected
             and flowimaging.display_range(image) == expected,
             "%s: display_range of the output %s and of the filter %s = %s from Intensity"
             % (tag, shown, flowimaging.display_range(image), expected))
    ft.check([lo, hi] == expected, "%s: show_image's grey range [%r, %r] = %s"
             % (tag, lo, hi, expected))
    if mode in ("Schlieren", "Shadowgraph") and scale == "Relative":
        ft.check(hi > 0 and lo == -hi, "%s: symmetric grey range" % tag)
    elif mode == "Interferogram":
        ft.check((lo, hi) == (0.0, 1.0), "%s: range [0, 1]" % tag)
    else:
        ft.check((lo, hi) == (intensity.min(), intensity.max()), "%s: the data range" % tag)
    grey = all(abs(points[i + 1] - points[i + 2]) < 1e-12 and abs(points[i + 2] - points[i + 3])
               < 1e-12 for i in range(0, len(points), 4))
    ft.check(grey, "%s: a grey colour map" % tag)
    ft.check(display.Representation == "Slice" and view.InteractionMode == "2D",
             "%s: shown as a slice in a 2-D view (%s, %s)" % (tag, display.Representation,
                                                              view.InteractionMode))

# field_data: every field array, one value as a number or string, several as a list.
fields = flowimaging.field_data(data)
fd = data.GetFieldData()
ft.check(len(fields) == fd.GetNumberOfArrays() and fields["OpticalMode"] == "Optical Path "
         "Difference" and fields["NumberOfRays"] == 64 * 48
         and fields["ViewDirection"] == list(fd.GetArray("ViewDirection").GetTuple(0))
         and fields["DisplayRange"] == list(fd.GetArray("DisplayRange").GetTuple(0)),
         "field_data: %d arrays, strings, numbers and tuples as VTK has them" % len(fields))
rank, size = flowimaging.rank_and_size()
ft.check((rank, size) == (0, 1), "rank_and_size: (0, 1) without MPI: %s" % ((rank, size),))


folder = os.environ.get("FLOWIMAGING_TEST_OUTPUT") or tempfile.mkdtemp()
rng = np.random.default_rng(5)
for name, pixels, kind in (
        ("grey8", rng.integers(0, 256, (7, 11)).astype(np.uint8), "unsigned char"),
        ("grey16", rng.integers(0, 65536, (5, 13)).astype(np.uint16), "unsigned short"),
        ("rgb", rng.integers(0, 256, (6, 9, 3)).astype(np.uint8), "unsigned char")):
    path = os.path.join(folder, "helpers_%s.png" % name)
    flowimaging.write_png(path, pixels)
    got_kind, got = ft.read_png(path)
    ft.check(got_kind == kind and got.shape == pixels.shape and np.array_equal(got, pixels),
             "write_png %s %s: read back by vtkPNGReader unchanged (%s %s)"
             % (name, pixels.shape, got_kind, got.shape))
values = np.array([[-3.0, -1.0, 0.0], [0.5, 1.0, 4.0]])
path = os.path.join(folder, "helpers_mapped.png")
flowimaging.write_grey_png(path, values, -1.0, 1.0)
ft.check(np.array_equal(ft.read_png(path)[1], [[0, 0, 128], [191, 255, 255]]),
         "write_grey_png: [-1, 1] onto 0..255, rounded, clipped: %s" % ft.read_png(path)[1].tolist())
ft.finish()
