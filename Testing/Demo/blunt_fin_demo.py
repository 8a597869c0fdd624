"""Render the demo images of the README: shadowgraph, schlieren and interferogram of the
blunt fin (PLOT3D, Mach 2.95) bundled in Testing/Data.

    PV_PLUGIN_CONFIG_FILE=<build>/lib/paraview-plugins/flowimaging.plugins.xml \
        pvbatch Testing/Demo/blunt_fin_demo.py <output directory>

(`cmake --build build --target demo` does exactly this into build/demo.)
Writes one 8-bit grey PNG per image, plus the images as .vti (inline binary XML, which
Debian's ParaView 5.11 can read back; its patched expat cannot read VTK's default
"appended" XML).
"""
import os
import sys

import numpy as np
import paraview.simple
from paraview.simple import LoadDistributedPlugin, PLOT3DReader, servermanager
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkIOImage import vtkPNGWriter
from vtkmodules.vtkIOXML import vtkXMLImageDataWriter

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "Data")


def to_png(image, array, path, symmetric):
    """Grey-scale PNG of one array: symmetric ranges (schlieren, shadowgraph) map 0 to mid
    grey and +-(99.5th percentile of |value|) to white/black; others map [min, max]."""
    nx, ny, _ = image.GetDimensions()
    v = vtk_to_numpy(image.GetPointData().GetArray(array)).reshape(ny, nx)
    if symmetric:
        scale = np.percentile(np.abs(v), 99.5) or 1.0
        g = 0.5 + 0.5 * np.clip(v / scale, -1.0, 1.0)
    else:
        lo, hi = float(v.min()), float(v.max())
        g = (v - lo) / (hi - lo) if hi > lo else np.zeros_like(v)
    write_grey_png(g, path)


def write_grey_png(g, path):
    """8-bit grey PNG of g (ny, nx), values in [0, 1] mapped to black..white."""
    ny, nx = g.shape
    grey = np.ascontiguousarray((255.0 * g + 0.5).astype(np.uint8).ravel())
    png = vtkImageData()
    png.SetDimensions(nx, ny, 1)
    scalars = numpy_to_vtk(grey, deep=1)
    scalars.SetName("grey")
    png.GetPointData().SetScalars(scalars)
    writer = vtkPNGWriter()
    writer.SetFileName(path)
    writer.SetInputData(png)
    writer.Write()


def blunt_fin_reader():
    """The bundled blunt fin (PLOT3D grid and solution) as a reader proxy."""
    return PLOT3DReader(FileName=os.path.join(DATA, "bluntfinxyz.bin"),
                        QFileName=[os.path.join(DATA, "bluntfinq.bin")])


def shots(reader):
    """The demo images: (name, ComputationalFlowImaging settings, array shown, symmetric
    grey scale) for each."""
    # The solution is non-dimensional (free-stream density 1): read it as a 1 cm fin
    # (lengths in cm) in a stream of 0.1 kg/m^3, so that K * rho_inf * (m per unit) =
    # 2.26e-4 * 0.1 * 0.01 = 2.26e-7 per unit; then rays drift far less than a pixel.
    common = dict(Input=reader, DensityArray=["POINTS", "Density"], ReferenceDensity=1.0,
                  GladstoneDaleConstant=2.26e-7,
                  ViewDirection=[0.0, 0.0, -1.0], ViewUp=[0.0, 1.0, 0.0],
                  Resolution=[880, 340])
    modes = [
        ("shadowgraph", dict(OpticalMode="Shadowgraph"), "Intensity", True),
        ("schlieren", dict(OpticalMode="Schlieren", KnifeEdgeAngle=0.0), "Intensity", True),
        # A plate angle of 4.3e-7 rad per unit gives about 30 reference fringes.
        ("interferogram", dict(OpticalMode="Interferogram", FringeTilt=4.3e-7),
         "Intensity", False),
    ]
    return [(name, dict(common, **settings), array, symmetric)
            for name, settings, array, symmetric in modes]


def main(out_dir):
    os.makedirs(out_dir, exist_ok=True)
    if not hasattr(paraview.simple, "ComputationalFlowImaging"):
        # Not auto-loaded (PV_PLUGIN_PATH auto-loads): load by name from the plugin list
        # that PV_PLUGIN_CONFIG_FILE points to.
        LoadDistributedPlugin("FlowImaging", remote=False, ns=globals())
    reader = blunt_fin_reader()
    for name, settings, array, symmetric in shots(reader):
        image_filter = paraview.simple.ComputationalFlowImaging(**settings)
        image = servermanager.Fetch(image_filter)
        png = os.path.join(out_dir, "blunt_fin_%s.png" % name)
        to_png(image, array, png, symmetric)
        writer = vtkXMLImageDataWriter()
        writer.SetDataModeToBinary()  # inline binary, readable by Debian's ParaView
        writer.SetFileName(os.path.join(out_dir, "blunt_fin_%s.vti" % name))
        writer.SetInputData(image)
        writer.Write()
        print("wrote", png)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "demo")
