"""The image does not depend on the number of MPI ranks (issue 3).

    pvbatch test_parallel.py --write DIR                       # 1 process: the reference
    mpirun -np N pvbatch --sym test_parallel.py --compare DIR  # N ranks: same images

Cases: the phantom's blocks spread over the ranks (curvilinear multiblock, unstructured
tetrahedra), all data on rank 0 (others empty), 90% of the cells on rank 0, and the
blocks with two ghost layers from GhostCellsGenerator (DUPLICATECELL, skipped); each
for every parallel strategy and for OPD, schlieren and shadowgraph (field-space
derivatives need ghosts across rank boundaries). Rank 0 must hold the whole image, equal
to the reference to 1e-12 (max difference relative to the max); other ranks an empty
image with the same arrays.
"""
import argparse
import os

import numpy as np
import paraview.simple as ps
from paraview import servermanager as sm
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkIdList
from vtkmodules.vtkCommonDataModel import vtkImageData, vtkUnstructuredGrid
from vtkmodules.vtkFiltersCore import vtkAppendFilter, vtkExtractCells

import flowimaging_testing as ft

parser = argparse.ArgumentParser()
group = parser.add_mutually_exclusive_group(required=True)
group.add_argument("--write", metavar="DIR")
group.add_argument("--compare", metavar="DIR")
args = parser.parse_args()

ft.load_plugin()
pm = sm.vtkProcessModule.GetProcessModule()
rank, size = pm.GetPartitionId(), pm.GetNumberOfLocalPartitions()
tag = "[rank %d/%d] " % (rank, size)


def full_grid(n=18):
    """An unstructured grid of voxels over [-1, 1]^3 carrying a Gaussian density."""
    img = vtkImageData()
    img.SetDimensions(n, n, n)
    h = 2.0 / (n - 1)
    img.SetSpacing(h, h, h)
    img.SetOrigin(-1, -1, -1)
    x = np.linspace(-1, 1, n)
    Z, Y, X = np.meshgrid(x, x, x, indexing="ij")
    rho = 1.0 + 0.5 * np.exp(-((X - 0.1) ** 2 + (Y + 0.05) ** 2 + (Z - 0.02) ** 2) / 0.3 ** 2)
    a = numpy_to_vtk(rho.ravel().copy(), deep=1)
    a.SetName("Density")
    img.GetPointData().AddArray(a)
    append = vtkAppendFilter()
    append.AddInputData(img)
    append.Update()
    return append.GetOutput()


def share(grid, fraction_on_root):
    """This rank's cells: rank 0 the first `fraction_on_root`, the others the rest evenly."""
    n = grid.GetNumberOfCells()
    first = int(round(n * fraction_on_root)) if size > 1 else n
    if rank == 0:
        lo, hi = 0, first
    else:
        rest = n - first
        lo = first + (rank - 1) * rest // (size - 1)
        hi = first + rank * rest // (size - 1)
    ids = vtkIdList()
    for c in range(lo, hi):
        ids.InsertNextId(c)
    extract = vtkExtractCells()
    extract.SetInputData(grid)
    extract.SetCellList(ids)
    extract.Update()
    out = vtkUnstructuredGrid()
    out.ShallowCopy(extract.GetOutput())
    return out


def producer(data):
    p = ps.TrivialProducer()
    p.GetClientSideObject().SetOutput(data)
    return p


grid = full_grid()
sources = {
    "phantom-curvilinear": ps.FlowImagingPhantom(GridType="Curvilinear Multiblock",
                                                 Dimensions=[22, 22, 22],
                                                 BlockDivisions=[2, 2, 2]),
    "phantom-tets": ps.FlowImagingPhantom(GridType="Unstructured Tetrahedra",
                                          Dimensions=[14, 14, 14]),
    "all-on-rank-0": producer(share(grid, 1.0)),
    "ninety-percent-on-rank-0": producer(share(grid, 0.9)),
}
# Ghost layers (DUPLICATECELL) across blocks and ranks, as parallel readers and
# redistribution filters make them. (ParaView's RedistributeDataSet itself cannot be used
# here: under MPI it ships unstructured pieces as VTK XML in appended mode, which Debian's
# ParaView 5.11 cannot parse back, and cells are lost before any imaging.)
sources["ghost-layers"] = ps.GhostCellsGenerator(Input=sources["phantom-curvilinear"],
                                                 BuildIfRequired=0, MinimumNumberOfGhosts=2)

modes = {"Optical Path Difference": [], "Schlieren": ["Deflection"],
         "Shadowgraph": ["LaplacianOPD"]}
strategies = ["Auto", "Region Partition", "Sum Composite"]
for name, source in sources.items():
    for mode, extra in modes.items():
        for strategy in strategies:
            f = ps.ComputationalFlowImaging(Input=source, DensityArray=["POINTS", "Density"],
                                            OpticalMode=mode, ParallelStrategy=strategy,
                                            Resolution=[48, 40], ImageSize=[2.2, 2.0],
                                            UseInputCenter=0, ImageCenter=[0, 0, 0],
                                            ReferenceDensity=1.0)
            f.UpdatePipeline()
            out = f.GetClientSideObject().GetOutputDataObject(0)
            label = "%s%s / %s / %s" % (tag, name, mode, strategy)
            names = sorted(out.GetPointData().GetArrayName(i)
                           for i in range(out.GetPointData().GetNumberOfArrays()))
            expected = sorted(["Intensity", "OpticalPathDifference"] + extra)
            ft.check(names == expected, "%s: arrays %s" % (label, names))
            ranks = out.GetFieldData().GetArray("NumberOfRanks")
            ft.check(ranks is not None and ranks.GetValue(0) == size,
                     "%s: field data NumberOfRanks = %s" % (label, ranks and ranks.GetValue(0)))
            if rank != 0:
                ft.check(out.GetNumberOfPoints() == 0,
                         "%s: empty image off rank 0 (%d points)" % (label, out.GetNumberOfPoints()))
                ps.Delete(f)
                continue
            ft.check(out.GetNumberOfPoints() == 48 * 40,
                     "%s: whole image on rank 0 (%d points)" % (label, out.GetNumberOfPoints()))
            for array in expected:
                values = vtk_to_numpy(out.GetPointData().GetArray(array)).copy()
                key = "%s__%s__%s" % (name, mode, array)
                key = key.replace(" ", "_")
                if args.write:
                    # The reference: one process, the default strategy.
                    if strategy == "Auto":
                        os.makedirs(args.write, exist_ok=True)
                        np.save(os.path.join(args.write, key + ".npy"), values)
                    continue
                reference = np.load(os.path.join(args.compare, key + ".npy"))
                scale = np.abs(reference).max()
                diff = float(np.abs(values - reference).max() / scale) if scale > 0 else float(
                    np.abs(values).max())
                ft.check(scale > 0 and diff <= 1e-12,
                         "%s: %s equals the 1-process image (max rel. diff %.2e)"
                         % (label, array, diff))
            if strategy != "Auto":
                used = out.GetFieldData().GetAbstractArray("ParallelStrategy").GetValue(0)
                ft.check(used == strategy, "%s: field data records %s" % (label, used))
            lb = out.GetFieldData().GetArray("LoadBalance").GetValue(0)
            ft.say("%s: load balance %.3f, bytes %.0f" % (
                label, lb, out.GetFieldData().GetArray("BytesCommunicated").GetValue(0)))
            ps.Delete(f)
# Bad data on one rank only (NaN density on the last rank): every rank stops, without a
# hang, with no image; once fixed, every rank goes on.
bad_grid = share(grid, 0.5)
if rank == size - 1:
    # A copy of the array: the extracted cells may share the full grid's arrays.
    rho = numpy_to_vtk(vtk_to_numpy(bad_grid.GetPointData().GetArray("Density")).copy(), deep=1)
    rho.SetName("Density")
    rho.SetValue(0, float("nan"))
    bad_grid.GetPointData().AddArray(rho)
bad = producer(bad_grid)
f = ps.ComputationalFlowImaging(Input=bad, DensityArray=["POINTS", "Density"],
                                OpticalMode="Shadowgraph", Resolution=[16, 16])
f.UpdatePipeline()
out = f.GetClientSideObject().GetOutputDataObject(0)
ft.check(out.GetNumberOfPoints() == 0 and out.GetPointData().GetNumberOfArrays() == 0,
         "%sNaN on rank %d: no image on any rank (%d points)" % (tag, size - 1,
                                                                 out.GetNumberOfPoints()))
good_grid = share(grid, 0.5)
bad.GetClientSideObject().SetOutput(good_grid)
bad.MarkModified(bad)
f.UpdatePipeline()
out = f.GetClientSideObject().GetOutputDataObject(0)
ft.check(out.GetNumberOfPoints() == (16 * 16 if rank == 0 else 0),
         "%sonce fixed, the image is back (%d points)" % (tag, out.GetNumberOfPoints()))
ft.finish()
