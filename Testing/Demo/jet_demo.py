"""Render the README's images of an axisymmetric solution: the underexpanded air jet of
OpenFOAM's LadenburgJet60psi case (Testing/Data/LadenburgJet60psi, 1200 cells of a wedge
one cell thick about the x axis), read by ParaView's OpenFOAM reader, cut at the wedge's
mid-plane z = 0 and imaged with SceneModel 'Axisymmetric' as the whole jet: interferogram,
schlieren, shadowgraph and optical path difference, seen across the axis.

    PV_PLUGIN_CONFIG_FILE=<build>/lib/paraview-plugins/flowimaging.plugins.xml \
        pvbatch Testing/Demo/jet_demo.py <output directory>

(`cmake --build build --target demo` runs it into build/demo.) Writes one 8-bit grey PNG
per image (Intensity on the image's DisplayRange, as the GUI shows it) and the images as
.vti (inline binary XML, which Debian's ParaView 5.11 can read back).
"""
import os
import sys

import paraview.simple as ps
from paraview.simple import servermanager
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLImageDataWriter

HERE = os.path.dirname(os.path.abspath(__file__))
CASE = os.path.join(HERE, "..", "Data", "LadenburgJet60psi", "LadenburgJet60psi.foam")

# The gas constant of the case's air (constant/thermophysicalProperties: perfect gas of
# molar mass 28.96 kg/kmol; OpenFOAM's universal constant 8314.47 J/(kmol K)), J/(kg K).
AIR_GAS_CONSTANT = 8314.47 / 28.96


def ladenburg_jet():
    """The jet's meridian plane with Density (kg/m^3) as point and cell data: the pipeline
    a ParaView user builds for an OpenFOAM wedge case. (name, proxy) of each stage."""
    reader = ps.OpenFOAMReader(FileName=CASE)
    # The case's solution is its time 0, which the reader skips by default; the time list
    # is read again once that is off.
    reader.SkipZeroTime = 0
    reader.SMProxy.InvokeCommand("Refresh")
    reader.UpdatePipelineInformation()
    reader.MeshRegions = ["internalMesh"]
    reader.CellArrays = ["p", "T", "U"]
    # The wedge's mid-plane z = 0 (its cells reach +-0.05 degrees about it), triangulated.
    meridian = ps.Slice(Input=reader, SliceType="Plane")
    meridian.SliceType.Origin = [0.0, 0.0, 0.0]
    meridian.SliceType.Normal = [0.0, 0.0, 1.0]
    # rho = p / (R T), on the points (the reader's cell-to-point values) and the cells.
    function = "p/(%.17g*T)" % AIR_GAS_CONSTANT
    points = ps.Calculator(Input=meridian, AttributeType="Point Data",
                           ResultArrayName="Density", Function=function)
    cells = ps.Calculator(Input=points, AttributeType="Cell Data",
                          ResultArrayName="Density", Function=function)
    cells.UpdatePipeline(0.0)
    return cells


def shots(jet):
    """(name, ComputationalFlowImaging settings) of each image: across the axis, the jet's
    30 mm x 20 mm at 600 x 400 pixels, n0 from the still air's density (1.17 kg/m^3)."""
    common = dict(Input=jet, DensityArray=["POINTS", "Density"], SceneModel="Axisymmetric",
                  ReferenceDensity=1.17, ViewDirection=[0.0, 0.0, -1.0],
                  ViewUp=[0.0, 1.0, 0.0], Resolution=[600, 400])
    modes = [
        ("interferogram", dict(OpticalMode="Interferogram")),
        ("schlieren", dict(OpticalMode="Schlieren", KnifeEdgeAngle=0.0)),
        ("shadowgraph", dict(OpticalMode="Shadowgraph")),
        ("opd", dict(OpticalMode="Optical Path Difference")),
    ]
    return [(name, dict(common, **settings)) for name, settings in modes]


def write(image, out_dir, name):
    """The image's grey PNG (Intensity on its display range) and its .vti."""
    import flowimaging
    nx, ny, _ = image.GetDimensions()
    values = vtk_to_numpy(image.GetPointData().GetArray("Intensity")).reshape(ny, nx)
    png = os.path.join(out_dir, "jet_%s.png" % name)
    flowimaging.write_grey_png(png, values, *flowimaging.display_range(image))
    writer = vtkXMLImageDataWriter()
    writer.SetDataModeToBinary()  # inline binary, readable by Debian's ParaView
    writer.SetFileName(os.path.join(out_dir, "jet_%s.vti" % name))
    writer.SetInputData(image)
    writer.Write()
    print("wrote", png)


def main(out_dir):
    os.makedirs(out_dir, exist_ok=True)
    if not hasattr(ps, "ComputationalFlowImaging"):
        ps.LoadDistributedPlugin("FlowImaging", remote=False, ns=vars(ps))
    jet = ladenburg_jet()
    for name, settings in shots(jet):
        image_filter = ps.ComputationalFlowImaging(**settings)
        write(servermanager.Fetch(image_filter), out_dir, name)
        ps.Delete(image_filter)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "demo")
