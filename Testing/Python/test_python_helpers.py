"""The plugin's Python helpers (`import flowimaging`): the view taken from the active
camera, and the image shown as a grey 2-D picture with the mode's colour range."""
import math

import numpy as np
import paraview.simple as ps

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

for mode, symmetric in (("Schlieren", True), ("Shadowgraph", True), ("Interferogram", False)):
    image.OpticalMode = mode
    display = flowimaging.show_image(image, view)
    lut = ps.GetColorTransferFunction("Intensity")
    points = list(lut.RGBPoints)
    lo, hi = points[0], points[-4]
    if symmetric:
        ft.check(hi > 0 and abs(lo + hi) <= 1e-12 * hi, "%s: symmetric grey range [%g, %g]"
                 % (mode, lo, hi))
    else:
        ft.check((lo, hi) == (0.0, 1.0), "%s: range [0, 1]: [%g, %g]" % (mode, lo, hi))
    grey = all(abs(points[i + 1] - points[i + 2]) < 1e-12 and abs(points[i + 2] - points[i + 3])
               < 1e-12 for i in range(0, len(points), 4))
    ft.check(grey, "%s: a grey colour map" % mode)
    ft.check(display.Representation == "Slice" and view.InteractionMode == "2D",
             "%s: shown as a slice in a 2-D view (%s, %s)" % (mode, display.Representation,
                                                              view.InteractionMode))
ft.finish()
