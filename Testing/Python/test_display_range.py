"""The field data "DisplayRange", the colour range an image is shown with, against the
definition of Filters/Core/DisplayRange.h computed here in numpy from the image's own
Intensity array; serially and under `mpirun -np 3 pvbatch --sym` (every rank must carry
the same range, rank 0 holds the image).

    pvbatch test_display_range.py
    mpirun -np 3 pvbatch --sym test_display_range.py

Cases: schlieren and shadowgraph in the Relative scale (+- the 99.5th percentile of
|Intensity|: the magnitude at 0-based index floor(199 m / 200) of the m sorted values), an
interferogram ([0, 1]), schlieren and shadowgraph in the Physical scale and the OPD (the
data range), on blocks spread over the ranks; an image without structure (all-zero
schlieren: [-1, 1]; flat OPD: [lo, lo + 1]). Also: flowimaging.display_range reads the
same range from the output and from the filter's data information (what the GUI applies),
and the 99.5th percentile is not the maximum nor the 99th percentile here (so a rule with
another percentile fails the test).
"""
import numpy as np
import paraview.simple as ps
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkDoubleArray
from vtkmodules.vtkParallelCore import vtkCommunicator, vtkMultiProcessController

import flowimaging_testing as ft

ft.load_plugin()
import flowimaging  # noqa: E402  (the plugin's module, importable once it is loaded)

rank, size = flowimaging.rank_and_size()
controller = vtkMultiProcessController.GetGlobalController()
RESOLUTION = [72, 56]


def check(condition, message):
    """Rank 0 checks (it holds the image)."""
    if rank == 0:
        ft.check(condition, "[%d rank%s] %s" % (size, "s" if size > 1 else "", message))


def all_ranks(values, op):
    """values reduced over the ranks with op (vtkCommunicator.MIN_OP or MAX_OP)."""
    if size == 1 or controller is None:
        return list(values)
    send, recv = vtkDoubleArray(), vtkDoubleArray()
    for v in values:
        send.InsertNextValue(v)
    controller.AllReduce(send, recv, op)
    return [recv.GetValue(i) for i in range(recv.GetNumberOfValues())]


blob = ps.FlowImagingPhantom(GridType="Curvilinear Multiblock", Dimensions=[20, 20, 20],
                             BlockDivisions=[2, 2, 1], ObjectType="Gaussian",
                             Center=[0.12, -0.07, 0.05], Width=0.3, Amplitude=0.5,
                             BackgroundDensity=1.0)
still = ps.FlowImagingPhantom(GridType="Curvilinear Multiblock", Dimensions=[10, 10, 10],
                              BlockDivisions=[2, 2, 1], Amplitude=0.0, BackgroundDensity=1.0)
# (label, source, mode, scale, reference density, the range's kind)
CASES = [
    ("schlieren", blob, "Schlieren", "Relative", 1.0, "symmetric"),
    ("shadowgraph", blob, "Shadowgraph", "Relative", 1.0, "symmetric"),
    ("interferogram", blob, "Interferogram", "Relative", 1.0, "fringes"),
    ("physical schlieren", blob, "Schlieren", "Physical", 1.0, "data"),
    ("physical shadowgraph", blob, "Shadowgraph", "Physical", 1.0, "data"),
    ("opd", blob, "Optical Path Difference", "Relative", 0.0, "data"),
    ("all-zero schlieren", still, "Schlieren", "Relative", 1.0, "symmetric"),
    ("flat opd", still, "Optical Path Difference", "Relative", 1.0, "data"),
]

for label, source, mode, scale, rho0, kind in CASES:
    ps.SetActiveSource(source)
    f = ps.ComputationalFlowImaging(Input=source, DensityArray=["POINTS", "Density"],
                                    OpticalMode=mode, IntensityScale=scale,
                                    ReferenceDensity=rho0, Resolution=RESOLUTION,
                                    ViewDirection=[0.3, -0.2, -1.0], ViewUp=[0.0, 1.0, 0.0],
                                    KnifeEdgeAngle=20.0, FringeTilt=2e-5)
    f.UpdatePipeline()
    out = f.GetClientSideObject().GetOutputDataObject(0)  # this rank's output
    array = out.GetFieldData().GetArray("DisplayRange")
    got = list(array.GetTuple(0)) if array is not None else [np.nan, np.nan]
    shape = (array.GetNumberOfTuples(), array.GetNumberOfComponents()) if array else None
    # Every rank the same: the minimum and maximum over the ranks are this rank's values.
    lows, highs = all_ranks(got, vtkCommunicator.MIN_OP), all_ranks(got, vtkCommunicator.MAX_OP)
    same = bool(all_ranks([float(shape == (1, 2) and lows == got and highs == got)],
                          vtkCommunicator.MIN_OP)[0])
    check(same, "%s: every rank has DisplayRange, one tuple of 2, the same %s" % (label, got))
    # The data information's range (what the GUI part applies, flowimaging.display_range of
    # the proxy) and the field data read by flowimaging.display_range: collective.
    information = flowimaging.display_range(f)
    if rank == 0:
        intensity = vtk_to_numpy(out.GetPointData().GetArray("Intensity")).astype(float)
        check(intensity.size == RESOLUTION[0] * RESOLUTION[1] and np.all(np.isfinite(intensity)),
              "%s: rank 0 holds the whole image, finite (%d values)" % (label, intensity.size))
        expected = ft.expected_display_range(intensity, mode, scale)
        check(got == expected, "%s: DisplayRange %r = %r computed from Intensity"
              % (label, got, expected))
        check(flowimaging.display_range(out) == got and information == got,
              "%s: flowimaging.display_range of the output %r and of the filter (data "
              "information, as the GUI) %r = DisplayRange" % (label, flowimaging.display_range(out),
                                                             information))
        magnitudes = np.sort(np.abs(intensity))
        if kind == "symmetric" and label == "all-zero schlieren":
            check(magnitudes[-1] == 0.0 and got == [-1.0, 1.0],
                  "%s: Intensity all 0, range [-1, 1]: %r" % (label, got))
        elif kind == "symmetric":
            n = magnitudes.size
            p99 = magnitudes[(n * 99) // 100]
            check(got[1] > 0 and got == [-got[1], got[1]] and p99 < got[1] < magnitudes[-1],
                  "%s: symmetric, the 99.5th percentile %.6g between the 99th %.6g and the "
                  "maximum %.6g" % (label, got[1], p99, magnitudes[-1]))
        elif kind == "fringes":
            check(got == [0.0, 1.0], "%s: [0, 1]: %r" % (label, got))
        elif label == "flat opd":
            check(intensity.min() == intensity.max() and got[1] == got[0] + 1.0,
                  "%s: flat Intensity %g: range [lo, lo + 1] %r" % (label, intensity.min(), got))
        else:
            check(got == [intensity.min(), intensity.max()] and got[1] > got[0],
                  "%s: the data range %r" % (label, got))
    ps.Delete(f)

if rank == 0:
    ft.finish()
