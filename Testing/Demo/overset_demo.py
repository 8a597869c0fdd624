"""Render the overlap pictures of Documentation/overlaps.md: the Overset Boxes phantom (a
fine box inside a coarse box, both valid everywhere, an off-centre Gaussian blob in a gas
of density 1) imaged with OverlapRule 'Count All' (every cell counts: the fine box's gas
is counted twice) and 'Finest Cell' (the default: one cell per stretch of ray), and the
blanked variant, where only a fringe of coarse cells still overlaps the fine box.

    PV_PLUGIN_CONFIG_FILE=<build>/lib/paraview-plugins/flowimaging.plugins.xml \
        pvbatch Testing/Demo/overset_demo.py <output directory>

(`cmake --build build --target demo` runs it into build/demo.) Writes 8-bit grey PNGs.
"""
import os
import sys

import paraview.simple
from paraview.simple import LoadDistributedPlugin, servermanager
from vtkmodules.util.numpy_support import vtk_to_numpy



def to_png(values, path, lo, hi):
    """values (ny, nx) mapped linearly from [lo, hi] to black..white (one scale for the
    images compared, not each image's own display range)."""
    import flowimaging  # the plugin's module, importable once it is loaded
    flowimaging.write_grey_png(path, values, lo, hi)


def image(source, array, **properties):
    f = paraview.simple.ComputationalFlowImaging(
        Input=source, DensityArray=["POINTS", "Density"], ImageCenter=[0, 0, 0],
        ImageSize=[2.0, 2.0], Resolution=[400, 400], ViewDirection=[0.3, -0.4, -1.0],
        ViewUp=[0, 1, 0], **properties)
    data = servermanager.Fetch(f)
    nx, ny, _ = data.GetDimensions()
    values = vtk_to_numpy(data.GetPointData().GetArray(array)).reshape(ny, nx)
    paraview.simple.Delete(f)
    return values


def main(out_dir):
    os.makedirs(out_dir, exist_ok=True)
    if not hasattr(paraview.simple, "ComputationalFlowImaging"):
        LoadDistributedPlugin("FlowImaging", remote=False, ns=globals())
    blob = dict(ObjectType="Gaussian", Dimensions=[48, 48, 48], Amplitude=1.5,
                BackgroundDensity=1.0, Center=[0.1, -0.05, 0.0], Width=0.2)
    boxes = paraview.simple.FlowImagingPhantom(GridType="Overset Boxes", **blob)
    # OPD of the whole gas (rho0 = 0), one grey scale for both rules.
    opd = {rule: image(boxes, "OpticalPathDifference", OpticalMode="Optical Path Difference",
                       ReferenceDensity=0.0, OverlapRule=rule)
           for rule in ("Count All", "Finest Cell")}
    hi = max(float(v.max()) for v in opd.values())
    for rule, values in opd.items():
        to_png(values, os.path.join(out_dir, "overset_opd_%s.png" % rule.lower().replace(" ", "_")),
               0.0, hi)
    length = image(boxes, "OverlapLength", OpticalMode="Optical Path Difference",
                   ComputeOverlapLength=1)
    to_png(length, os.path.join(out_dir, "overset_overlap_length.png"), 0.0, float(length.max()) or 1.0)
    paraview.simple.Delete(boxes)
    # The blanked variant: the coarse cells inside the fine box are hidden, but a fringe of
    # valid coarse cells still overlaps it; counted twice it draws a frame.
    blanked = paraview.simple.FlowImagingPhantom(GridType="Overset Boxes (Blanked)", **blob)
    for rule in ("Count All", "Finest Cell"):
        values = image(blanked, "OpticalPathDifference", OpticalMode="Optical Path Difference",
                       ReferenceDensity=0.0, OverlapRule=rule)
        to_png(values, os.path.join(
            out_dir, "overset_blanked_opd_%s.png" % rule.lower().replace(" ", "_")), 0.0, hi)
    paraview.simple.Delete(blanked)
    print("wrote the overlap pictures to %s" % out_dir)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "overset_demo")
