"""SceneModel Axisymmetric under MPI: the same image on any number of ranks.

    pvbatch test_axisymmetric_parallel.py --write DIR                       # the reference
    mpirun -np N pvbatch --sym test_axisymmetric_parallel.py --compare DIR  # N ranks

The phantom's axisymmetric quads and triangles (cut into slabs over the ranks), their
point data and cell data (PointDatatoCellData), every mode (schlieren and shadowgraph from
the OPD image, and for point data also from field-space gradients, which see across the
slabs' boundaries), side and oblique views, with species. Every rank images its own cells
and the partial images are summed on rank 0, which must hold the image, equal to the
one-process image to 1e-12 of its maximum; so must blocks that overlap, held by different
ranks, whose overlaps OverlapRule resolves across ranks. A refused input (points across the axis, on
some ranks' slabs only) stops every rank with an empty image, and the next image works.
"""

import paraview.simple as ps

import flowimaging_testing as ft

args = ft.reference_arguments()
ft.load_plugin()
import flowimaging  # noqa: E402  (importable once the plugin is loaded)

rank, size = flowimaging.rank_and_size()
cases = [("Optical Path Difference", "OpticalPathDifference", "Image Space"),
         ("Schlieren", "Deflection", "Image Space"),
         ("Shadowgraph", "LaplacianOPD", "Image Space"),
         ("Interferogram", "FringeNumber", "Image Space"),
         ("Schlieren", "Deflection", "Field Space"),
         ("Shadowgraph", "LaplacianOPD", "Field Space")]
views = {"side": [0, 0, -1], "oblique": [0.6, -0.3, -1]}
for grid in ("Axisymmetric Quads", "Axisymmetric Triangles"):
    src = ps.FlowImagingPhantom(GridType=grid, Dimensions=[31, 17, 2], Center=[0.1, 0, 0],
                                Bounds=[-1, 1, 0, 0.9, -1, 1], Width=0.35)
    cells = ps.PointDatatoCellData(Input=src)
    for data, source, density in (("points", src, ["POINTS", "Density"]),
                                  ("cells", cells, ["CELLS", "Density"])):
        for view, direction in views.items():
            for mode, array, method in cases:
                if method == "Field Space" and data == "cells":
                    continue  # (cell data: image space, as above)
                img = ft.render(source, density, SceneModel="Axisymmetric", OpticalMode=mode,
                                DerivativeMethod=method, ReferenceDensity=1.0,
                                GladstoneDaleConstant=2.26e-3, ViewDirection=direction,
                                Resolution=[40, 36])
                name = "%s__%s__%s__%s" % (grid, data, view, mode)
                if method == "Field Space":
                    name += "__field_space"
                    if rank == 0:
                        ft.check(img.field["DerivativeMethod"] == "Field Space",
                                 "[rank %d/%d] %s: DerivativeMethod %s"
                                 % (rank, size, name, img.field["DerivativeMethod"]))
                label = "[rank %d/%d] %s" % (rank, size, name.replace("__", " / "))
                ft.compare_with_reference(args, img, array, name, label, "Auto")
    ps.Delete(cells)
    ps.Delete(src)

# Overlapping blocks on different ranks (block b on rank b mod N; one process: all; on 4
# ranks one has none): the Gaussian lattice in two pieces sharing 8 columns of cells, and
# a finer patch turned by 17 degrees over it. OverlapRule clips the losers with winners
# from any rank.
from vtkmodules.vtkCommonDataModel import VTK_QUAD, vtkMultiBlockDataSet  # noqa: E402

import axisymmetric_testing as ax  # noqa: E402


def quads_block(points, quads):
    return ax.unstructured(points, [(VTK_QUAD, q) for q in quads],
                           {"Density": ax.gauss_density(points)})


pieces = [quads_block(*ax.lattice(ax.LATTICE_XS[lo:hi], ax.LATTICE_RS)) for lo, hi in ((0, 39), (30, 65))]
pieces.append(quads_block(*ax.turned_patch()))
mine = vtkMultiBlockDataSet()
for b, piece in enumerate(pieces):
    mine.SetBlock(b, piece if b % size == rank else None)
overlapping = ft.producer(mine)
for rule in ("Finest Cell", "Block Order"):
    for view, direction in views.items():
        for mode, array, method in cases[:1] + cases[-2:]:
            img = ft.render(overlapping, ["POINTS", "Density"], SceneModel="Axisymmetric",
                            OpticalMode=mode, DerivativeMethod=method, ReferenceDensity=1.0,
                            GladstoneDaleConstant=2.26e-3, ViewDirection=direction,
                            OverlapRule=rule, Resolution=[40, 36])
            name = "overlapping__%s__%s__%s__%s" % (rule, view, mode, method)
            if rank == 0:
                ft.check(img.field["NumberOfClippedTriangles"] > 0,
                         "[rank %d/%d] %s: %d triangles clipped" % (
                             rank, size, name, img.field["NumberOfClippedTriangles"]))
            label = "[rank %d/%d] %s" % (rank, size, name.replace("__", " / "))
            ft.compare_with_reference(args, img, array, name, label, "Auto")
ps.Delete(overlapping)

# A refusal agreed by every rank: the planar phantom reaches across the axis (y < 0).
across = ps.FlowImagingPhantom(GridType="Planar Quads", Dimensions=[21, 21, 2],
                               Bounds=[-1, 1, -0.3, 1, -1, 1])
ps.SetActiveSource(across)
f = ps.ComputationalFlowImaging(Input=across, DensityArray=["POINTS", "Density"],
                                SceneModel="Axisymmetric", OpticalMode="Optical Path Difference",
                                Resolution=[20, 20])
out, messages = ft.run_capturing(f)
ft.check(out.GetNumberOfPoints() == 0 and (rank != 0 or "reaches across the axis" in messages),
         "[rank %d/%d] points across the axis: refused on every rank (%d points)"
         % (rank, size, out.GetNumberOfPoints()))
ps.Delete(f)
small = ps.FlowImagingPhantom(GridType="Axisymmetric Quads", Dimensions=[11, 6, 2])
again = ft.render(small, ["POINTS", "Density"], SceneModel="Axisymmetric",
                  OpticalMode="Optical Path Difference", Resolution=[20, 20])
ft.check(again.data.GetNumberOfPoints() == (400 if rank == 0 else 0),
         "[rank %d/%d] the next image works" % (rank, size))
ft.finish()
