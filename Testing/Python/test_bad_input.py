"""Every bad input gets a clear error naming the problem, no output image, and a pipeline
that works again once the input is fixed (each case below)."""
import resource

import numpy as np
import paraview.simple as ps
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonCore import vtkStringArray
from vtkmodules.vtkCommonDataModel import vtkImageData, vtkUnstructuredGrid

import flowimaging_testing as ft

ft.load_plugin()


def grid(n=8, nz=8, values=None):
    """n x n x nz image data over [0, 1]^2 x [0, nz/n] with point array Density."""
    img = vtkImageData()
    img.SetDimensions(n, n, nz)
    img.SetSpacing(1.0 / (n - 1), 1.0 / (n - 1), 1.0 / (n - 1))
    count = n * n * nz
    rho = np.full(count, 1.2) if values is None else values
    a = numpy_to_vtk(np.ascontiguousarray(rho, dtype=float), deep=1)
    a.SetName("Density")
    img.GetPointData().AddArray(a)
    return img


def producer(data):
    p = ps.TrivialProducer()
    p.GetClientSideObject().SetOutput(data)
    return p


def run(f):
    """Update; return (number of output points, messages printed)."""
    out, text = ft.run_capturing(f)
    return out.GetNumberOfPoints(), text


def expect_error(name, f, words, fix):
    points, text = run(f)
    ft.check(points == 0, "%s: no image (got %d points)" % (name, points))
    ok = all(w.lower() in text.lower() for w in words)
    first = [line for line in text.splitlines() if "ERR" in line or "rror" in line][:1]
    ft.check(ok, "%s: message names the problem %s: %s" % (name, words, first))
    fix()
    points, text = run(f)
    ft.check(points > 0 and "ERR" not in text,
             "%s: works again once fixed (%d points) %s" % (name, points, text[:900] if "ERR" in text else ""))


good = producer(grid())

# Missing density array.
f = ps.ComputationalFlowImaging(Input=good, Resolution=[8, 8], DensityArray=["POINTS", "Rho2"])
expect_error("missing density", f, ["Rho2", "missing"],
             lambda: setattr(f, "DensityArray", ["POINTS", "Density"]))
ps.Delete(f)

# Non-numeric density.
bad = grid()
labels = vtkStringArray()
labels.SetName("Label")
labels.SetNumberOfValues(bad.GetNumberOfPoints())
bad.GetPointData().AddArray(labels)
src = producer(bad)
f = ps.ComputationalFlowImaging(Input=src, Resolution=[8, 8], DensityArray=["POINTS", "Label"])
expect_error("non-numeric density", f, ["Label", "not numeric"],
             lambda: setattr(f, "DensityArray", ["POINTS", "Density"]))
ps.Delete(f)

# NaN and Inf values.
values = np.full(512, 1.2)
values[100] = np.nan
values[7] = np.inf
nan_data = grid(values=values)
src = producer(nan_data)
f = ps.ComputationalFlowImaging(Input=src, Resolution=[8, 8], OpticalMode="Optical Path Difference")


def replace_data(producer_proxy, data):
    """A fix for the producer's data: hand it new data and mark it modified."""
    def fix():
        producer_proxy.GetClientSideObject().SetOutput(data)
        producer_proxy.MarkModified(producer_proxy)
    return fix


expect_error("NaN/Inf density", f, ["2", "NaN"], replace_data(src, grid()))
ps.Delete(f)

# Empty input.
src = producer(vtkUnstructuredGrid())
f = ps.ComputationalFlowImaging(Input=src, Resolution=[8, 8])


expect_error("empty input", f, ["empty"], replace_data(src, grid()))
ps.Delete(f)

# 2-D input (a single plane of cells).
src = producer(grid(nz=1, values=np.full(64, 1.2)))
f = ps.ComputationalFlowImaging(Input=src, Resolution=[8, 8])


expect_error("2-D input", f, ["no 3-D cells"], replace_data(src, grid()))
ps.Delete(f)

# View up parallel to the view direction.
f = ps.ComputationalFlowImaging(Input=good, Resolution=[8, 8], ViewDirection=[0, 0, -1],
                                ViewUp=[0, 0, 3])
expect_error("up parallel to view", f, ["parallel"], lambda: setattr(f, "ViewUp", [0, 1, 0]))
ps.Delete(f)

# Zero, negative and absurd resolutions, refused before any large allocation.
for res in ([0, 16], [16, -4], [200000, 200000], [16384, 16384]):
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    f = ps.ComputationalFlowImaging(Input=good, Resolution=res)
    expect_error("resolution %s" % res, f, ["resolution"],
                 lambda: setattr(f, "Resolution", [8, 8]))
    grown = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024.0
    ft.check(grown < 200, "resolution %s: refused without a large allocation (+%.0f MiB)"
             % (res, grown))
    ps.Delete(f)

# Optical constants that make no sense for the chosen mode.
cases = [
    ("zero wavelength", dict(OpticalMode="Interferogram", Wavelength=0.0), ["wavelength"],
     ("Wavelength", 632.8e-9)),
    ("negative focal length", dict(OpticalMode="Schlieren", IntensityScale="Physical",
                                   FocalLength=-1.0), ["focal length"], ("FocalLength", 1.0)),
    ("zero screen distance", dict(OpticalMode="Shadowgraph", IntensityScale="Physical",
                                  ScreenDistance=0.0), ["screen distance"],
     ("ScreenDistance", 1.0)),
    ("cutoff above source image", dict(OpticalMode="Schlieren", IntensityScale="Physical",
                                       CutoffHeight=5e-3), ["cutoff"], ("CutoffHeight", 1e-3)),
]
for name, settings, words, (prop, value) in cases:
    f = ps.ComputationalFlowImaging(Input=good, Resolution=[8, 8], **settings)
    expect_error(name, f, words, lambda: setattr(f, prop, value))
    ps.Delete(f)

# A fixed step far below the image size (1e-7 of it): refused before any sampling.
f = ps.ComputationalFlowImaging(Input=good, Resolution=[8, 8], DensityArray=["POINTS", "Density"],
                                IntegrationMethod="Fixed Step", StepSize=1e-12)
expect_error("absurd StepSize", f, ["StepSize", "out of range"],
             lambda: setattr(f, "StepSize", 0.0))
# A step larger than the input (the unit cube, diagonal 1.73): fewer than 2 samples across.
f.StepSize = 5.0
expect_error("StepSize larger than the input", f, ["StepSize", "out of range"],
             lambda: setattr(f, "StepSize", 0.0))
# Coarser than the cells (1/7) but below the input: a warning, and an image.
f.StepSize = 0.5
points, text = run(f)
ft.check(points > 0 and "coarser than the mean cell edge" in text,
         "StepSize coarser than the cells: image with a warning (%d points) %s"
         % (points, [l for l in text.splitlines() if "StepSize" in l][:1]))
ps.Delete(f)

ft.finish()
