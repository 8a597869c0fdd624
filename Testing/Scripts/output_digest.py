"""One SHA-256 per output array of ComputationalFlowImaging over a fixed set of cases, to
check that a change of the filter's code leaves every output bit for bit as it was.

    export PV_PLUGIN_CONFIG_FILE=<build>/lib/paraview-plugins/flowimaging.plugins.xml
    pvbatch Testing/Scripts/output_digest.py --write digests.txt
    mpirun --allow-run-as-root --oversubscribe -np 3 \\
        pvbatch --sym Testing/Scripts/output_digest.py --write digests.txt
    ... the same with --compare digests.txt after the change

Cases: every optical mode on every grid kind (the phantom's image data, curvilinear
multiblock, unstructured tetrahedra, overset and blanked overset boxes and Yin-Yang shell;
the wavelet's image data; the bundled blunt fin), each seen along an axis and obliquely,
each with both parallel strategies; then variants on a few of them (fixed step,
image-space derivatives, physical scale, supersampling, species, regions, overlap rules
and overlap length, cell data, ghost layers, PLOT3D multi-block, AMR); settings the filter
refuses; and the blunt-fin demo's images (Testing/Demo/blunt_fin_demo.py). Every rank's output is digested: point
data and field data, one line per array,

    np<ranks> r<rank> <case> <point|field>:<array> <type> <tuples>x<components> <sha256>

with one line each for the order of the point and of the field arrays, for the image's
geometry and for the messages printed (warnings and errors, without object addresses and
source locations), sorted. The image is the same on any number of ranks only to rounding, and the field data
records the ranks, so the lines carry the number of ranks: --write FILE replaces FILE's
lines of this number of ranks (keeping the others), --compare FILE compares with them and
exits 1 listing the arrays that differ, are missing or are new. Without either option the
lines are printed.
"""
import argparse
import hashlib
import os
import re
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "Python"))
sys.path.insert(0, os.path.join(HERE, "..", "Demo"))

import paraview.simple as ps  # noqa: E402
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy  # noqa: E402
from vtkmodules.vtkCommonCore import vtkUnsignedCharArray  # noqa: E402
from vtkmodules.vtkParallelCore import vtkMultiProcessController  # noqa: E402

import blunt_fin_demo  # noqa: E402
import flowimaging_testing as ft  # noqa: E402

parser = argparse.ArgumentParser()
group = parser.add_mutually_exclusive_group()
group.add_argument("--write", metavar="FILE")
group.add_argument("--compare", metavar="FILE")
args = parser.parse_args()

ft.load_plugin()
import flowimaging  # noqa: E402  (the plugin's module, importable once it is loaded)

rank, size = flowimaging.rank_and_size()

MODES = {"shadowgraph": "Shadowgraph", "schlieren": "Schlieren",
         "interferogram": "Interferogram", "opd": "Optical Path Difference"}
VIEWS = {"axis": dict(ViewDirection=[0.0, 0.0, -1.0], ViewUp=[0.0, 1.0, 0.0]),
         "oblique": dict(ViewDirection=[0.45, -0.35, -0.82], ViewUp=[0.1, 1.0, 0.2])}
STRATEGIES = {"region": "Region Partition", "sum": "Sum Composite"}
RESOLUTION = [48, 40]


# ---- Inputs -----------------------------------------------------------------------------
def phantom(grid, **settings):
    return ps.FlowImagingPhantom(GridType=grid, Dimensions=[14, 14, 14], **settings)


POINT_DENSITY = ["POINTS", "Density"]
# name: (source, density array, reference density)
GRIDS = {
    "phantom-image": (phantom("Image Data"), POINT_DENSITY, 1.0),
    "phantom-curvilinear": (phantom("Curvilinear Multiblock", BlockDivisions=[2, 2, 1]),
                            POINT_DENSITY, 1.0),
    "phantom-tets": (phantom("Unstructured Tetrahedra"), POINT_DENSITY, 1.0),
    "phantom-overset": (phantom("Overset Boxes"), POINT_DENSITY, 1.0),
    "phantom-overset-blanked": (phantom("Overset Boxes (Blanked)"), POINT_DENSITY, 1.0),
    "phantom-yinyang": (phantom("Yin-Yang Shell"), POINT_DENSITY, 1.0),
    "wavelet": (ps.Wavelet(WholeExtent=[-8, 8, -8, 8, -8, 8]), ["POINTS", "RTData"], 150.0),
    "blunt-fin": (blunt_fin_demo.blunt_fin_reader(), POINT_DENSITY, 1.0),
}
curvilinear = GRIDS["phantom-curvilinear"][0]
EXTRA_INPUTS = {
    "cell-data": (ps.PointDatatoCellData(Input=curvilinear), ["CELLS", "Density"], 1.0),
    "ghost-layers": (ps.GhostCellsGenerator(Input=curvilinear, BuildIfRequired=0,
                                            MinimumNumberOfGhosts=2), POINT_DENSITY, 1.0),
    "species": (ps.Calculator(Input=curvilinear, ResultArrayName="Y", Function="0.25"),
                POINT_DENSITY, 1.0),
    "plot3d-multi": (ps.PLOT3DReader(FileName=os.path.join(ft.DATA, "multi-bin.xyz"),
                                     QFileName=[os.path.join(ft.DATA, "multi-bin.q")]),
                     POINT_DENSITY, 1.0),
    "enzo-amr": (ps.EnzoReader(FileNames=[os.path.join(ft.DATA, "DD0010",
                                                       "moving7_0010.hierarchy")],
                               CellArrayStatus=["Density"]), ["CELLS", "Density"], 0.0),
}


# (grid, mode, settings, label): variants seen obliquely, with every strategy.
VARIANTS = [
    ("phantom-curvilinear", "opd", dict(IntegrationMethod="Fixed Step"), "fixed-step"),
    ("phantom-curvilinear", "schlieren", dict(IntegrationMethod="Fixed Step",
                                              StepSize=0.05), "fixed-step-given"),
    ("phantom-tets", "shadowgraph", dict(IntegrationMethod="Fixed Step"), "fixed-step"),
    ("phantom-curvilinear", "schlieren", dict(DerivativeMethod="Image Space"), "image-space"),
    ("phantom-tets", "shadowgraph", dict(DerivativeMethod="Image Space",
                                         ImageDerivativeScale=0.2), "image-space-scale"),
    ("phantom-curvilinear", "shadowgraph", dict(IntensityScale="Physical",
                                                ScreenDistance=2.0), "physical"),
    ("phantom-tets", "schlieren", dict(IntensityScale="Physical", KnifeEdgeAngle=90.0),
     "physical-horizontal-edge"),
    ("phantom-curvilinear", "interferogram", dict(Supersampling=2, FringeTilt=2e-5,
                                                  FringeOrientation="Horizontal"),
     "supersampled-fringes"),
    ("phantom-image", "schlieren", dict(NumberOfRegions=3, KnifeEdgeAngle=30.0), "regions"),
    ("phantom-curvilinear", "opd", dict(ImageSize=[1.5, 1.2], UseInputCenter=0,
                                        ImageCenter=[0.1, 0.0, -0.05]), "framed"),
    ("species", "schlieren", dict(Species=["Y", "3e-4"]), "mixture"),
    ("cell-data", "schlieren", {}, ""),
    ("cell-data", "opd", {}, ""),
    ("ghost-layers", "schlieren", {}, ""),
    ("ghost-layers", "shadowgraph", {}, ""),
    ("ghost-layers", "opd", dict(IntegrationMethod="Fixed Step"), "fixed-step"),
    ("plot3d-multi", "schlieren", {}, ""),
    ("plot3d-multi", "shadowgraph", {}, ""),
    ("enzo-amr", "opd", {}, ""),
    ("enzo-amr", "schlieren", {}, ""),
    ("phantom-curvilinear", "opd", dict(Interpolation="Quadratic"), "quadratic"),
    ("phantom-curvilinear", "schlieren", dict(Interpolation="Quadratic"), "quadratic"),
    ("phantom-curvilinear", "shadowgraph", dict(Interpolation="Quadratic"), "quadratic"),
    ("phantom-tets", "shadowgraph", dict(Interpolation="Quadratic"), "quadratic"),
    ("phantom-image", "schlieren", dict(Interpolation="Quadratic"), "quadratic"),
    ("phantom-overset", "opd", dict(Interpolation="Quadratic"), "quadratic"),
    ("phantom-curvilinear", "shadowgraph", dict(Interpolation="Quadratic",
                                                IntegrationMethod="Fixed Step"),
     "quadratic-fixed-step"),
]

# (label, mode, settings) the filter refuses: every rank must stop alike, with the same
# message.
REFUSED = [("step-too-fine", "opd", dict(IntegrationMethod="Fixed Step", StepSize=1e-12)),
           ("view-up-parallel", "schlieren", dict(ViewUp=[0.45, -0.35, -0.82])),
           ("missing-density", "opd", dict(DensityArray=["POINTS", "NoSuchArray"])),
           ("negative-size", "shadowgraph", dict(ImageSize=[-1.0, 1.0]))]


def cases():
    """(case name, input, ComputationalFlowImaging settings) of every image."""
    inputs = dict(GRIDS, **EXTRA_INPUTS)

    def case(grid, mode, view, strategy, label="", **settings):
        source, density, rho0 = inputs[grid]
        name = "/".join(part for part in (grid, mode, view, strategy, label) if part)
        props = dict(DensityArray=list(density), ReferenceDensity=rho0,
                     OpticalMode=MODES[mode], ParallelStrategy=STRATEGIES.get(strategy, "Auto"),
                     Resolution=RESOLUTION, **VIEWS[view])
        props.update(settings)
        return name, source, props

    out = []
    for grid in GRIDS:
        for mode in MODES:
            for view in VIEWS:
                for strategy in STRATEGIES:
                    out.append(case(grid, mode, view, strategy))
    variants = list(VARIANTS)
    for rule in ("Finest Cell", "Block Order", "Count All"):
        for grid in ("phantom-overset", "phantom-overset-blanked", "phantom-yinyang"):
            variants.append((grid, "opd", dict(OverlapRule=rule, ComputeOverlapLength=1),
                             "overlap-" + rule.lower().replace(" ", "-")))
    variants.append(("phantom-overset", "schlieren", dict(OverlapRule="Block Order"),
                     "block-order"))
    for grid, mode, settings, label in variants:
        for strategy in list(STRATEGIES) + ["auto"]:
            out.append(case(grid, mode, "oblique", strategy, label, **settings))
    for label, mode, settings in REFUSED:
        out.append(case("phantom-curvilinear", mode, "oblique", "auto", "refused-" + label,
                        **settings))
    reader = GRIDS["blunt-fin"][0]
    for name, settings in blunt_fin_demo.shots(reader):
        settings = dict(settings)
        settings.pop("Input")
        out.append(("demo/blunt_fin_" + name, reader, settings))
    return out


# ---- Digests ----------------------------------------------------------------------------
def array_line(prefix, kind, array):
    """The digest line of one VTK array (numeric: its values' bytes; strings: the values
    joined by NUL)."""
    name = array.GetName()
    tuples, components = array.GetNumberOfTuples(), array.GetNumberOfComponents()
    if array.IsA("vtkDataArray"):
        values = np.ascontiguousarray(vtk_to_numpy(array)) if tuples else np.zeros(0)
        payload, kind_name = values.tobytes(), array.GetDataTypeAsString()
    else:
        payload = "\0".join(array.GetValue(i) for i in range(array.GetNumberOfValues()))
        payload, kind_name = payload.encode("utf-8"), array.GetClassName()
    return "%s %s:%s %s %dx%d %s" % (prefix, kind, name, kind_name.replace(" ", "_"), tuples,
                                     components, hashlib.sha256(payload).hexdigest())


def image_lines(name, image):
    prefix = "np%d r%d %s" % (size, rank, name)
    lines = []
    pd, fd = image.GetPointData(), image.GetFieldData()
    for i in range(pd.GetNumberOfArrays()):
        lines.append(array_line(prefix, "point", pd.GetArray(i)))
    for i in range(fd.GetNumberOfArrays()):
        lines.append(array_line(prefix, "field", fd.GetAbstractArray(i)))
    # The arrays' order is part of the output too (consumers may index them).
    for kind, data in (("point", pd), ("field", fd)):
        names = [data.GetAbstractArray(i).GetName() for i in range(data.GetNumberOfArrays())]
        lines.append("%s order:%s %s" % (prefix, kind, ",".join(names)))
    dims = image.GetDimensions()
    lines.append("%s geometry dims=%dx%dx%d origin=%r spacing=%r" % (
        prefix, dims[0], dims[1], dims[2], tuple(image.GetOrigin()), tuple(image.GetSpacing())))
    return lines


def messages_line(name, text):
    """The digest of what VTK printed while a case ran: the messages without the object
    addresses, source locations and modification times, which say where and when, not
    what."""
    kept = []
    for line in text.splitlines():
        if (not line.strip() or re.match(r"^(Warning|ERROR|Generic Warning|Error): In ", line)
                or re.match(r"^\s*Modified Time: \d+$", line)):
            continue
        kept.append(re.sub(r"\(0x[0-9a-fA-F]+\)", "(object)", line.strip()))
    return "np%d r%d %s messages %d %s" % (size, rank, name, len(kept),
                                          hashlib.sha256("\n".join(kept).encode()).hexdigest())


def gather_lines(lines):
    """Every rank's lines on rank 0 (collective); other ranks get their own."""
    controller = vtkMultiProcessController.GetGlobalController()
    if size == 1 or controller is None:
        return lines
    text = np.frombuffer("\n".join(lines).encode("utf-8"), dtype=np.uint8).copy()
    if rank != 0:
        controller.Send(numpy_to_vtk(text, deep=1), 0, 9317)
        return lines
    everything = list(lines)
    for other in range(1, size):
        received = vtkUnsignedCharArray()
        controller.Receive(received, other, 9317)
        everything += bytes(vtk_to_numpy(received)).decode("utf-8").splitlines()
    return everything


def run():
    lines = []
    for name, source, settings in cases():
        ps.SetActiveSource(source)
        f = ps.ComputationalFlowImaging(Input=source, **settings)
        lines.append(messages_line(name, ft.run_capturing(f, fetch=False)[1]))
        lines += image_lines(name, f.GetClientSideObject().GetOutputDataObject(0))
        ps.Delete(f)
    return sorted(gather_lines(lines))


def key_of(line):
    return " ".join(line.split(" ")[:4])


def main():
    lines = run()
    if rank != 0:
        return 0
    tag = "np%d " % size
    if args.write:
        kept = []
        if os.path.exists(args.write):
            with open(args.write) as f:
                kept = [l.rstrip("\n") for l in f if l.strip() and not l.startswith(tag)]
        with open(args.write, "w") as f:
            f.write("\n".join(sorted(kept + lines)) + "\n")
        ft.say("wrote %d digests for %d rank(s) to %s" % (len(lines), size, args.write))
        return 0
    if not args.compare:
        for line in lines:
            ft.say(line)
        return 0
    with open(args.compare) as f:
        expected = {key_of(l): l.rstrip("\n") for l in f if l.startswith(tag)}
    got = {key_of(l): l for l in lines}
    if not expected:
        ft.say("FAIL %s has no digests for %d rank(s)" % (args.compare, size))
        return 1
    differing = [k for k in sorted(set(expected) | set(got)) if expected.get(k) != got.get(k)]
    for k in differing:
        what = "missing" if k not in got else ("new" if k not in expected else "differs")
        ft.say("FAIL %s: %s" % (what, k))
    ft.say("%d of %d digests for %d rank(s) differ" % (len(differing), len(expected), size)
           if differing else "all %d digests for %d rank(s) equal" % (len(expected), size))
    return 1 if differing else 0


# pvbatch --sym ranks must end the script normally to finalize MPI: exit only on failure.
if main() != 0:
    sys.exit(1)
