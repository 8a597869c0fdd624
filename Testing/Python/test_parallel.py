"""The image does not depend on the number of MPI ranks.

    pvbatch test_parallel.py --write DIR                       # 1 process: the reference
    mpirun -np N pvbatch --sym test_parallel.py --compare DIR  # N ranks: same images

Cases: the phantom's blocks spread over the ranks (curvilinear multiblock, unstructured
tetrahedra), all data on rank 0 (others empty), 90% of the cells on rank 0, and the
blocks with two ghost layers from GhostCellsGenerator (DUPLICATECELL, skipped); each
for every parallel strategy and for OPD, schlieren and shadowgraph (field-space
derivatives need ghosts across rank boundaries), and schlieren and shadowgraph with the
quadratic interpolant (gradients of every quantity, sent with the cells). Then structured
blocks sharing a face,
each cut into one slab per rank with ghost cells inside the block only, as parallel
readers cut them (PLOT3D multi-bin through the reader, rectilinear blocks, the blanked
overset phantom, the wavelet's image pieces): schlieren and shadowgraph must see across
the block interfaces too. (Not with the quadratic interpolant: slabs this thin cannot hold
the extra ghost layers its fourth-order derivatives need, and the filter says so.) Rank 0 must hold the whole image, equal
to the reference to 1e-12 (max difference relative to the max); other ranks an empty
image with the same arrays.
"""
import os

import numpy as np
import paraview.simple as ps
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkIdList
from vtkmodules.vtkCommonDataModel import (vtkDataSetAttributes, vtkImageData,
                                            vtkMultiBlockDataSet, vtkRectilinearGrid,
                                            vtkUnstructuredGrid)
from vtkmodules.vtkFiltersCore import vtkAppendFilter, vtkExtractCells
from vtkmodules.vtkIOParallel import vtkMultiBlockPLOT3DReader
from vtkmodules.vtkImagingCore import vtkRTAnalyticSource
from vtkmodules.vtkParallelCore import vtkMultiProcessController

import flowimaging_testing as ft

args = ft.reference_arguments()

ft.load_plugin()
import flowimaging  # noqa: E402  (the plugin's module, importable once it is loaded)

rank, size = flowimaging.rank_and_size()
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

# (label: mode, extra arrays, further settings). The fixed step and the image-space
# derivative scale derive from the global mean cell edge: ghost copies must not change it.
modes = {"Optical Path Difference": ("Optical Path Difference", [], {}),
         "Schlieren": ("Schlieren", ["Deflection"], {}),
         "Shadowgraph": ("Shadowgraph", ["LaplacianOPD"], {}),
         "Shadowgraph, Image Space": ("Shadowgraph", ["LaplacianOPD"],
                                      dict(DerivativeMethod="Image Space")),
         "Optical Path Difference, Fixed Step": ("Optical Path Difference", [],
                                                 dict(IntegrationMethod="Fixed Step")),
         "Schlieren, Quadratic": ("Schlieren", ["Deflection"], dict(Interpolation="Quadratic")),
         "Shadowgraph, Quadratic": ("Shadowgraph", ["LaplacianOPD"],
                                    dict(Interpolation="Quadratic"))}
strategies = ["Auto", "Region Partition", "Sum Composite"]
for name, source in sources.items():
    for variant, (mode, extra, settings) in modes.items():
        for strategy in strategies:
            f = ps.ComputationalFlowImaging(Input=source, DensityArray=["POINTS", "Density"],
                                            OpticalMode=mode, ParallelStrategy=strategy,
                                            Resolution=[48, 40], ImageSize=[2.2, 2.0],
                                            UseInputCenter=0, ImageCenter=[0, 0, 0],
                                            ReferenceDensity=1.0, **settings)
            f.UpdatePipeline()
            out = f.GetClientSideObject().GetOutputDataObject(0)
            label = "%s%s / %s / %s" % (tag, name, variant, strategy)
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
                key = "%s__%s__%s" % (name, variant.replace(",", ""), array)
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
# --------------------------------------------------------------------------------------
# Ghosted slabs: structured blocks that meet at a face, each cut into one slab per rank
# WITH ghost cells inside the block but none across the shared face, as parallel readers
# cut them when asked for ghost levels (ParaView's PLOT3D reader: each block into k-slabs).
# The filter strips those ghost cells and builds two layers over all pieces and block
# interfaces, so schlieren and shadowgraph (field-space derivatives) equal the 1-process
# image. Keeping the slabs' ghost cells instead (as the filter did) left the interfaces
# one-sided: measured then, (1, -2, 0.5) at 64^2 against this 1-process reference on 2, 3
# and 4 ranks: multi-bin Deflection 4.2e-1 and LaplacianOPD 2.6e-2 of max (every multi-bin
# source), rectilinear 3.1e-1 and 4.1e-1. The blanked overset boxes and the wavelet passed
# then: they guard the rebuilt layers, HIDDENCELL on ghost copies from other ranks (lost by
# vtkGhostCellsGenerator itself: 2.6e-4 and 7.1e-3 on 3 ranks until the filter carried
# the flags through) and the cropping of image data. Now: at most 1.0e-15 for every case
# (the same gradients, summed in another order), so the usual 1e-12 is tight and
# meaningful.
# --------------------------------------------------------------------------------------
DUPLICATE = vtkDataSetAttributes.DUPLICATECELL


def slab(block, levels):
    """This rank's k-slab of a whole structured `block`, with `levels` cell layers of the
    neighbouring slabs as ghost cells (DUPLICATECELL added to the block's own flags, e.g.
    HIDDENCELL), as a parallel reader cuts a block asked for ghost levels."""
    ext = list(block.GetExtent())
    n = ext[5] - ext[4]
    lo, hi = ext[4] + n * rank // size, ext[4] + n * (rank + 1) // size  # owned cell layers
    piece = block.NewInstance()
    piece.DeepCopy(block)
    piece.Crop(ext[:4] + [max(ext[4], lo - levels), min(ext[5], hi + levels)])
    e = piece.GetExtent()
    old = piece.GetCellData().GetArray(vtkDataSetAttributes.GhostArrayName())
    flags = vtk_to_numpy(old).copy() if old is not None else np.zeros(piece.GetNumberOfCells(),
                                                                      np.uint8)
    k = e[4] + np.arange(piece.GetNumberOfCells()) // ((e[1] - e[0]) * (e[3] - e[2]))
    flags |= np.where((k < lo) | (k >= hi), DUPLICATE, 0).astype(np.uint8)
    ghosts = numpy_to_vtk(flags, deep=1)
    ghosts.SetName(vtkDataSetAttributes.GhostArrayName())
    piece.GetCellData().AddArray(ghosts)
    return piece


def multiblock(blocks):
    mb = vtkMultiBlockDataSet()
    for b, block in enumerate(blocks):
        mb.SetBlock(b, block)
    return mb


def plot3d_pieces(levels):
    """multi-bin.xyz/.q (2 PLOT3D blocks sharing a face) as ParaView's PLOT3D reader gives
    this rank's pieces when asked for `levels` ghost levels."""
    reader = vtkMultiBlockPLOT3DReader()
    reader.SetController(vtkMultiProcessController.GetGlobalController())
    reader.AutoDetectFormatOn()
    reader.SetXYZFileName(os.path.join(ft.DATA, "multi-bin.xyz"))
    reader.SetQFileName(os.path.join(ft.DATA, "multi-bin.q"))
    reader.UpdatePiece(rank, size, levels)
    out = vtkMultiBlockDataSet()
    out.ShallowCopy(reader.GetOutput())
    return out


def rectilinear_blocks():
    """Two rectilinear blocks with uneven spacing meeting at the face x = 0.1, a Gaussian
    density crossing it. Their extents share one index space (block 1 starts at i = 8,
    where block 0 ends): VTK 9.2's GhostCellsGenerator links rectilinear blocks through
    their extents, and leaves two blocks that both start at i = 0 without interface
    ghosts."""
    first = -1 + 1.1 * np.linspace(0, 1, 9) ** 1.5
    first[-1] = 0.1
    blocks = []
    for offset, xs in ((0, first), (8, np.linspace(0.1, 1, 8))):
        grid = vtkRectilinearGrid()
        coords = [xs, np.linspace(-1, 1, 10) ** 3, np.linspace(-1, 1, 14)]
        grid.SetExtent(offset, offset + len(xs) - 1, 0, len(coords[1]) - 1, 0,
                       len(coords[2]) - 1)
        for axis, c in enumerate(coords):
            a = numpy_to_vtk(np.ascontiguousarray(c, dtype=float), deep=1)
            (grid.SetXCoordinates, grid.SetYCoordinates, grid.SetZCoordinates)[axis](a)
        Z, Y, X = np.meshgrid(coords[2], coords[1], coords[0], indexing="ij")
        rho = 1.0 + 0.5 * np.exp(-((X - 0.05) ** 2 + Y ** 2 + (Z - 0.1) ** 2) / 0.2 ** 2)
        a = numpy_to_vtk(rho.ravel().copy(), deep=1)
        a.SetName("Density")
        grid.GetPointData().AddArray(a)
        blocks.append(grid)
    # The shared face: bitwise the same x in both blocks.
    assert blocks[0].GetXCoordinates().GetValue(8) == blocks[1].GetXCoordinates().GetValue(0)
    return blocks


def whole(proxy):
    """The whole output of a paraview.simple source, computed on this rank alone."""
    algorithm = proxy.GetClientSideObject()
    algorithm.UpdatePiece(0, 1, 0)
    out = algorithm.GetOutputDataObject(0).NewInstance()
    out.DeepCopy(algorithm.GetOutputDataObject(0))
    return out


wavelet = vtkRTAnalyticSource()
wavelet.SetWholeExtent(-6, 6, -5, 5, -7, 7)
wavelet.UpdatePiece(rank, size, 2)       # image-data pieces with two ghost levels
wavelet_piece = wavelet.GetOutput().NewInstance()
wavelet_piece.ShallowCopy(wavelet.GetOutput())
phantom = ps.FlowImagingPhantom(GridType="Overset Boxes (Blanked)", Dimensions=[14, 14, 14])
blanked = whole(phantom)
ps.Delete(phantom)
slab_sources = {
    # As the pipeline drives the reader (the filter asks for no ghost levels).
    "multi-bin-reader": ps.PLOT3DReader(FileName=os.path.join(ft.DATA, "multi-bin.xyz"),
                                        QFileName=[os.path.join(ft.DATA, "multi-bin.q")]),
    "multi-bin-slabs-1-ghost-level": producer(plot3d_pieces(1)),
    "multi-bin-slabs-2-ghost-levels": producer(plot3d_pieces(2)),
    "rectilinear-slabs": producer(multiblock([slab(b, 2) for b in rectilinear_blocks()])),
    # HIDDENCELL in the coarse box (its hole) must survive stripping and regeneration.
    "blanked-overset-slabs": producer(multiblock(
        [slab(blanked.GetBlock(b), 2) for b in range(blanked.GetNumberOfBlocks())])),
    "wavelet-pieces": producer(wavelet_piece),
}
slab_density = {"wavelet-pieces": ["POINTS", "RTData"]}
for name, source in slab_sources.items():
    for mode, array, interpolation in (("Schlieren", "Deflection", "Linear"),
                                       ("Shadowgraph", "LaplacianOPD", "Linear")):
        img = ft.render(source, slab_density.get(name, ["POINTS", "Density"]),
                        OpticalMode=mode, Resolution=[64, 64], ViewDirection=[1, -2, 0.5],
                        ViewUp=[0, 0, 1], ReferenceDensity=1.0, GladstoneDaleConstant=2.26e-7,
                        Interpolation=interpolation)
        if rank != 0:
            continue
        label = "%s%s / %s, %s" % (tag, name, mode, interpolation)
        used = np.array([img.field["NumberOfCellsUsed"]], dtype=float)
        key = os.path.join(args.write or args.compare, "slabs__%s__%s__%s"
                           % (name, mode, interpolation))
        if args.write:
            os.makedirs(args.write, exist_ok=True)
            np.save(key + ".npy", img[array])
            np.save(key + "__used.npy", used)
            continue
        reference = np.load(key + ".npy")
        scale = np.abs(reference).max()
        diff = float(np.abs(img[array] - reference).max() / scale) if scale > 0 else np.inf
        expected_used = float(np.load(key + "__used.npy")[0])
        ft.check(diff <= 1e-12 and used[0] == expected_used,
                 "%s: %s equals the 1-process image (max rel. diff %.2e <= 1e-12); %d cells "
                 "used (1 process: %d), %d skipped" % (label, array, diff, used[0],
                                                      expected_used,
                                                      img.field["NumberOfCellsSkipped"]))
for source in slab_sources.values():
    ps.Delete(source)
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
