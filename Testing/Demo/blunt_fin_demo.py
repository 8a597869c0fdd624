"""Render the demo images of the README: shadowgraph, schlieren and interferogram of the
blunt fin (PLOT3D, Mach 2.95) bundled in Testing/Data, the shadowgraph of the whole
fin: the grid (one side of the fin's mid-plane y = 0) with its mirror image
(SymmetryPlanes), and the instruments beyond straight rays: a shadowgraph of refracted
rays on a screen 1 m behind a denser stream, where straight rays' linear shadowgraph
fails, its straight-ray counterpart, a colour schlieren image and a synthetic
background-oriented schlieren (BOS) pair.

    PV_PLUGIN_CONFIG_FILE=<build>/lib/paraview-plugins/flowimaging.plugins.xml \
        pvbatch Testing/Demo/blunt_fin_demo.py <output directory>

(`cmake --build build --target demo` does exactly this into build/demo.)
Writes one 8-bit grey PNG per image (Intensity on the image's DisplayRange, as the GUI
shows it), plus the images as .vti (inline binary XML, which Debian's ParaView 5.11 can
read back; its patched expat cannot read VTK's default "appended" XML).
"""
import os
import sys

import paraview.simple
from paraview.simple import LoadDistributedPlugin, PLOT3DReader, servermanager
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLImageDataWriter

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "Data")


def to_png(image, path):
    """8-bit grey PNG of the image's Intensity on its display range, as the GUI shows it
    (schlieren and shadowgraph: 0 mid grey, +-(99.5th percentile of |value|) white/black;
    interferogram: [0, 1])."""
    import flowimaging  # the plugin's module, importable once it is loaded
    nx, ny, _ = image.GetDimensions()
    values = vtk_to_numpy(image.GetPointData().GetArray("Intensity")).reshape(ny, nx)
    flowimaging.write_grey_png(path, values, *flowimaging.display_range(image))


def blunt_fin_reader():
    """The bundled blunt fin (PLOT3D grid and solution) as a reader proxy."""
    return PLOT3DReader(FileName=os.path.join(DATA, "bluntfinxyz.bin"),
                        QFileName=[os.path.join(DATA, "bluntfinq.bin")])


def shots(reader):
    """The demo images: (name, ComputationalFlowImaging settings) for each."""
    # The solution is non-dimensional (free-stream density 1): read it as a 1 cm fin
    # (lengths in cm) in a stream of 0.1 kg/m^3, so that K * rho_inf * (m per unit) =
    # 2.26e-4 * 0.1 * 0.01 = 2.26e-7 per unit; then rays drift far less than a pixel.
    common = dict(Input=reader, DensityArray=["POINTS", "Density"], ReferenceDensity=1.0,
                  GladstoneDaleConstant=2.26e-7,
                  ViewDirection=[0.0, 0.0, -1.0], ViewUp=[0.0, 1.0, 0.0],
                  Resolution=[880, 340])
    modes = [
        ("shadowgraph", dict(OpticalMode="Shadowgraph")),
        ("schlieren", dict(OpticalMode="Schlieren", KnifeEdgeAngle=0.0)),
        # A plate angle of 4.3e-7 rad per unit gives about 30 reference fringes.
        ("interferogram", dict(OpticalMode="Interferogram", FringeTilt=4.3e-7)),
    ]
    return [(name, dict(common, **settings)) for name, settings in modes]


def mirrored_shot(reader):
    """The whole fin: the half model with its mirror image across the symmetry plane
    y = 0, seen along -z (the plane runs through the middle of the image)."""
    name, settings = shots(reader)[0]  # the shadowgraph's settings
    return ("shadowgraph_mirrored",
            dict(settings, SymmetryPlanes=[0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
                 Resolution=[880, 680]))


def refracted_shots(reader):
    """Refracted rays, colour schlieren and BOS: (name, settings, what to write)."""
    name, settings = shots(reader)[0]  # the shadowgraph's view and resolution
    # A stream of 1 kg/m^3 (K rho_inf m per unit = 2.26e-4 * 1 * 0.01), the screen 1 m
    # (100 units) behind: rays cross and caustics form; the linear shadowgraph of
    # straight rays is far beyond its range there (|L lap OPD| >> 1).
    dense = dict(settings, GladstoneDaleConstant=2.26e-6, IntensityScale="Physical",
                 ScreenDistance=100.0)
    return [
        ("shadowgraph_refracted", dict(dense, RayModel="Refracted"), "Intensity"),
        ("shadowgraph_straight_linear", dense, "Intensity"),
        ("schlieren_colour", dict(settings, OpticalMode="Schlieren",
                                  SchlierenCutoff="Colour Filter", FocalLength=100.0,
                                  ColourFilterRadius=3e-4), "Colour"),
        # A background 50 cm behind the fin, the camera 2 m in front.
        ("bos_distorted", dict(settings, OpticalMode="Background-Oriented Schlieren",
                               GladstoneDaleConstant=2.26e-6, BackgroundDistance=50.0,
                               CameraDistance=200.0), "Intensity"),
    ]


def write(image, out_dir, name, array):
    """The image's PNG (grey Intensity on its display range, physical shadowgraphs on
    I/I0 in [0, 2]; RGB colours; for BOS also the dots' displacement magnitude, black 0 to
    white at its 99.5th percentile) and its .vti."""
    import flowimaging
    import numpy as np
    png = os.path.join(out_dir, "blunt_fin_%s.png" % name)
    nx, ny, _ = image.GetDimensions()
    if array == "Colour":
        rgb = vtk_to_numpy(image.GetPointData().GetArray("Colour")).reshape(ny, nx, 3)
        flowimaging.write_png(png, (255.0 * np.clip(rgb, 0.0, 1.0) + 0.5).astype(np.uint8))
    elif name in ("shadowgraph_refracted", "shadowgraph_straight_linear"):
        values = vtk_to_numpy(image.GetPointData().GetArray("Intensity")).reshape(ny, nx)
        flowimaging.write_grey_png(png, values, 0.0, 2.0)
    else:
        to_png(image, png)
    if name.startswith("bos"):
        shift = vtk_to_numpy(image.GetPointData().GetArray("BOSDisplacement")).reshape(ny, nx, 2)
        size = np.hypot(shift[:, :, 0], shift[:, :, 1])
        flowimaging.write_grey_png(os.path.join(out_dir, "blunt_fin_bos_displacement.png"),
                                   size, 0.0, max(float(np.percentile(size, 99.5)), 1e-30))
    writer = vtkXMLImageDataWriter()
    writer.SetDataModeToBinary()  # inline binary, readable by Debian's ParaView
    writer.SetFileName(os.path.join(out_dir, "blunt_fin_%s.vti" % name))
    writer.SetInputData(image)
    writer.Write()
    print("wrote", png)


def main(out_dir):
    os.makedirs(out_dir, exist_ok=True)
    if not hasattr(paraview.simple, "ComputationalFlowImaging"):
        # Not auto-loaded (PV_PLUGIN_PATH auto-loads): load by name from the plugin list
        # that PV_PLUGIN_CONFIG_FILE points to.
        LoadDistributedPlugin("FlowImaging", remote=False, ns=globals())
    reader = blunt_fin_reader()
    plain = [(name, settings, "Intensity") for name, settings in
             shots(reader) + [mirrored_shot(reader)]]
    for name, settings, array in plain + refracted_shots(reader):
        image_filter = paraview.simple.ComputationalFlowImaging(**settings)
        write(servermanager.Fetch(image_filter), out_dir, name, array)
        paraview.simple.Delete(image_filter)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "demo")
